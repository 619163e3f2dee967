//! Beyond the paper: how close each policy flies to the physical limit. Every policy's mean
//! mission time (with its 95 % interval) and its mean ratio to each mission's lower bound
//! ([`uav_core::bound`]), with SR and DR beside them, without other UAVs, at the paper's J in
//! [2, 10] and at J = 20, all at S1's deadline (T_t = 100 s).

use anyhow::Result;
use uav_core::observation::SensingNoise;
use uav_core::policy::{PolicyChoice, PolicyKind};

use super::{Runner, generator};
use crate::report::cells::{CSV_HEADER, PaperCell, Rate, cell, csv_row, emit, missing, pct, ratio};
use crate::report::paper;

/// The learned policies of the table (S1, the deadline they were trained for): the best one,
/// the paper's D3QN at the paper's recipe and at the shorter recipe of the paper's tables.
const LEARNED: [&str; 3] = ["d3qn-s1-distilled", "d3qn-s1-long", "d3qn-s1"];

/// The worlds of the table: a label and J's range.
const WORLDS: [(&str, (u32, u32)); 3] = [("0", (0, 0)), ("2-10", (2, 10)), ("20", (20, 20))];

pub(super) fn mission_time(r: &mut Runner) -> Result<String> {
    let mut md = String::from(
        "## Mission time against the lower bound (beyond the paper)\n\nEach mission's lower bound is the longer of its straight flight at full speed and the time to send every node's data at the best rate there is (directly above the node, one node at a time); \"time / bound\" is the mean over the missions that arrived of their time over their bound. Mission time: mean over arrivals with its 95 % interval. T_t = 100 s throughout.\n\n",
    );
    let mut fliers: Vec<(String, String, PolicyChoice)> = vec![
        (
            "nodes as waypoints".into(),
            "waypoints".into(),
            PolicyChoice::plain(PolicyKind::Waypoints),
        ),
        (
            "planner, hovering over every node (planner-hover)".into(),
            "planner-hover".into(),
            PolicyChoice::planner_hover(),
        ),
        (
            "planner, data-aware (planner)".into(),
            "planner".into(),
            PolicyChoice::planner(),
        ),
    ];
    for name in LEARNED {
        match r.learned(name)? {
            Some(p) => fliers.push((format!("{name}, plain"), name.into(), p)),
            None => md += &missing(name),
        }
    }
    let header: Vec<String> = [
        "policy",
        "J",
        "mission time (s)",
        "lower bound (s)",
        "time / bound",
        "SR",
        "DR",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    for (label, key, flier) in &fliers {
        for (j_label, j) in WORLDS {
            let s = r.cell(
                flier,
                &generator(100.0, (5, 10), (1.0, 3.0), j),
                SensingNoise::default(),
            )?;
            rows.push(vec![
                label.clone(),
                j_label.into(),
                format!("{:.2} ± {:.2}", s.mission_time_s, s.mission_time_half_ci_s),
                format!("{:.2}", s.lower_bound_s),
                ratio(&s),
                cell(&s, Rate::Sr, None),
                pct(s.dr),
            ]);
            csv.push(csv_row(
                "mission-time",
                &format!("{key} J={j_label}"),
                &s,
                PaperCell::NONE,
            ));
        }
    }
    rows.push(vec![
        "D3QN in the paper (section IV-F)".into(),
        "0".into(),
        format!("({})", paper::baselines::MISSION_TIME_J0.1),
        "".into(),
        "".into(),
        "".into(),
        "".into(),
    ]);
    md += &emit(
        &r.opts.out,
        "mission-time",
        &header,
        &rows,
        &csv,
        &CSV_HEADER,
    )?;
    md += "\nMission time counts every mission that arrived, whatever data it carries: a policy that leaves data behind (d3qn-s1-long, DR 83 %) lands sooner than one that collects it all. The bound takes the flight and the link apart, and no mission overlaps them fully (data flows only within 30.15 of a node, at 0.40 units/s at that edge against 0.588 directly above), so no policy reaches 1.0x.\n\n";
    Ok(md)
}
