//! The training commands' arguments: `train` (with its algorithm and observation layout
//! values), `ensemble` and `distil`.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::{GeneratorArgs, SettingArg};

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
    /// `guarded-all` whose node slots hold only the member's own share of a team's nodes
    /// (the team planner's split; a team of one sees every node, as `guarded-all`).
    Team,
}

impl From<LayoutArg> for uav_core::config::ObservationLayout {
    fn from(a: LayoutArg) -> Self {
        match a {
            LayoutArg::Paper => Self::Paper,
            LayoutArg::Mapped => Self::Mapped,
            LayoutArg::Flagged => Self::Flagged,
            LayoutArg::Guarded => Self::Guarded,
            LayoutArg::GuardedAll => Self::GuardedAll,
            LayoutArg::Team => Self::Team,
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

/// `distil --teacher-planner` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlannerTeacherArg {
    /// The data-aware planner.
    Planner,
    /// The team planner: the nodes split among a team's members.
    PlannerTeam,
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
    /// The layout the teacher observes through instead of its file's, of the same length
    /// (e.g. `team`: a `guarded-all` teacher flies each team member on its own share).
    #[arg(long, value_enum)]
    pub teacher_layout: Option<LayoutArg>,
    /// Label with a planner's action scores instead of the teacher network's values
    /// (`planner`, or `planner-team`, which splits a team's nodes); the teacher file then only
    /// gives the environment (observation, rewards). Fly it behind the shield
    /// (--shielded-teacher), as the planner always flies.
    #[arg(long, value_enum)]
    pub teacher_planner: Option<PlannerTeacherArg>,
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
