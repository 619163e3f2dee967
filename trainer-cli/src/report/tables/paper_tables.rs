//! The paper's tables II-VI (section IV) with the shipped policies, each cell beside the
//! paper's value.

use std::fmt::Write as _;

use anyhow::Result;
use uav_core::config::Setting;
use uav_core::observation::SensingNoise;

use super::{Runner, generator};
use crate::report::cells::{CSV_HEADER, PaperCell, Rate, cell, csv_row, emit, missing, pct};
use crate::report::paper;

/// Table II: SR, DR, DSR and CR by number of nodes, T_t 100 and 200 s (d3qn-s1).
pub(super) fn by_nodes(r: &mut Runner) -> Result<String> {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## SR, DR, DSR and CR by number of nodes (paper Table II; d3qn-s1)\n"
    );
    match r.learned("d3qn-s1")? {
        None => md += &missing("d3qn-s1"),
        Some(f) => {
            let mut header = vec!["".to_string()];
            header.extend(paper::by_nodes::N.iter().map(|n| format!("N = {n}")));
            let mut rows: Vec<Vec<String>> =
                ["SR (T_t = 100 s)", "DR", "DSR", "CR", "SR (T_t = 200 s)"]
                    .iter()
                    .map(|s| vec![s.to_string()])
                    .collect();
            let mut csv = Vec::new();
            for (k, &n) in paper::by_nodes::N.iter().enumerate() {
                let s100 = r.cell(
                    &f,
                    &generator(100.0, (n, n), (1.0, 3.0), (2, 10)),
                    SensingNoise::default(),
                )?;
                let s200 = r.cell(
                    &f,
                    &generator(200.0, (n, n), (1.0, 3.0), (2, 10)),
                    SensingNoise::default(),
                )?;
                let p100 = PaperCell {
                    sr: paper::by_nodes::SR_100[k],
                    dr: paper::by_nodes::DR[k],
                    cr: paper::by_nodes::CR[k],
                };
                let p200 = PaperCell {
                    sr: paper::by_nodes::SR_200[k],
                    ..PaperCell::NONE
                };
                rows[0].push(cell(&s100, Rate::Sr, Some(p100.sr)));
                rows[1].push(cell(&s100, Rate::Dr, Some(p100.dr)));
                rows[2].push(cell(&s100, Rate::Dsr, Some(paper::by_nodes::DSR[k])));
                rows[3].push(cell(&s100, Rate::Cr, Some(p100.cr)));
                rows[4].push(cell(&s200, Rate::Sr, Some(p200.sr)));
                csv.push(csv_row("by-nodes", &format!("N={n} T_t=100"), &s100, p100));
                csv.push(csv_row("by-nodes", &format!("N={n} T_t=200"), &s200, p200));
            }
            md += &emit(&r.opts.out, "by-nodes", &header, &rows, &csv, &CSV_HEADER)?;
            md += "\n";
        }
    }
    Ok(md)
}

/// Table III: by data per node (d3qn-s1, T_t = 100 s).
pub(super) fn by_data(r: &mut Runner) -> Result<String> {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## By data per node D^L_0 (paper Table III; d3qn-s1, T_t = 100 s)\n"
    );
    match r.learned("d3qn-s1")? {
        None => md += &missing("d3qn-s1"),
        Some(f) => {
            let header: Vec<String> = std::iter::once(String::new())
                .chain(paper::by_data::D.iter().map(|d| format!("D = {d}")))
                .collect();
            let mut rows: Vec<Vec<String>> = ["SR", "DR", "DSR", "CR"]
                .iter()
                .map(|s| vec![s.to_string()])
                .collect();
            let mut csv = Vec::new();
            for (k, &d) in paper::by_data::D.iter().enumerate() {
                let s = r.cell(
                    &f,
                    &generator(100.0, (5, 10), (d, d), (2, 10)),
                    SensingNoise::default(),
                )?;
                let p = PaperCell {
                    sr: paper::by_data::SR[k],
                    dr: paper::by_data::DR[k],
                    cr: paper::by_data::CR[k],
                };
                rows[0].push(cell(&s, Rate::Sr, Some(p.sr)));
                rows[1].push(cell(&s, Rate::Dr, Some(p.dr)));
                rows[2].push(cell(&s, Rate::Dsr, Some(paper::by_data::DSR[k])));
                rows[3].push(cell(&s, Rate::Cr, Some(p.cr)));
                csv.push(csv_row("by-data", &format!("D={d}"), &s, p));
            }
            md += &emit(&r.opts.out, "by-data", &header, &rows, &csv, &CSV_HEADER)?;
            md += "\n";
        }
    }
    Ok(md)
}

/// Table IV: by number of other UAVs, settings S1-S3 (each setting's own policy).
pub(super) fn by_others(r: &mut Runner) -> Result<String> {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## By number of other UAVs J, settings S1, S2, S3 (paper Table IV; d3qn-s1/s2/s3 at their deadlines, the best plain S1 policies beside the paper's S1 row and S3 at the shipped recipe beside its S3 row)\n"
    );
    let mut header = vec!["".to_string(), "".to_string()];
    header.extend(paper::by_others::J.iter().map(|j| format!("J = {j}")));
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    // Each setting's own policy, then the best plain S1 policies (beyond the paper): one network
    // distilled from the ensemble flying behind the shield, and the ensemble itself (the
    // guarded observation, the planner's demonstrations, three networks' mean Q), beside the
    // paper's S1 row.
    // (row label, policy, CSV key, setting: its paper row and deadline)
    let mut blocks: Vec<(String, String, String, Setting)> = Setting::ALL
        .iter()
        .map(|s| {
            (
                s.to_string().to_uppercase(),
                format!("d3qn-{s}"),
                s.to_string(),
                *s,
            )
        })
        .collect();
    for best in ["d3qn-s1-distilled", "d3qn-s1-guarded-dqfd-ensemble"] {
        blocks.push((
            format!("S1, {best} (beyond the paper)"),
            best.into(),
            best.into(),
            Setting::S1,
        ));
    }
    // ... and the S3 policies beyond the paper's recipe beside the paper's S3 row.
    for (name, what) in S3_BEYOND_PAPER {
        blocks.push((
            format!("S3, {name} (beyond the paper: {what})"),
            name.into(),
            name.into(),
            Setting::S3,
        ));
    }
    for (label, name, key, setting) in &blocks {
        let setting = *setting;
        let si = Setting::ALL
            .iter()
            .position(|s| *s == setting)
            .expect("a setting of Setting::ALL");
        let Some(f) = r.learned(name)? else {
            md += &missing(name);
            continue;
        };
        let mut cr = vec![label.clone(), "CR".to_string()];
        let mut sr = vec!["".to_string(), "SR".to_string()];
        let mut dr = vec!["".to_string(), "DR".to_string()];
        for (k, &j) in paper::by_others::J.iter().enumerate() {
            let s = r.cell(
                &f,
                &generator(setting.deadline_s(), (5, 10), (1.0, 3.0), (j, j)),
                SensingNoise::default(),
            )?;
            let p = PaperCell {
                sr: paper::by_others::SR[si][k],
                dr: paper::by_others::DR[si][k],
                cr: paper::by_others::CR[si][k],
            };
            cr.push(cell(&s, Rate::Cr, Some(p.cr)));
            sr.push(cell(&s, Rate::Sr, Some(p.sr)));
            dr.push(cell(&s, Rate::Dr, Some(p.dr)));
            csv.push(csv_row("by-others", &format!("{key} J={j}"), &s, p));
        }
        rows.extend([cr, sr, dr]);
    }
    if !rows.is_empty() {
        md += &emit(&r.opts.out, "by-others", &header, &rows, &csv, &CSV_HEADER)?;
        md += "\n";
    }
    Ok(md)
}

/// The S3 policies beyond the paper's recipe, each with what its row label says of it: the
/// shipped recipe (the guarded observation and the planner's demonstrations, 10 000 episodes:
/// d3qn-s1-guarded-dqfd-decay-long's flags with `--setting s3`) with S3's own zone weight
/// (α3 = α2 = 50), the same with a zone weight of its own (α3 100), one network distilled
/// from the α3 100 policy flying behind the shield (as d3qn-s1-distilled is from S1's ensemble),
/// and one distilled from S1's ensemble flying S3's missions behind the shield (`distil
/// --setting s3`: the teacher that collects).
pub const S3_BEYOND_PAPER: [(&str, &str); 4] = [
    ("d3qn-s3-guarded-dqfd-decay-long", "the shipped recipe"),
    (
        "d3qn-s3-guarded-dqfd-a3-100-long",
        "the shipped recipe with α3 100",
    ),
    (
        "d3qn-s3-distilled",
        "distilled from the α3 100 policy behind the shield",
    ),
    (
        "d3qn-s3-ensemble-taught",
        "distilled from the S1 ensemble behind the shield on S3's missions, noisy sensing, refusals labelled 30 below and every sensed UAV's clearance in training",
    ),
];

/// `names` joined as prose: "a", "a and b", "a, b and c".
fn in_prose(names: &[&str]) -> String {
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => (*last).to_string(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// Table V: CR with noisy observations at J = 20 (d3qn-s3; beyond the paper, the policies of
/// [`S3_BEYOND_PAPER`] below it).
pub(super) fn noise(r: &mut Runner) -> Result<String> {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## CR with noisy observations, J = 20 (paper Table V; d3qn-s3 and, beyond the paper, {}; T_t = 200 s)\n",
        in_prose(&S3_BEYOND_PAPER.map(|(name, _)| name))
    );
    let g = generator(200.0, (5, 10), (1.0, 3.0), (20, 20));
    let mut header = vec!["noise on".to_string()];
    header.extend(paper::noise::U.iter().map(|u| format!("u = {u}")));
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    // (policy, the suffix of its rows' labels and CSV keys: none for the paper's d3qn-s3)
    let policies =
        std::iter::once(("d3qn-s3", "")).chain(S3_BEYOND_PAPER.map(|(name, _)| (name, name)));
    for (name, suffix) in policies {
        let Some(f) = r.learned(name)? else {
            md += &missing(name);
            continue;
        };
        let label = |what: &str| {
            if suffix.is_empty() {
                what.to_string()
            } else {
                format!("{what}, {suffix}")
            }
        };
        let key = |what: &str| {
            if suffix.is_empty() {
                what.to_string()
            } else {
                format!("{suffix} {what}")
            }
        };
        let clean = r.cell(&f, &g, SensingNoise::default())?;
        csv.push(csv_row(
            "noise",
            &key("none"),
            &clean,
            PaperCell::cr(paper::noise::CLEAN),
        ));
        for (what, paper_row, pos, vel) in [
            ("positions", paper::noise::POSITION, true, false),
            ("velocities", paper::noise::VELOCITY, false, true),
            ("both", paper::noise::BOTH, true, true),
        ] {
            let mut row = vec![label(what)];
            for (k, &u) in paper::noise::U.iter().enumerate() {
                let noise = SensingNoise {
                    position: if pos { u } else { 0.0 },
                    velocity: if vel { u } else { 0.0 },
                };
                let s = r.cell(&f, &g, noise)?;
                row.push(cell(&s, Rate::Cr, Some(paper_row[k])));
                csv.push(csv_row(
                    "noise",
                    &key(&format!("{what} u={u}")),
                    &s,
                    PaperCell::cr(paper_row[k]),
                ));
            }
            rows.push(row);
        }
        rows.push(vec![
            label("none"),
            cell(&clean, Rate::Cr, Some(paper::noise::CLEAN)),
            "".into(),
            "".into(),
        ]);
    }
    if !rows.is_empty() {
        md += &emit(&r.opts.out, "noise", &header, &rows, &csv, &CSV_HEADER)?;
        md += "\n";
    }
    Ok(md)
}

/// Table VI's first block: the paper's four algorithms in S1 at the paper's seven's recipe
/// (2 000 episodes), in the paper's order.
pub const PAPER_ALGORITHMS: [&str; 4] = ["d3qn-s1", "dueling-s1", "ddqn-s1", "dqn-s1"];

/// The shipped recipe's four algorithms (beyond the paper's recipe: the guarded observation and
/// the planner's demonstrations, 10 000 episodes; the same flags and seed, only `--algo` differs).
pub const RECIPE_ALGORITHMS: [&str; 4] = [
    "d3qn-s1-guarded-dqfd-decay-long",
    "dueling-s1-guarded-dqfd-decay-long",
    "ddqn-s1-guarded-dqfd-decay-long",
    "dqn-s1-guarded-dqfd-decay-long",
];

/// The paper's seven's recipe run for the paper's 10 000 episodes (`*-s1-long`: the same flags,
/// only `--algo` differs, ε 0.5 → 0.05 over 8 000 episodes).
pub const PAPER_LENGTH_ALGORITHMS: [&str; 4] = [
    "d3qn-s1-long",
    "dueling-s1-long",
    "ddqn-s1-long",
    "dqn-s1-long",
];

/// Table VI: the four algorithms in S1 (the paper's recipe for 2 000 and for 10 000 episodes,
/// then the shipped recipe), and the planner beyond the paper.
pub(super) fn algorithms(r: &mut Runner) -> Result<String> {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Algorithms in setting S1 (paper Table VI; T_t = 100 s)\n"
    );
    let header: Vec<String> = ["", "SR", "DR", "DSR", "CR"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    let blocks: [([&str; 4], &str); 3] = [
        (PAPER_ALGORITHMS, ""),
        (
            PAPER_LENGTH_ALGORITHMS,
            ", the same recipe for the paper's 10 000 episodes",
        ),
        (
            RECIPE_ALGORITHMS,
            ", shipped recipe (beyond the paper: guarded + DQfD, 10 000 episodes)",
        ),
    ];
    for (names, suffix) in blocks {
        for (k, (name, label)) in names.iter().zip(paper::algorithms::NAMES).enumerate() {
            let Some(f) = r.learned(name)? else {
                md += &missing(name);
                continue;
            };
            let s = r.cell(
                &f,
                &generator(100.0, (5, 10), (1.0, 3.0), (2, 10)),
                SensingNoise::default(),
            )?;
            let p = PaperCell {
                sr: paper::algorithms::SR[k],
                dr: paper::algorithms::DR[k],
                cr: paper::algorithms::CR[k],
            };
            rows.push(vec![
                format!("{label}{suffix}"),
                cell(&s, Rate::Sr, Some(p.sr)),
                cell(&s, Rate::Dr, Some(p.dr)),
                cell(&s, Rate::Dsr, Some(paper::algorithms::DSR[k])),
                cell(&s, Rate::Cr, Some(p.cr)),
            ]);
            // The CSV has no quoting: the recipe's rows go by their policy's name.
            let key = if suffix.is_empty() { label } else { name };
            csv.push(csv_row("algorithms", key, &s, p));
        }
    }
    // Beyond the paper: the classical planners (no learning) every learned policy must beat.
    for (planner, label, key) in super::planners() {
        let s = r.cell(
            &planner,
            &generator(100.0, (5, 10), (1.0, 3.0), (2, 10)),
            SensingNoise::default(),
        )?;
        rows.push(vec![
            label.into(),
            cell(&s, Rate::Sr, None),
            pct(s.dr),
            pct(s.dsr),
            cell(&s, Rate::Cr, None),
        ]);
        csv.push(csv_row("algorithms", key, &s, PaperCell::NONE));
    }
    if !rows.is_empty() {
        md += &emit(&r.opts.out, "algorithms", &header, &rows, &csv, &CSV_HEADER)?;
        md += "\n";
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_joined_as_prose() {
        assert_eq!(in_prose(&[]), "");
        assert_eq!(in_prose(&["a"]), "a");
        assert_eq!(in_prose(&["a", "b"]), "a and b");
        assert_eq!(in_prose(&["a", "b", "c", "d"]), "a, b, c and d");
    }
}
