//! `trainer-cli figure`.

use anyhow::{Context, Result};
use uav_core::trajectory::simulate;

use crate::cli::FigureArgs;
use crate::io;
use crate::policies;

pub fn run(args: FigureArgs) -> Result<()> {
    let chosen = policies::choose(&args.policy)?;
    let (cfg, _) = super::env_config(&args.world, &chosen)?;
    let scenario = io::read_scenario(&args.scenario)?;
    let mut policy = chosen.build();
    let traj = simulate(&cfg, &scenario, &mut policy).context("cannot simulate the scenario")?;
    let title = format!("{} · {}", chosen.id(), args.scenario.display());
    let (svg, png) = crate::report::trajectories::write_figure(&[(traj, title)], &args.out)?;
    println!("wrote {} and {}", svg.display(), png.display());
    Ok(())
}
