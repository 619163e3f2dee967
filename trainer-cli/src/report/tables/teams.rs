//! Beyond the paper: teams of K harvesting UAVs (SPEC.md, "Teams"), K = 1 to 4, on the same
//! missions for every policy: N uniform in [5K, 10K] nodes (the paper's load per member), and
//! N = 20 fixed (what each added member buys), D in [1, 3], J in [2, 10], T_t = 100 s, the
//! default map. SR, DR, CR (any collision, then team-mate and other-UAV collisions apart), the
//! mission time (the last landing) with its interval and its ratio to the team's lower bound.

use anyhow::Result;
use uav_core::config::{GeneratorConfig, Range};
use uav_core::policy::PolicyChoice;
use uav_core::shield::ShieldConfig;

use super::{Runner, generator};
use crate::report::cells::{CSV_HEADER, PaperCell, Rate, cell, csv_row, emit, missing, pct, ratio};

/// The single-UAV policy whose copies fly the uncoordinated baseline: the lineup's best.
const COPIED: &str = "d3qn-s1-distilled";

/// The learned team policy (one network every member flies).
const LEARNED_TEAM: &str = "d3qn-team";

/// Missions per cell, at most: the team planner plans each member's share at reset and
/// re-simulates its route every step: a mission at K = 4 and N = 20-40 costs it about 0.15 s.
pub const TEAM_EPISODES: u64 = 1000;

/// Team sizes of the table.
const TEAMS: [u32; 4] = [1, 2, 3, 4];

/// N's range for a team of K.
type Load = fn(u32) -> (u32, u32);

/// The two node loads: a label and N's range for a team of K.
fn loads() -> [(&'static str, Load); 2] {
    [
        ("N in [5K, 10K]", |k| (5 * k, 10 * k)),
        ("N = 20", |_| (20, 20)),
    ]
}

/// The missions of a team of `k` with `nodes`.
fn team_generator(k: u32, nodes: (u32, u32)) -> GeneratorConfig {
    GeneratorConfig {
        team: Range::new(k, k),
        ..generator(100.0, nodes, (1.0, 3.0), (2, 10))
    }
}

pub(super) fn teams(r: &mut Runner) -> Result<String> {
    let episodes = r.opts.episodes.min(TEAM_EPISODES);
    let mut md = format!(
        "## Teams of harvesting UAVs (beyond the paper)\n\nK members share one mission; none talks to another, each decides from its own view (its airborne team mates are sensed UAVs like the others). A mission succeeds when every member lands in time with no collision and no zone entry; DR is the team's data over the total; CR counts a mission with any collision, then the team-mate and the other-UAV collisions apart; mission time is the last landing, and its bound the longest member's flight or the data over K links, whichever is longer. {episodes} missions per cell (seed {}), the same missions for every policy; J in [2, 10], D in [1, 3], T_t = 100 s.\n\n",
        r.opts.seed
    );
    let mut fliers: Vec<(String, String, PolicyChoice)> = Vec::new();
    match r.learned(COPIED)? {
        Some(p) => {
            fliers.push((
                format!("K copies of {COPIED}, plain"),
                COPIED.into(),
                p.clone(),
            ));
            fliers.push((
                format!("K copies of {COPIED} + shield"),
                format!("{COPIED}+shield"),
                p.shielded(ShieldConfig::default())?,
            ));
        }
        None => md += &missing(COPIED),
    }
    fliers.push((
        "team planner + shield (planner-team)".into(),
        "planner-team".into(),
        PolicyChoice::team_planner(),
    ));
    fliers.push((
        "team planner without its shield".into(),
        "planner-team-unshielded".into(),
        PolicyChoice::team_planner().unshielded(),
    ));
    match r.learned(LEARNED_TEAM)? {
        Some(p) => {
            fliers.push((
                format!("{LEARNED_TEAM}, plain"),
                LEARNED_TEAM.into(),
                p.clone(),
            ));
            fliers.push((
                format!("{LEARNED_TEAM} + shield"),
                format!("{LEARNED_TEAM}+shield"),
                p.shielded(ShieldConfig::default())?,
            ));
        }
        None => md += &missing(LEARNED_TEAM),
    }
    let header: Vec<String> = [
        "policy",
        "K",
        "SR",
        "DR",
        "CR",
        "CR, team mates",
        "CR, other UAVs",
        "mission time (s)",
        "time / bound",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for (load, nodes) in loads() {
        let mut rows = Vec::new();
        let mut csv = Vec::new();
        for (label, key, flier) in &fliers {
            for k in TEAMS {
                let g = team_generator(k, nodes(k));
                let (s, t) = r.team_cell(flier, &g, episodes)?;
                rows.push(vec![
                    label.clone(),
                    k.to_string(),
                    cell(&s, Rate::Sr, None),
                    pct(s.dr),
                    cell(&s, Rate::Cr, None),
                    pct(t.cr_mate),
                    pct(t.cr_other),
                    format!("{:.2} ± {:.2}", s.mission_time_s, s.mission_time_half_ci_s),
                    ratio(&s),
                ]);
                csv.push(csv_row(
                    "teams",
                    &format!("{key} K={k} {load}"),
                    &s,
                    PaperCell::NONE,
                ));
            }
        }
        md += &format!("### {load}\n\n");
        let name = if load.starts_with("N =") {
            "teams-n20"
        } else {
            "teams"
        };
        md += &emit(&r.opts.out, name, &header, &rows, &csv, &CSV_HEADER)?;
        md += "\n";
    }
    Ok(md)
}
