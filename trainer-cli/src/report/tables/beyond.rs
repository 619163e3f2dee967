//! Tables beyond the paper: every shipped policy plain and behind the safety shield, and the
//! baselines, the planner and d3qn-s1 in both worlds of other UAVs.

use anyhow::Result;
use uav_core::config::{OthersPreset, Setting};
use uav_core::observation::SensingNoise;
use uav_core::policy::{PolicyChoice, PolicyKind};
use uav_core::shield::ShieldConfig;

use super::baselines::NOCA_RECIPE;
use super::paper_tables::S3_BEYOND_PAPER;
use super::{Runner, generator};
use crate::report::cells::{CSV_HEADER, PaperCell, Rate, cell, csv_row, emit, missing, pct, ratio};

/// Beyond the paper: every shipped policy with and without the safety shield.
pub(super) fn shield(r: &mut Runner) -> Result<String> {
    let mut md = String::from(
        "## The safety shield (beyond the paper)\n\nEach policy at its own deadline, J in [2,10] and J = 20, as trained (plain) and behind `uav_core::shield` (margin 2: actions that would come within 2 of a sensed UAV over the next step, or enter a zone, are dropped before the argmax).\n\n",
    );
    let header: Vec<String> = [
        "policy",
        "J",
        "SR plain",
        "SR shielded",
        "CR plain",
        "CR shielded",
        "zone plain",
        "zone shielded",
        "DR plain",
        "DR shielded",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // (label, CSV key, plain, shielded, deadline): each shipped policy at its own deadline, then
    // what the shield alone achieves: the straight-line baseline behind it (no learning).
    let mut pairs = Vec::new();
    for name in [
        "d3qn-s1",
        "d3qn-s1-long",
        "d3qn-s1-flagged-long",
        "d3qn-s1-guarded-long",
        "d3qn-s1-guarded-dqfd-decay-long-seed2",
        "d3qn-s1-guarded-dqfd-ensemble",
        "d3qn-s1-distilled",
        "d3qn-noca-s1-distilled",
        "d3qn-s2",
        "d3qn-s3",
        "dueling-s1",
        "ddqn-s1",
        "dqn-s1",
        "d3qn-noca-s1",
        "d3qn-s1-masked",
    ]
    .into_iter()
    .chain(S3_BEYOND_PAPER.map(|(name, _)| name))
    .chain([NOCA_RECIPE])
    {
        match r.policies.get(name)? {
            Some(p) => {
                let deadline = p.setting().unwrap_or(Setting::S1).deadline_s();
                pairs.push((
                    name,
                    name,
                    p.clone(),
                    p.shielded(ShieldConfig::default())?,
                    deadline,
                ));
            }
            None => md += &missing(name),
        }
    }
    let straight = PolicyChoice::plain(PolicyKind::Straight);
    pairs.push((
        "straight (no learning)",
        "straight",
        straight.clone(),
        straight.shielded(ShieldConfig::default())?,
        Setting::S1.deadline_s(),
    ));
    let planner = PolicyChoice::planner();
    pairs.push((
        "data-aware planner (no learning)",
        "planner",
        planner.clone().unshielded(),
        planner,
        Setting::S1.deadline_s(),
    ));
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    for (label, key, plain_flier, shielded_flier, deadline) in &pairs {
        for j in [(2, 10), (20, 20)] {
            let g = generator(*deadline, (5, 10), (1.0, 3.0), j);
            let plain = r.cell(plain_flier, &g, SensingNoise::default())?;
            let shielded = r.cell(shielded_flier, &g, SensingNoise::default())?;
            let jl = if j.0 == j.1 {
                j.0.to_string()
            } else {
                format!("{}-{}", j.0, j.1)
            };
            rows.push(vec![
                label.to_string(),
                jl.clone(),
                pct(plain.sr),
                cell(&shielded, Rate::Sr, None),
                pct(plain.cr),
                cell(&shielded, Rate::Cr, None),
                pct(plain.zone_rate),
                pct(shielded.zone_rate),
                pct(plain.dr),
                pct(shielded.dr),
            ]);
            csv.push(csv_row(
                "shield",
                &format!("{key} J={jl} plain"),
                &plain,
                PaperCell::NONE,
            ));
            csv.push(csv_row(
                "shield",
                &format!("{key} J={jl} shielded"),
                &shielded,
                PaperCell::NONE,
            ));
        }
    }
    if !rows.is_empty() {
        md += &emit(&r.opts.out, "shield", &header, &rows, &csv, &CSV_HEADER)?;
        md += "\n";
    }
    Ok(md)
}

/// Beyond the paper: the baselines, the planner and d3qn-s1 in both worlds of other UAVs (the
/// calibrated default and the `non-cooperative` worst case), by J.
pub(super) fn worlds(r: &mut Runner) -> Result<String> {
    let mut md = String::from(
        "## The two worlds of other UAVs (beyond the paper)\n\nEach policy at T_t = 100 s in the calibrated world (the default: the other UAVs run ORCA at 5 Hz with a 0.175 margin, docs/CALIBRATION.md) and in the `non-cooperative` preset (one ORCA update per step on the typical UAV's previous velocity, no margin: the world before calibration, the worst case).\n\n",
    );
    let mut fliers = vec![
        PolicyChoice::plain(PolicyKind::Waypoints),
        PolicyChoice::plain(PolicyKind::Straight),
        PolicyChoice::planner(),
        PolicyChoice::planner_hover(),
    ];
    match r.learned("d3qn-s1")? {
        Some(p) => {
            fliers.push(p.clone());
            fliers.push(p.shielded(ShieldConfig::default())?);
        }
        None => md += &missing("d3qn-s1"),
    }
    let header: Vec<String> = [
        "policy",
        "J",
        "world",
        "SR",
        "DR",
        "CR",
        "zone entries",
        "timeouts",
        "mission time (s)",
        "time / bound",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    for flier in &fliers {
        for j in [(0, 0), (2, 10), (20, 20)] {
            let jl = if j.0 == j.1 {
                j.0.to_string()
            } else {
                format!("{}-{}", j.0, j.1)
            };
            for preset in OthersPreset::ALL {
                let g = generator(100.0, (5, 10), (1.0, 3.0), j);
                let s = r.cell_in(flier, &g, SensingNoise::default(), &preset.config())?;
                rows.push(vec![
                    flier.label(),
                    jl.clone(),
                    preset.name().to_string(),
                    cell(&s, Rate::Sr, None),
                    pct(s.dr),
                    cell(&s, Rate::Cr, None),
                    pct(s.zone_rate),
                    pct(s.timeout_rate),
                    format!("{:.2}", s.mission_time_s),
                    ratio(&s),
                ]);
                csv.push(csv_row(
                    "worlds",
                    &format!("{} J={jl} {}", flier.id(), preset.name()),
                    &s,
                    PaperCell::NONE,
                ));
            }
        }
    }
    md += &emit(&r.opts.out, "worlds", &header, &rows, &csv, &CSV_HEADER)?;
    md += "\n";
    Ok(md)
}
