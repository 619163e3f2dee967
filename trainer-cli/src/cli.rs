//! The command-line interface (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use uav_core::config::{GeneratorConfig, Range, Setting};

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
}

/// The policy to fly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PolicyName {
    /// Straight to the destination within the kinematic limits.
    Straight,
    /// The paper's nodes-as-waypoints baseline.
    Waypoints,
    /// The classical planner (beyond the paper): zone-aware tour, collection over the nodes,
    /// deadline-aware skipping, always behind the safety shield.
    Planner,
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
}

impl GeneratorArgs {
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
    /// with the test seed 2) as scenario files into DIR, with the menu `index.json` the app
    /// reads (`static/scenarios/`).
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

/// `--algo` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AlgoArg {
    /// Dueling double DQN.
    D3qn,
    /// Dueling DQN.
    Dueling,
    /// Double DQN.
    Ddqn,
    /// DQN.
    Dqn,
}

impl From<AlgoArg> for uav_core::qnet::Algo {
    fn from(a: AlgoArg) -> Self {
        match a {
            AlgoArg::D3qn => Self::D3qn,
            AlgoArg::Dueling => Self::Dueling,
            AlgoArg::Ddqn => Self::Ddqn,
            AlgoArg::Dqn => Self::Dqn,
        }
    }
}

/// `--layout` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LayoutArg {
    /// The paper's 59 floats.
    Paper,
    /// The paper's floats plus range readings and the absolute position.
    Mapped,
    /// `mapped` plus one zone flag per action: whether its step enters a no-fly zone or
    /// leaves the area (beyond the paper).
    Flagged,
    /// `flagged` plus one clearance per action to the UAVs in the neighbour slots over the
    /// next step (the shield's clearance, beyond the paper).
    Guarded,
    /// `guarded` with each clearance to every sensed UAV, not only the neighbour slots (what
    /// the shield checks, beyond the paper).
    GuardedAll,
}

impl From<LayoutArg> for uav_core::config::ObservationLayout {
    fn from(a: LayoutArg) -> Self {
        match a {
            LayoutArg::Paper => Self::Paper,
            LayoutArg::Mapped => Self::Mapped,
            LayoutArg::Flagged => Self::Flagged,
            LayoutArg::Guarded => Self::Guarded,
            LayoutArg::GuardedAll => Self::GuardedAll,
        }
    }
}

/// `trainer-cli train`. Flags left out keep the paper's / SPEC.md's values.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Run name: everything goes to RUNS/NAME.
    #[arg(long)]
    pub name: String,
    /// Continue RUNS/NAME from its last checkpoint (its config.json wins over other flags,
    /// except --episodes, which may extend the run).
    #[arg(long)]
    pub resume: bool,
    /// Folder of the runs.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Algorithm.
    #[arg(long, value_enum, default_value = "d3qn")]
    pub algo: AlgoArg,
    /// The paper's reward setting (also sets the deadline: 100 s for s1, 200 s otherwise).
    #[arg(long, value_enum, default_value = "s1")]
    pub setting: SettingArg,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Training episodes.
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Observation layout.
    #[arg(long, value_enum, default_value = "paper")]
    pub layout: LayoutArg,
    /// β of the progress term β·(d_g,t − d_g,t+1) (beyond the paper; 0 = off).
    #[arg(long)]
    pub progress: Option<f64>,
    /// The paper's ablation: no collision term R_c (α2 = 0) and no sensing of other UAVs in
    /// the state; other UAVs still fly and still count as collisions.
    #[arg(long)]
    pub no_collision_avoidance: bool,
    /// An environment config (JSON) overlaid on the setting's.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// A training config (JSON, fields of TrainConfig) overlaid on the defaults and flags.
    #[arg(long, value_name = "FILE")]
    pub train_config: Option<PathBuf>,
    /// Discount γ.
    #[arg(long)]
    pub gamma: Option<f64>,
    /// n of n-step returns (beyond the paper's 1).
    #[arg(long)]
    pub n_step: Option<usize>,
    /// Adam learning rate.
    #[arg(long)]
    pub lr: Option<f64>,
    /// Target network copied every N_r gradient steps.
    #[arg(long)]
    pub target_update: Option<u64>,
    /// Minibatch size.
    #[arg(long)]
    pub batch: Option<usize>,
    /// Replay memory capacity.
    #[arg(long)]
    pub replay: Option<usize>,
    /// Transitions before learning starts.
    #[arg(long)]
    pub learn_start: Option<usize>,
    /// ε at the start and at the end of its linear decay, and the decay's length in episodes.
    #[arg(long, num_args = 3, value_names = ["START", "END", "EPISODES"])]
    pub epsilon: Option<Vec<f64>>,
    /// Loss.
    #[arg(long, value_enum)]
    pub loss: Option<crate::train::Loss>,
    /// Hidden layer widths.
    #[arg(long, num_args = 1..)]
    pub hidden: Option<Vec<usize>>,
    /// Random generations for μ and σ.
    #[arg(long)]
    pub stats_samples: Option<u64>,
    /// Checkpoint every this many episodes.
    #[arg(long)]
    pub checkpoint_every: Option<u64>,
    /// Greedy validation every this many episodes (0: never), on this many episodes.
    #[arg(long, num_args = 2, value_names = ["EVERY", "EPISODES"])]
    pub validate: Option<Vec<u64>>,
    /// The learner's burn backend.
    #[arg(long, value_enum, default_value = "flex")]
    pub backend: crate::train::Backend,
    /// Learn from the planner's demonstrations (DQfD, beyond the paper): this many planner
    /// missions fill a demonstration memory.
    #[arg(long, value_name = "EPISODES")]
    pub demonstrations: Option<u64>,
    /// Share of every minibatch drawn from the demonstrations (default 0.25).
    #[arg(long, requires = "demonstrations")]
    pub demo_share: Option<f64>,
    /// Let the share decay linearly from --demo-share to END over EPISODES episodes (beyond
    /// DQfD's fixed share: the agent's own experience takes over late in the run).
    #[arg(long, num_args = 2, value_names = ["END", "EPISODES"], requires = "demonstrations")]
    pub demo_share_decay: Option<Vec<f64>>,
    /// Gradient steps on the demonstrations alone before the first episode.
    #[arg(long, requires = "demonstrations")]
    pub pretrain_steps: Option<u64>,
    /// The large-margin loss's margin (default 0.8) and weight (default 1).
    #[arg(long, num_args = 2, value_names = ["MARGIN", "WEIGHT"], requires = "demonstrations")]
    pub demo_margin: Option<Vec<f32>>,
    /// With --n-step > 1, also store every step as a 1-step transition (DQfD's two TD losses).
    #[arg(long)]
    pub td_both: bool,
    /// Draw each training episode's deadline uniformly from MIN..MAX seconds (validation keeps
    /// the setting's).
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"])]
    pub deadline_range: Option<Vec<f64>>,
    /// Train behind the safety shield (margin 2): explore, act and bootstrap only over the
    /// actions the shield could take; validated behind the shield, meant to fly behind it.
    #[arg(long)]
    pub shield_mask: bool,
    /// Random-mission options.
    #[command(flatten)]
    pub generator: GeneratorArgs,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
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
    /// shield and worlds (beyond the paper), figures.
    #[arg(long, num_args = 1..)]
    pub only: Vec<String>,
    /// Folder of the policy files (d3qn-s1.json, ...).
    #[arg(long, default_value = "static/policies")]
    pub policies: PathBuf,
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

/// `trainer-cli ensemble`.
#[derive(Debug, Args)]
pub struct EnsembleArgs {
    /// The member policy files (same algorithm, observation layout and action set).
    #[arg(required = true)]
    pub members: Vec<PathBuf>,
    /// Name recorded in the new file.
    #[arg(long)]
    pub name: String,
    /// Where to write the new policy file.
    #[arg(long)]
    pub out: PathBuf,
}

/// `trainer-cli distil`.
#[derive(Debug, Args)]
pub struct DistilArgs {
    /// The teacher policy file (usually an ensemble).
    pub teacher: PathBuf,
    /// Name recorded in the student's file (and its folder under --runs).
    #[arg(long)]
    pub name: String,
    /// Where to write the student's policy file (the last round's network).
    #[arg(long)]
    pub out: PathBuf,
    /// Folder of the runs: RUNS/NAME gets each round's network and distil.csv.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Seed of the data missions and the student's initial weights (never use the test
    /// seed 2).
    #[arg(long, default_value_t = 11)]
    pub seed: u64,
    /// Rounds of data collection (round 0 flown by the teacher, the rest by the student).
    #[arg(long, default_value_t = 5)]
    pub rounds: u32,
    /// Missions flown in each round.
    #[arg(long, default_value_t = 1000)]
    pub missions: u64,
    /// Share of random actions while collecting.
    #[arg(long, default_value_t = 0.05)]
    pub epsilon: f64,
    /// Passes over the data after each round.
    #[arg(long, default_value_t = 3)]
    pub epochs: u32,
    /// Minibatch size.
    #[arg(long, default_value_t = 256)]
    pub batch: usize,
    /// Adam learning rate.
    #[arg(long, default_value_t = 3e-4)]
    pub lr: f64,
    /// Hidden layer widths of the student.
    #[arg(long, num_args = 1.., default_values_t = [256usize, 256])]
    pub hidden: Vec<usize>,
    /// Greedy validation missions after each round (the trainer's validation seed).
    #[arg(long, default_value_t = 300)]
    pub validate: u64,
    /// Weight of the ranking loss (each observation's values centred, in units of their
    /// spread) beside the loss on the values; 0 regresses on the values alone.
    #[arg(long, default_value_t = 1.0)]
    pub ranking: f64,
    /// Distil the teacher as it flies behind the safety shield (its refused actions labelled
    /// below its allowed ones) into a student that flies without it.
    #[arg(long)]
    pub shielded_teacher: bool,
    /// The smallest gap the teacher's shield keeps to a sensed UAV over the next step (with
    /// --shielded-teacher).
    #[arg(
        long,
        value_name = "UNITS",
        default_value_t = uav_core::shield::ShieldConfig::default().margin,
        requires = "shielded_teacher"
    )]
    pub shield_margin: f64,
    /// How many times an observation where the teacher's shield refused an action counts in
    /// each pass over the data (the others once; with --shielded-teacher).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 1,
        requires = "shielded_teacher"
    )]
    pub refused_weight: u32,
    /// How far below the teacher's worst allowed action a refused one is labelled, in Q units
    /// (with --shielded-teacher).
    #[arg(
        long,
        value_name = "Q",
        default_value_t = crate::distil::DEFAULT_SHIELD_GAP,
        requires = "shielded_teacher"
    )]
    pub shield_gap: f32,
    /// The student senses the other UAVs with noise (on positions and velocities, u drawn per
    /// mission uniformly in [0, U]) while the teacher labels the clean state (Table V).
    #[arg(long, value_name = "U", default_value_t = 0.0)]
    pub noise: f64,
    /// The student's observation layout (default: the teacher's). `guarded-all` shows it each
    /// action's clearance to every sensed UAV, which is what the teacher's shield checks
    #[arg(long, value_enum)]
    pub layout: Option<LayoutArg>,
    /// The student's setting, recorded in its file, whose deadline the data and validation
    /// missions have (unless --deadline says otherwise). Default: the teacher's. A student of
    /// another setting keeps its teacher's rewards in its file: they are what it imitates.
    #[arg(long, value_enum)]
    pub setting: Option<SettingArg>,
    /// A student that does not sense the other UAVs (as `train --no-collision-avoidance`):
    /// the teacher's paths without its avoidance.
    #[arg(long)]
    pub blind: bool,
    /// The data missions' randomisation (the student's setting's deadline).
    #[command(flatten)]
    pub generator: GeneratorArgs,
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
