//! The command-line interface (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use uav_core::config::{GeneratorConfig, Range, Setting};

mod sweep;
mod training;

pub use sweep::{
    SweepAction, SweepArgs, SweepGatherArgs, SweepPlanArgs, SweepRunArgs, SweepTasksArgs,
};
pub use training::{AlgoArg, DistilArgs, EnsembleArgs, LayoutArg, PlannerTeacherArg, TrainArgs};

/// skyharvest: a UAV that learns to collect IoT data on its way to landing while dodging
/// other UAVs (Wang et al., IEEE IoT Journal 2022).
#[derive(Debug, Parser)]
#[command(name = "trainer-cli", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly a scenario (or a JSON-lines batch) with a policy and write the trajectory file.
    Simulate(SimulateArgs),
    /// Run many episodes on all cores and report SR, DR, DSR, CR and mission time.
    Eval(EvalArgs),
    /// Generate random scenarios, or check scenario files.
    Scenario(ScenarioArgs),
    /// Train a policy (D3QN, Dueling DQN, DDQN or DQN) and export it.
    Train(Box<TrainArgs>),
    /// Draw a run's training curves (the paper's Fig. 5) as SVG and PNG.
    Plot(PlotArgs),
    /// Recompute the paper's tables with the shipped policies (and write docs/RESULTS.md).
    Tables(TablesArgs),
    /// Draw a trajectory figure (like the paper's Figs. 6-8) of a scenario flown by a policy.
    Figure(FigureArgs),
    /// Merge trained policy files of one layout into one policy that averages their Q values
    /// (beyond the paper).
    Ensemble(EnsembleArgs),
    /// Train one network of the paper's shape to decide as a teacher policy (an ensemble)
    /// does: policy distillation with DAgger rounds (beyond the paper).
    Distil(DistilArgs),
    /// Run a recipe file (recipes/*.toml): a shipped policy's whole pipeline (training runs,
    /// ensemble, distillation), end to end; run it again to resume after an interruption.
    Recipe(RecipeArgs),
    /// Many runs as one sweep (sweeps/*.toml: stages x a grid of values): plan it into tasks and
    /// a Slurm array script, run a task (or all of them on this machine), gather the table.
    Sweep(SweepArgs),
}

/// The policy to fly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PolicyName {
    /// Straight to the destination within the kinematic limits.
    Straight,
    /// The paper's nodes-as-waypoints baseline.
    Waypoints,
    /// The data-aware planner (beyond the paper): a route through the nodes' radio ranges
    /// chosen by simulating the mission, collection on the way, deadline-aware skipping,
    /// always behind the safety shield.
    Planner,
    /// The hovering planner: a zone-aware tour over the nodes, hovering above each until it is
    /// empty, deadline-aware skipping, always behind the safety shield.
    PlannerHover,
    /// The team planner: for a team's mission (`uavs`), the nodes split among the members
    /// before take-off to balance their missions, each member flying the data-aware planner on
    /// its share behind the shield; with one UAV, the planner.
    PlannerTeam,
    /// A trained network (any of the four algorithms), from --weights.
    D3qn,
}

/// A policy and, for a learned one, its file.
#[derive(Debug, Args, Clone)]
pub struct PolicyArgs {
    /// The policy to fly.
    #[arg(long, value_enum)]
    pub policy: PolicyName,
    /// The policy file of `--policy d3qn` (e.g. static/policies/d3qn-s1.json).
    #[arg(long, value_name = "FILE", required_if_eq("policy", "d3qn"))]
    pub weights: Option<PathBuf>,
    /// Fly behind the safety shield (beyond the paper): actions that would come within
    /// --shield-margin of a sensed UAV over the next step, or enter a no-fly zone, are dropped
    /// before the best-scored one is taken. For d3qn and straight; the planner always has it.
    #[arg(long)]
    pub shield: bool,
    /// The shield's margin (gap between discs). Default 2.
    #[arg(long, value_name = "UNITS", default_value_t = 2.0)]
    pub shield_margin: f64,
}

/// Options shared by every command that builds a world.
#[derive(Debug, Args)]
pub struct WorldArgs {
    /// The paper's hyper-parameter setting (reward weights; default deadline 100 s for s1, 200 s
    /// for s2 and s3). Default: a learned policy's own, else s1.
    #[arg(long, value_enum)]
    pub setting: Option<SettingArg>,
    /// The other UAVs' world: `calibrated` (the default: ORCA at 5 Hz with a 0.175 margin, as
    /// calibrated to the paper's baselines) or `non-cooperative` (the worst case: one ORCA
    /// update per step, no margin).
    #[arg(long, value_name = "PRESET", default_value = "calibrated")]
    pub others_preset: uav_core::config::OthersPreset,
    /// An environment config (JSON, fields of uav_core::config::EnvConfig; missing fields keep
    /// the SPEC defaults). Applied after --setting and --others-preset.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

/// `--setting` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SettingArg {
    /// α2 = 10, d_b = 0.2, T_t = 100 s.
    S1,
    /// α2 = 30, d_b = 1, T_t = 200 s.
    S2,
    /// α2 = 50, d_b = 10, T_t = 200 s.
    S3,
}

impl From<SettingArg> for Setting {
    fn from(s: SettingArg) -> Self {
        match s {
            SettingArg::S1 => Setting::S1,
            SettingArg::S2 => Setting::S2,
            SettingArg::S3 => Setting::S3,
        }
    }
}

/// The paper's per-episode randomisation, with its ranges as flags.
#[derive(Debug, Args, Clone)]
pub struct GeneratorArgs {
    /// Number of IoT nodes N: MIN MAX.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], default_values_t = [5u32, 10])]
    pub nodes: Vec<u32>,
    /// Number of other UAVs J: MIN MAX.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], default_values_t = [2u32, 10])]
    pub others: Vec<u32>,
    /// Data per node D^L_0 (uniform): MIN MAX.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], default_values_t = [1.0f64, 3.0])]
    pub data: Vec<f64>,
    /// Mission deadline T_t in s (default: the setting's, 100 s for s1, 200 s otherwise).
    #[arg(long)]
    pub deadline: Option<f64>,
    /// SNR threshold T_s in dB.
    #[arg(long, default_value_t = -5.0, allow_hyphen_values = true)]
    pub snr_threshold: f64,
    /// Random maps (beyond the paper): each scenario draws MIN to MAX rectangular no-fly zones
    /// (sides 8 to 25, at least 5 apart and from the departure and landing areas) instead of
    /// the fixed map.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"])]
    pub random_zones: Option<Vec<u32>>,
    /// A team of K harvesting UAVs (`uavs`), or K drawn per scenario in [K, MAX]; 1 to 8
    /// (SPEC.md, "Teams"). Default 1: the paper's one UAV (`uav`).
    #[arg(long, num_args = 1..=2, value_names = ["K", "MAX"])]
    pub team: Vec<u32>,
}

impl GeneratorArgs {
    /// [`GeneratorArgs::to_config`] for a command that flies one harvesting UAV (`command`,
    /// for the refusal): `--team` above 1 is refused.
    pub fn one_uav_config(
        &self,
        setting: Setting,
        command: &str,
    ) -> anyhow::Result<GeneratorConfig> {
        let g = self.to_config(setting)?;
        anyhow::ensure!(
            g.team.max == 1,
            "--team: `{command}` flies one harvesting UAV; fly a team with `eval --team` or `simulate`"
        );
        Ok(g)
    }

    /// The generator config these flags describe.
    pub fn to_config(&self, setting: Setting) -> anyhow::Result<GeneratorConfig> {
        let mut g = GeneratorConfig::for_setting(setting);
        g.nodes = Range::new(self.nodes[0], self.nodes[1]);
        g.others = Range::new(self.others[0], self.others[1]);
        g.data = Range::new(self.data[0], self.data[1]);
        if let Some(d) = self.deadline {
            anyhow::ensure!(
                d > 0.0 && d <= uav_core::scenario::limits::DEADLINE_S,
                "--deadline must be in (0, 10000], got {d}"
            );
            g.deadline_s = d;
        }
        g.snr_threshold_db = self.snr_threshold;
        if let [k, rest @ ..] = self.team.as_slice() {
            let max = rest.first().copied().unwrap_or(*k);
            anyhow::ensure!(
                1 <= *k && *k <= max && max as usize <= uav_core::radio::MAX_TEAM,
                "--team: need 1 <= K <= MAX <= {}, got {k} {max}",
                uav_core::radio::MAX_TEAM
            );
            g.team = Range::new(*k, max);
        }
        if let Some(n) = &self.random_zones {
            anyhow::ensure!(
                n[0] <= n[1] && n[1] <= 20,
                "--random-zones: need MIN <= MAX <= 20, got {} {}",
                n[0],
                n[1]
            );
            g.random_zones = Some(uav_core::config::RandomZonesConfig {
                count: Range::new(n[0], n[1]),
                ..Default::default()
            });
        }
        anyhow::ensure!(
            g.nodes.min <= g.nodes.max,
            "--nodes: MIN {} is above MAX {}",
            g.nodes.min,
            g.nodes.max
        );
        anyhow::ensure!(
            g.others.min <= g.others.max,
            "--others: MIN {} is above MAX {}",
            g.others.min,
            g.others.max
        );
        anyhow::ensure!(
            g.data.min > 0.0 && g.data.min <= g.data.max,
            "--data: need 0 < MIN <= MAX, got {} {}",
            g.data.min,
            g.data.max
        );
        Ok(g)
    }
}

/// `trainer-cli simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// A scenario file (JSON, SPEC.md version 1).
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "batch",
        required_unless_present = "batch"
    )]
    pub scenario: Option<PathBuf>,
    /// A JSON-lines batch of scenarios; writes one trajectory per line, in order.
    #[arg(long, value_name = "FILE")]
    pub batch: Option<PathBuf>,
    /// The policy.
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// Where to write (default: standard output).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// With --batch, write one outcome per line instead of whole trajectories.
    #[arg(long, requires = "batch")]
    pub outcomes: bool,
    /// World options.
    #[command(flatten)]
    pub world: WorldArgs,
}

/// `trainer-cli eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The policy.
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// Evaluate the scenarios of a JSON-lines batch.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "random",
        required_unless_present = "random"
    )]
    pub batch: Option<PathBuf>,
    /// Evaluate this many random scenarios (the paper's randomisation).
    #[arg(long, value_name = "EPISODES")]
    pub random: Option<u64>,
    /// Seed of the random scenarios (episode i uses a seed derived from it and i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Random-mission options.
    #[command(flatten)]
    pub generator: GeneratorArgs,
    /// World options.
    #[command(flatten)]
    pub world: WorldArgs,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// `trainer-cli scenario`.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// Generate random scenarios (the paper's randomisation).
    #[arg(
        long,
        conflicts_with_all = ["check", "paper_figures"],
        required_unless_present_any = ["check", "paper_figures"]
    )]
    pub random: bool,
    /// Write the missions of the paper's Figs. 6, 7, 8 and 10 (the ones `tables` flies, drawn
    /// with the test seed 2) and two team missions as scenario files into DIR, with the menu
    /// `index.json` the app reads (`static/scenarios/`).
    #[arg(long, value_name = "DIR", conflicts_with = "check")]
    pub paper_figures: Option<PathBuf>,
    /// Check scenario files (JSON or JSON lines) and report the first problem of each.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub check: Vec<PathBuf>,
    /// Seed of the generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How many scenarios; more than one are written as JSON lines.
    #[arg(long, default_value_t = 1)]
    pub count: u64,
    /// Random-mission options.
    #[command(flatten)]
    pub generator: GeneratorArgs,
    /// The setting whose deadline is the default.
    #[arg(long, value_enum, default_value = "s1")]
    pub setting: SettingArg,
}

/// `trainer-cli plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Run folders (RUNS/NAME) or metrics CSV files; several are drawn together.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Output path without extension (default: RUN/curves): writes .svg and .png.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Window of the moving averages, in episodes.
    #[arg(long, default_value_t = 100)]
    pub window: usize,
}

/// `trainer-cli tables`.
#[derive(Debug, Args)]
pub struct TablesArgs {
    /// Episodes per cell.
    #[arg(long, default_value_t = 5000)]
    pub episodes: u64,
    /// Seed of the test scenarios (the paper's tables: 5000 random realisations).
    #[arg(long, default_value_t = 2)]
    pub seed: u64,
    /// Compute only these tables: by-nodes, by-data, by-others, noise, algorithms, baselines,
    /// shield, worlds, mission-time and teams (beyond the paper), figures.
    #[arg(long, num_args = 1..)]
    pub only: Vec<String>,
    /// Folders of the policy files, searched in order for NAME.json and NAME/policy.json: the
    /// app's lineup, then every other kept run.
    #[arg(long, num_args = 1.., default_values = ["static/policies", "docs/training"])]
    pub policies: Vec<PathBuf>,
    /// Folder for the tables (Markdown and CSV) and figures.
    #[arg(long, default_value = "docs/results")]
    pub out: PathBuf,
    /// Where to write the assembled results (with the hand-written reading of
    /// OUT/reading.md, if present). Not written with --only.
    #[arg(long, default_value = "docs/RESULTS.md")]
    pub results: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Fly nothing: rebuild --results from OUT/reading.md and the OUT/tables.md of the last
    /// full run (its header, with that run's episodes, seed and time, is kept), after an edit
    /// of the hand-written reading. Refused when --results does not hold OUT/tables.md as it is.
    #[arg(long, conflicts_with_all = ["only", "episodes", "seed", "threads"])]
    pub reading_only: bool,
}

/// `trainer-cli figure`.
#[derive(Debug, Args)]
pub struct FigureArgs {
    /// The scenario file.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// The policy.
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// Output (.svg; a .png is written beside it).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// World options.
    #[command(flatten)]
    pub world: WorldArgs,
}

/// `trainer-cli recipe`.
#[derive(Debug, Args)]
pub struct RecipeArgs {
    /// The recipe file (e.g. recipes/d3qn-s1-best.toml).
    pub file: PathBuf,
    /// Folder of the runs (`{runs}` in the recipe's commands).
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Where to write the policy the recipe ships (default: RUNS/recipes/POLICY.json; to ship
    /// it to the app, static/policies/POLICY.json).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the stages and what running them would do, and run nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Run the first stage for the recipe's `check.episodes` episodes (in a temporary folder)
    /// and compare them row for row with the record of this CPU class: fails, naming the first
    /// episode and column that differ, when training numerics changed. Ships nothing.
    #[arg(long, conflicts_with = "dry_run")]
    pub check: bool,
    /// With --check: also write the brief run's metrics.csv here (a record for a CPU class the
    /// recipe has none for; add it to the recipe's [check] table).
    #[arg(long, value_name = "FILE", requires = "check")]
    pub record: Option<PathBuf>,
}
