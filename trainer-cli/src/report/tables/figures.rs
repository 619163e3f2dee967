//! The trajectory figures like the paper's Figs. 6, 7, 8 and 10, flown by d3qn-s1.

use std::fmt::Write as _;

use anyhow::Result;
use uav_core::config::{GeneratorConfig, OthersConfig};
use uav_core::policy::{PolicyChoice, PolicyKind};
use uav_core::rng::{derive_seed, stream};
use uav_core::scenario::generate;
use uav_core::trajectory::simulate;

use super::{Runner, generator};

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
    let policy = || choice.build();
    let env = choice.env(None, &OthersConfig::default());
    let seed = r.opts.seed;
    let fly = |g: &GeneratorConfig,
               k: u64,
               title: String|
     -> Result<(uav_core::trajectory::Trajectory, String)> {
        let s = generate(g, &mut stream(derive_seed(seed, 1000 + k), 0))?;
        let mut p = policy();
        Ok((simulate(&env, &s, &mut p)?, title))
    };
    /// (file stem, caption, the missions and their titles).
    type Figure = (&'static str, &'static str, Vec<(GeneratorConfig, String)>);
    let figs: Vec<Figure> = vec![
        (
            "fig6-nodes",
            "N ∈ {8, 9, 10} nodes, D = 1, J ∈ [2, 10]",
            [8u32, 9, 10]
                .iter()
                .map(|&n| {
                    (
                        generator(100.0, (n, n), (1.0, 1.0), (2, 10)),
                        format!("{n} nodes"),
                    )
                })
                .collect(),
        ),
        (
            "fig7-data",
            "D ∈ {1, 2, 3} data units per node, N = 7, J = 2",
            [1.0f64, 2.0, 3.0]
                .iter()
                .map(|&d| {
                    (
                        generator(100.0, (7, 7), (d, d), (2, 2)),
                        format!("{d} data units"),
                    )
                })
                .collect(),
        ),
        (
            "fig8-others",
            "J ∈ {2, 10, 20} other UAVs, N = 6, D = 1",
            [2u32, 10, 20]
                .iter()
                .map(|&j| {
                    (
                        generator(100.0, (6, 6), (1.0, 1.0), (j, j)),
                        format!("{j} other UAVs"),
                    )
                })
                .collect(),
        ),
        (
            "fig10-threshold",
            "SNR threshold −5 dB and −4 dB, N = 5, D = 1, J = 2",
            [-5.0f64, -4.0]
                .iter()
                .map(|&t| {
                    (
                        GeneratorConfig {
                            snr_threshold_db: t,
                            ..generator(100.0, (5, 5), (1.0, 1.0), (2, 2))
                        },
                        format!("T_s = {t} dB"),
                    )
                })
                .collect(),
        ),
    ];
    for (k, (file, caption, panels)) in figs.into_iter().enumerate() {
        let trajs = panels
            .iter()
            .enumerate()
            .map(|(i, (g, t))| fly(g, (k * 10 + i) as u64, t.clone()))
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
