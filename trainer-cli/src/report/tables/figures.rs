//! The trajectory figures like the paper's Figs. 6, 7, 8 and 10, flown by d3qn-s1.

use std::fmt::Write as _;

use anyhow::Result;
use uav_core::config::OthersConfig;
use uav_core::policy::{PolicyChoice, PolicyKind};
use uav_core::trajectory::simulate;

use super::Runner;

/// The trajectory figures (paper Figs. 6, 7, 8, 10) with d3qn-s1 (or the waypoint baseline).
pub(super) fn figures(r: &mut Runner) -> Result<String> {
    let mut md = String::from("## Trajectories (paper Figs. 6-8 and 10)\n\n");
    let (choice, label) = match r.learned("d3qn-s1")? {
        Some(p) => (p, "d3qn-s1"),
        None => (
            PolicyChoice::plain(PolicyKind::Waypoints),
            "nodes-as-waypoints (no d3qn-s1 policy)",
        ),
    };
    let env = choice.env(None, &OthersConfig::default());
    for fig in crate::report::paper_figures::paper_figures(r.opts.seed)? {
        let (file, caption) = (fig.stem, fig.caption);
        let trajs = fig
            .panels
            .iter()
            .map(|p| {
                let mut policy = choice.build();
                Ok((simulate(&env, &p.scenario, &mut policy)?, p.title.clone()))
            })
            .collect::<Result<Vec<_>>>()?;
        crate::report::trajectories::write_figure(&trajs, &r.opts.out.join(file))?;
        let outcomes: Vec<String> = trajs
            .iter()
            .map(|(t, title)| format!("{title}: {}", describe(&t.outcome)))
            .collect();
        let _ = writeln!(
            md,
            "**{caption}** ({label}). {}\n\n![{caption}](results/{file}.png)\n",
            outcomes.join("; ")
        );
    }
    Ok(md)
}

fn describe(o: &uav_core::trajectory::Outcome) -> String {
    let state = if o.success {
        format!("landed at {:.1} s", o.mission_time_s)
    } else if o.collided_uav {
        "collided".into()
    } else if o.collided_zone {
        "entered a zone".into()
    } else {
        "missed the deadline".into()
    };
    format!("{state}, {:.0} % of the data", 100.0 * o.data_ratio())
}
