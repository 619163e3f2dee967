//! `trainer-cli sweep`'s arguments: `plan`, `run` and `gather`.

use std::path::PathBuf;

use clap::{Args, Subcommand};

/// `trainer-cli sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// What to do with the sweep.
    #[command(subcommand)]
    pub action: SweepAction,
}

/// The three steps of a sweep.
#[derive(Debug, Subcommand)]
pub enum SweepAction {
    /// List a sweep file's tasks, one name a line (--json: every task's values, stages and
    /// network), without planning it.
    Tasks(SweepTasksArgs),
    /// Expand a sweep file (sweeps/*.toml) into its tasks and write DIR/tasks.json and the
    /// Slurm array script DIR/sweep.sbatch (`sbatch DIR/sweep.sbatch` submits it).
    Plan(SweepPlanArgs),
    /// Run one task (what the array script calls with $SLURM_ARRAY_TASK_ID), or with --local
    /// every task not yet done on this machine. A finished task is skipped; an interrupted one
    /// (SIGTERM, Ctrl-C) checkpoints, exits with status 75 and resumes when run again.
    Run(SweepRunArgs),
    /// Evaluate every task's network and write DIR/results.md and DIR/results.csv; refused,
    /// naming them, while tasks are missing or failed.
    Gather(SweepGatherArgs),
}

/// `trainer-cli sweep tasks`.
#[derive(Debug, Args)]
pub struct SweepTasksArgs {
    /// The sweep file.
    pub file: PathBuf,
    /// Print the tasks as one JSON array (index, name, vars, stages, network, kept).
    #[arg(long)]
    pub json: bool,
}

/// `trainer-cli sweep plan`.
#[derive(Debug, Args)]
pub struct SweepPlanArgs {
    /// The sweep file.
    pub file: PathBuf,
    /// The sweep's folder: its tasks, the array script, the runs (DIR/runs), the finished
    /// networks (DIR/done), the logs and the results.
    #[arg(long)]
    pub out: PathBuf,
}

/// `trainer-cli sweep run`.
#[derive(Debug, Args)]
pub struct SweepRunArgs {
    /// The sweep's folder (written by `sweep plan`).
    pub dir: PathBuf,
    /// The task to run (0-based, as Slurm's array index).
    #[arg(long, required_unless_present = "local", conflicts_with = "local")]
    pub task: Option<usize>,
    /// Run every task that is not done on this machine, --parallel at a time (each in its own
    /// process, its log in DIR/logs/task-I.log).
    #[arg(long)]
    pub local: bool,
    /// With --local: how many tasks at once (a training run is about one core).
    #[arg(long, default_value_t = 2, requires = "local")]
    pub parallel: usize,
    /// With --local: run only these tasks (by name, in the sweep's order).
    #[arg(long, num_args = 1.., value_name = "NAME", requires = "local")]
    pub only: Vec<String>,
}

/// `trainer-cli sweep gather`.
#[derive(Debug, Args)]
pub struct SweepGatherArgs {
    /// The sweep's folder.
    pub dir: PathBuf,
    /// For a task this sweep has not finished, evaluate the network the project keeps for it
    /// (the sweep file's `task.kept`) instead of refusing.
    #[arg(long)]
    pub kept: bool,
}
