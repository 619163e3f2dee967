//! The paper's baselines (IV-F): mission time at J = 0 and CR at J = 20, with the planner
//! beyond the paper; and Fig. 9, CR against J with and without collision avoidance.

use std::fmt::Write as _;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use uav_core::config::Setting;
use uav_core::observation::SensingNoise;
use uav_core::policy::{PolicyChoice, PolicyKind};

use super::{Runner, generator};
use crate::report::cells::{CSV_HEADER, PaperCell, Rate, cell, csv_row, emit, missing, ratio};
use crate::report::chart::{Chart, err, write_svg_png};
use crate::report::paper;

/// The no-collision-avoidance ablation at the shipped recipe (guarded + DQfD, 10 000 episodes):
/// d3qn-s1-guarded-dqfd-decay-long's flags with `--no-collision-avoidance`.
pub const NOCA_RECIPE: &str = "d3qn-noca-s1-guarded-dqfd-decay-long";

pub(super) fn baselines(r: &mut Runner) -> Result<String> {
    let mut md = String::from("## Baselines (paper IV-F and Fig. 9)\n\n");
    let waypoints = PolicyChoice::plain(PolicyKind::Waypoints);
    let noca = r.learned("d3qn-noca-s1")?;
    // Mission time with no other UAVs, both at S1's T_t = 100 s: the deadline d3qn-s1 was
    // trained with (a learned policy sees the time left, so a longer deadline lies outside its
    // training); our waypoint baseline needs about 65 s, well within it.
    let g0 = generator(100.0, (5, 10), (1.0, 3.0), (0, 0));
    let w0 = r.cell(&waypoints, &g0, SensingNoise::default())?;
    let mut rows = vec![vec![
        "nodes as waypoints".to_string(),
        format!(
            "{:.2} ({})",
            w0.mission_time_s,
            paper::baselines::MISSION_TIME_J0.0
        ),
        ratio(&w0),
        "".into(),
    ]];
    let mut csv = vec![csv_row("baselines", "waypoints J=0", &w0, PaperCell::NONE)];
    let g20 = generator(100.0, (5, 10), (1.0, 3.0), (20, 20));
    let w20 = r.cell(&waypoints, &g20, SensingNoise::default())?;
    rows[0][3] = cell(&w20, Rate::Cr, Some(paper::baselines::CR_J20.0));
    csv.push(csv_row(
        "baselines",
        "waypoints J=20",
        &w20,
        PaperCell::cr(paper::baselines::CR_J20.0),
    ));
    if let Some(f) = &noca {
        let s = r.cell(f, &g20, SensingNoise::default())?;
        rows.push(vec![
            "D3QN without collision avoidance".into(),
            "".into(),
            "".into(),
            cell(&s, Rate::Cr, Some(paper::baselines::CR_J20.1)),
        ]);
        csv.push(csv_row(
            "baselines",
            "noca J=20",
            &s,
            PaperCell::cr(paper::baselines::CR_J20.1),
        ));
    } else {
        md += &missing("d3qn-noca-s1");
    }
    // d3qn-s1; beyond the paper, the distilled network and its twin distilled blind to the
    // other UAVs (the same teacher and missions), and the pair at the shipped recipe: the
    // paper's comparison with and without collision avoidance, at the level of the best plain
    // policies.
    // (policy, CSV key, row label, the paper's mission time at J = 0, its CR at J = 20)
    for (name, key, label, paper_time, paper_cr) in [
        (
            "d3qn-s1",
            "d3qn",
            "D3QN (d3qn-s1)",
            Some(paper::baselines::MISSION_TIME_J0.1),
            paper::baselines::CR_J20.2,
        ),
        (
            "d3qn-noca-s1-distilled",
            "d3qn-noca-s1-distilled",
            "D3QN distilled, blind to the other UAVs (beyond the paper: d3qn-noca-s1-distilled)",
            None,
            paper::baselines::CR_J20.1,
        ),
        (
            "d3qn-s1-distilled",
            "d3qn-s1-distilled",
            "D3QN distilled (beyond the paper: d3qn-s1-distilled)",
            None,
            paper::baselines::CR_J20.2,
        ),
        // The ablation at the shipped recipe (guarded + DQfD, 10 000 episodes), beside the
        // recipe's own D3QN (seed 1, the same flags but --no-collision-avoidance).
        (
            NOCA_RECIPE,
            NOCA_RECIPE,
            "D3QN without collision avoidance, shipped recipe (beyond the paper: d3qn-noca-s1-guarded-dqfd-decay-long)",
            None,
            paper::baselines::CR_J20.1,
        ),
        (
            "d3qn-s1-guarded-dqfd-decay-long",
            "d3qn-s1-guarded-dqfd-decay-long",
            "D3QN, shipped recipe (beyond the paper: d3qn-s1-guarded-dqfd-decay-long)",
            None,
            paper::baselines::CR_J20.2,
        ),
    ] {
        let Some(f) = r.learned(name)? else {
            md += &missing(name);
            continue;
        };
        let t0 = r.cell(&f, &g0, SensingNoise::default())?;
        let s20 = r.cell(&f, &g20, SensingNoise::default())?;
        let time = match paper_time {
            Some(p) => format!("{:.2} ({p})", t0.mission_time_s),
            None => format!("{:.2}", t0.mission_time_s),
        };
        rows.push(vec![
            label.into(),
            time,
            ratio(&t0),
            cell(&s20, Rate::Cr, Some(paper_cr)),
        ]);
        csv.push(csv_row(
            "baselines",
            &format!("{key} J=0"),
            &t0,
            PaperCell::NONE,
        ));
        csv.push(csv_row(
            "baselines",
            &format!("{key} J=20"),
            &s20,
            PaperCell::cr(paper_cr),
        ));
    }
    for (planner, label, key) in super::planners() {
        let p0 = r.cell(&planner, &g0, SensingNoise::default())?;
        let p20 = r.cell(&planner, &g20, SensingNoise::default())?;
        rows.push(vec![
            label.into(),
            format!("{:.2}", p0.mission_time_s),
            ratio(&p0),
            cell(&p20, Rate::Cr, None),
        ]);
        csv.push(csv_row(
            "baselines",
            &format!("{key} J=0"),
            &p0,
            PaperCell::NONE,
        ));
        csv.push(csv_row(
            "baselines",
            &format!("{key} J=20"),
            &p20,
            PaperCell::NONE,
        ));
    }
    let header: Vec<String> = [
        "",
        "mission time, J = 0 (s)",
        "time / bound, J = 0",
        "CR, J = 20",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    md += &emit(&r.opts.out, "baselines", &header, &rows, &csv, &CSV_HEADER)?;
    md += "\nMission times at J = 0 are means over the missions that arrived, with T_t = 100 s for both (the paper's waypoint baseline, 112.54 s, must have had a longer deadline). The paper's D3QN row at J = 20 is setting S3 (CR 0.6 %); d3qn-s1 is shown here, d3qn-s3 in the noise table.\n\n";

    // Fig. 9: CR against J with and without collision avoidance in training.
    let js: Vec<u32> = (1..=10).map(|k| 2 * k).collect();
    let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for name in [
        "d3qn-s1",
        "d3qn-s2",
        "d3qn-noca-s1",
        "d3qn-s1-distilled",
        "d3qn-noca-s1-distilled",
    ] {
        let Some(f) = r.learned(name)? else { continue };
        let setting = f.setting().unwrap_or(Setting::S1);
        let mut pts = Vec::new();
        for &j in &js {
            let s = r.cell(
                &f,
                &generator(setting.deadline_s(), (5, 10), (1.0, 3.0), (j, j)),
                SensingNoise::default(),
            )?;
            pts.push((j as f64, 100.0 * s.cr));
        }
        curves.push((name.to_string(), pts));
    }
    if !curves.is_empty() {
        let base = r.opts.out.join("fig9-cr-vs-j");
        write_svg_png(&CrAgainstJ(&curves), &base, (760, 480))?;
        md += "![CR against J](results/fig9-cr-vs-j.png)\n\n";
        let mut csv = String::from("policy,j,cr_pct\n");
        for (name, pts) in &curves {
            for (j, cr) in pts {
                let _ = writeln!(csv, "{name},{j},{cr:.3}");
            }
        }
        std::fs::write(r.opts.out.join("fig9-cr-vs-j.csv"), csv)?;
    }
    Ok(md)
}

/// Fig. 9: CR (%) against J, one line per policy.
struct CrAgainstJ<'a>(&'a [(String, Vec<(f64, f64)>)]);

impl Chart for CrAgainstJ<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let curves = self.0;
        let max = curves
            .iter()
            .flat_map(|(_, p)| p.iter().map(|x| x.1))
            .fold(5.0, f64::max)
            * 1.1;
        let palette = [
            RGBColor(31, 42, 107),
            RGBColor(44, 160, 44),
            RGBColor(192, 57, 43),
            RGBColor(23, 190, 207),
            RGBColor(230, 126, 34),
        ];
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Collision rate against the number of other UAVs",
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..21.0, 0.0..max)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("J (other UAVs)")
            .y_desc("CR (%)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        for (k, (name, pts)) in curves.iter().enumerate() {
            let c = palette[k % palette.len()];
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)).point_size(3))
                .map_err(err)?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(err)?;
        Ok(())
    }
}
