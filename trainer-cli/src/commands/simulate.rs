//! `trainer-cli simulate`: fly scenarios and write trajectory files; a team's scenario
//! (`uavs`) flies one copy of the policy per member.

use std::io::Write;

use anyhow::{Context, Result};
use rayon::prelude::*;
use uav_core::EnvConfig;
use uav_core::policy::PolicyChoice;
use uav_core::scenario::Scenario;
use uav_core::trajectory::{Trajectory, simulate_team};

use crate::cli::SimulateArgs;
use crate::io;
use crate::policies;

pub fn run(args: SimulateArgs) -> Result<()> {
    let chosen = policies::choose(&args.policy)?;
    let (cfg, _) = super::env_config(&args.world, &chosen)?;
    let mut out = io::writer(args.out.as_deref())?;
    if let Some(path) = &args.scenario {
        let scenario = io::read_scenario(path)?;
        let traj = fly(&cfg, &scenario, &chosen).context("cannot simulate the scenario")?;
        serde_json::to_writer_pretty(&mut out, &traj)?;
        writeln!(out)?;
    } else if let Some(path) = &args.batch {
        let batch = io::read_batch(path)?;
        let pb = super::progress(batch.len() as u64, "simulating");
        let lines: Vec<Result<String>> = batch
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let traj = fly(&cfg, s, &chosen)
                    .with_context(|| format!("scenario {} of the batch", i + 1))?;
                pb.inc(1);
                Ok(if args.outcomes {
                    serde_json::to_string(&traj.outcome)?
                } else {
                    serde_json::to_string(&traj)?
                })
            })
            .collect();
        pb.finish_and_clear();
        for line in lines {
            writeln!(out, "{}", line?)?;
        }
    }
    out.flush()?;
    Ok(())
}

/// Flies `scenario` with one copy of `chosen` per member.
fn fly(
    cfg: &EnvConfig,
    scenario: &Scenario,
    chosen: &PolicyChoice,
) -> Result<Trajectory, uav_core::world::WorldError> {
    let mut policies: Vec<_> = (0..scenario.team_size()).map(|_| chosen.build()).collect();
    simulate_team(cfg, scenario, &mut policies)
}
