//! Everything a training run depends on, saved as `runs/NAME/config.json`.

use serde::{Deserialize, Serialize};
use uav_core::config::{EnvConfig, GeneratorConfig, Setting};
use uav_core::qnet::Algo;

/// The loss between Q(s, a) and y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Loss {
    /// Mean squared error, as the paper writes it.
    Mse,
    /// Huber (smooth L1, δ = 1).
    Huber,
}

/// The burn CPU backend the learner runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// burn-flex, pure Rust (the default).
    Flex,
    /// burn-ndarray (deprecated in burn 0.22, offered for comparison); in a trainer built with
    /// the `ndarray` feature (`cargo build --release --workspace --features trainer-cli/ndarray`).
    Ndarray,
}

impl Backend {
    /// Whether this build has the backend (ndarray only with the `ndarray` feature: compiling
    /// burn-ndarray takes longer than the rest of the workspace's dependencies together).
    pub fn available(self) -> bool {
        match self {
            Backend::Flex => true,
            Backend::Ndarray => cfg!(feature = "ndarray"),
        }
    }

    /// The device. Panics for a backend this build does not have (`available`; a training
    /// config is checked for it before its first episode).
    pub fn device(self) -> burn::tensor::Device {
        match self {
            Backend::Flex => burn::tensor::Device::flex(),
            #[cfg(feature = "ndarray")]
            #[allow(deprecated)]
            Backend::Ndarray => burn::tensor::Device::ndarray(),
            #[cfg(not(feature = "ndarray"))]
            Backend::Ndarray => panic!("this trainer-cli was built without the ndarray feature"),
        }
    }
}

/// A training run's configuration. Defaults are the paper's (IV-A) and SPEC.md's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Run name (its folder under the runs directory).
    pub name: String,
    /// Algorithm. Default D3QN.
    pub algo: Algo,
    /// Reward setting. Default S1.
    pub setting: Setting,
    /// Seed of everything random in the run. Default 1.
    pub seed: u64,
    /// Training episodes N_e. Default 10 000.
    pub episodes: u64,
    /// The environment (reward weights, observation layout, ...).
    pub env: EnvConfig,
    /// The per-episode randomisation (IV-B).
    pub generator: GeneratorConfig,
    /// Hidden layer widths. Default [256, 256].
    pub hidden: Vec<usize>,
    /// Discount γ. Default 0.99.
    pub gamma: f64,
    /// n of n-step returns (beyond the paper, which bootstraps after one step). Default 1.
    #[serde(default = "one")]
    pub n_step: usize,
    /// Adam learning rate. Default 3e-4.
    pub lr: f64,
    /// L2 regularisation. Default 1e-4.
    pub l2: f64,
    /// Adam ε. Default 1e-8.
    pub adam_epsilon: f32,
    /// Loss. Default MSE (the paper's).
    pub loss: Loss,
    /// Minibatch N_b. Default 256.
    pub batch: usize,
    /// Replay memory capacity. Default 10^6.
    pub replay: usize,
    /// Transitions collected before learning starts. Default 1000.
    pub learn_start: usize,
    /// Target network copied from the online one every N_r gradient steps. Default 2000.
    pub target_update: u64,
    /// ε at the first episode. Default 0.5.
    pub eps_start: f64,
    /// ε from episode `eps_episodes` on. Default 0.1.
    pub eps_end: f64,
    /// Episodes over which ε decays linearly. Default: all of them.
    pub eps_episodes: u64,
    /// Whether a transition cut by the deadline bootstraps from s'. The state holds the time
    /// left, so the deadline is part of the MDP and by default it does not. Default false.
    pub bootstrap_truncated: bool,
    /// Random generations for μ and σ (Algorithm 1, line 5). Default 10^6.
    pub stats_samples: u64,
    /// Checkpoint every this many episodes. Default 100.
    pub checkpoint_every: u64,
    /// Greedy validation every this many episodes (0: never). Default 250.
    pub eval_every: u64,
    /// Validation episodes (on seeds of their own, never the test seed). Default 300.
    pub eval_episodes: u64,
    /// The learner's backend. Default flex.
    pub backend: Backend,
    /// Demonstrations from the classical planner (DQfD, beyond the paper). Default off.
    #[serde(default)]
    pub demonstrations: DemoConfig,
    /// With `n_step` > 1, store each step both as a 1-step and as an n-step transition (DQfD's
    /// two TD losses, weighted equally). Default false.
    #[serde(default)]
    pub td_both: bool,
    /// Draw each training episode's deadline T_t uniformly from [min, max] (beyond the paper:
    /// one policy for both deadlines of Table II); validation keeps the generator's. Default
    /// none.
    #[serde(default)]
    pub deadline_range: Option<[f64; 2]>,
    /// Train behind the safety shield (beyond the paper): the agent explores and acts only
    /// among the actions the shield could take, and targets bootstrap over those actions in
    /// s' (the max over the shield's set). The policy is meant to fly behind the shield and
    /// is validated there. Default none (the paper's unmasked training).
    #[serde(default)]
    pub shield_mask: Option<uav_core::shield::ShieldConfig>,
}

/// Learning from the planner's demonstrations (Hester et al., "Deep Q-learning from
/// Demonstrations", AAAI 2018): the planner's episodes fill a demonstration memory that is
/// never overwritten; the network is pre-trained on it alone, then every minibatch holds a
/// fixed share of demonstrations (or one that decays linearly to `share_end`), on which a
/// large-margin loss pulls the demonstrated action's Q value above every other action's by
/// `margin`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemoConfig {
    /// Planner episodes in the demonstration memory (0: no demonstrations). Default 0.
    pub episodes: u64,
    /// Share of every minibatch drawn from the demonstrations (at the first episode, when it
    /// decays). Default 0.25.
    pub share: f64,
    /// The share after `share_episodes` episodes of linear decay from `share` (beyond DQfD's
    /// fixed share); none keeps `share` throughout. Default none.
    pub share_end: Option<f64>,
    /// Length of the share's decay in episodes. Default 0.
    pub share_episodes: u64,
    /// Gradient steps on demonstrations alone before the first episode. Default 0.
    pub pretrain_steps: u64,
    /// The margin l(a_E, a) for a ≠ a_E. Default 0.8 (DQfD's).
    pub margin: f32,
    /// Weight λ_E of the large-margin loss. Default 1.
    pub weight: f32,
}

impl DemoConfig {
    /// The share of demonstrations in the minibatches of episode `e`: `share`, or its linear
    /// decay to `share_end` over `share_episodes` episodes.
    pub fn share_at(&self, e: u64) -> f64 {
        match self.share_end {
            None => self.share,
            Some(end) if self.share_episodes == 0 || e >= self.share_episodes => end,
            Some(end) => self.share + (end - self.share) * e as f64 / self.share_episodes as f64,
        }
    }
}

impl Default for DemoConfig {
    fn default() -> Self {
        Self {
            episodes: 0,
            share: 0.25,
            share_end: None,
            share_episodes: 0,
            pretrain_steps: 0,
            margin: 0.8,
            weight: 1.0,
        }
    }
}

fn one() -> usize {
    1
}

/// The most hidden layers a trained network may have.
pub const MAX_HIDDEN_LAYERS: usize = 8;
/// The most units a hidden layer may have.
pub const MAX_UNITS: usize = 4096;
/// The largest replay memory, in transitions.
pub const MAX_REPLAY: usize = 10_000_000;
/// The most demonstration episodes.
pub const MAX_DEMONSTRATIONS: u64 = 100_000;
/// The longest training config or config overlay in bytes (a run's `config.json` is a few KB):
/// a longer one is refused before it is parsed.
pub const MAX_CONFIG_BYTES: usize = 256 << 10;

impl TrainConfig {
    /// The defaults for `algo` in `setting`.
    pub fn new(name: &str, algo: Algo, setting: Setting) -> Self {
        Self {
            name: name.to_string(),
            algo,
            setting,
            seed: 1,
            episodes: 10_000,
            env: EnvConfig::for_setting(setting),
            generator: GeneratorConfig::for_setting(setting),
            hidden: vec![256, 256],
            gamma: 0.99,
            n_step: 1,
            lr: 3e-4,
            l2: 1e-4,
            adam_epsilon: 1e-8,
            loss: Loss::Mse,
            batch: 256,
            replay: 1_000_000,
            learn_start: 1000,
            target_update: 2000,
            eps_start: 0.5,
            eps_end: 0.1,
            eps_episodes: 10_000,
            bootstrap_truncated: false,
            stats_samples: 1_000_000,
            checkpoint_every: 100,
            eval_every: 250,
            eval_episodes: 300,
            backend: Backend::Flex,
            demonstrations: DemoConfig::default(),
            td_both: false,
            deadline_range: None,
            shield_mask: None,
        }
    }

    /// ε for episode `e`: linear from `eps_start` to `eps_end` over `eps_episodes`.
    pub fn epsilon(&self, e: u64) -> f64 {
        if self.eps_episodes == 0 || e >= self.eps_episodes {
            return self.eps_end;
        }
        self.eps_start + (self.eps_end - self.eps_start) * e as f64 / self.eps_episodes as f64
    }

    /// Removes collision avoidance from training, the paper's ablation (Fig. 9): the collision
    /// term R_c is dropped (α2 = 0) and the policy does not sense other UAVs (their state slots
    /// stay zero). The other UAVs still fly, and still count as collisions in the metrics.
    pub fn without_collision_avoidance(mut self) -> Self {
        self.env.reward.alpha2 = 0.0;
        self.env.sensing.sense_others = false;
        self
    }

    /// Parses a run's `config.json` (its refusal clipped: [`uav_core::clip`]).
    pub fn from_json(text: &str) -> anyhow::Result<Self> {
        anyhow::ensure!(
            text.len() <= MAX_CONFIG_BYTES,
            "training config: is {} bytes long, more than the {MAX_CONFIG_BYTES} a training config may have",
            text.len()
        );
        serde_json::from_str(text)
            .map_err(|e| anyhow::anyhow!(uav_core::clip::clip(&format!("training config: {e}"))))
    }

    /// Checks the values that would make a run fail later.
    pub fn validate(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            !self.name.is_empty()
                && !self.name.contains(['/', '\\'])
                && self.name != "."
                && self.name != "..",
            "--name must be a plain folder name, got `{}`",
            self.name
        );
        anyhow::ensure!(self.episodes > 0, "--episodes must be at least 1");
        anyhow::ensure!(
            self.backend.available(),
            "--backend ndarray: this trainer-cli was built without it (build with \
             `cargo build --release --workspace --locked --features trainer-cli/ndarray`)"
        );
        if self.shield_mask.is_some() {
            let actions = uav_core::actions::ActionSet::new(&self.env.motion, self.env.world.dt)?;
            anyhow::ensure!(
                actions.len() <= 64,
                "--shield-mask needs at most 64 actions, the action set has {}",
                actions.len()
            );
        }
        anyhow::ensure!(
            self.batch > 0 && self.batch <= self.replay,
            "--batch must be in 1..=--replay"
        );
        anyhow::ensure!(
            self.learn_start >= self.batch,
            "--learn-start ({}) must be at least --batch ({})",
            self.learn_start,
            self.batch
        );
        anyhow::ensure!(
            (0.0..=1.0).contains(&self.gamma),
            "--gamma must be in [0, 1]"
        );
        anyhow::ensure!(
            self.lr.is_finite() && self.lr > 0.0,
            "--lr must be finite and > 0, got {}",
            self.lr
        );
        anyhow::ensure!(
            (0.0..=1.0).contains(&self.eps_start) && (0.0..=1.0).contains(&self.eps_end),
            "ε must be in [0, 1]"
        );
        anyhow::ensure!(self.target_update > 0, "--target-update must be at least 1");
        anyhow::ensure!(
            (1..=100).contains(&self.n_step),
            "--n-step must be in 1..=100"
        );
        anyhow::ensure!(
            !self.hidden.is_empty() && self.hidden.iter().all(|&h| h > 0),
            "hidden layers must be non-empty"
        );
        // Refused before a network or a memory is allocated.
        anyhow::ensure!(
            self.hidden.len() <= MAX_HIDDEN_LAYERS && self.hidden.iter().all(|&h| h <= MAX_UNITS),
            "hidden: at most {MAX_HIDDEN_LAYERS} layers of at most {MAX_UNITS} units, got {:?}",
            self.hidden
                .iter()
                .take(MAX_HIDDEN_LAYERS + 1)
                .collect::<Vec<_>>()
        );
        anyhow::ensure!(
            self.replay <= MAX_REPLAY,
            "--replay must be at most {MAX_REPLAY}, got {}",
            self.replay
        );
        anyhow::ensure!(
            self.demonstrations.episodes <= MAX_DEMONSTRATIONS,
            "demonstrations.episodes must be at most {MAX_DEMONSTRATIONS}, got {}",
            self.demonstrations.episodes
        );
        anyhow::ensure!(
            self.checkpoint_every > 0,
            "--checkpoint-every must be at least 1"
        );
        let d = &self.demonstrations;
        anyhow::ensure!(
            (0.0..=1.0).contains(&d.share),
            "demonstrations.share must be in [0, 1], got {}",
            d.share
        );
        if let Some(end) = d.share_end {
            anyhow::ensure!(
                (0.0..=1.0).contains(&end),
                "demonstrations.share_end must be in [0, 1], got {end}"
            );
        }
        anyhow::ensure!(
            d.margin.is_finite() && d.margin >= 0.0 && d.weight.is_finite() && d.weight >= 0.0,
            "demonstrations.margin and .weight must be finite and >= 0"
        );
        anyhow::ensure!(
            d.pretrain_steps == 0 || d.episodes > 0,
            "demonstrations.pretrain_steps needs demonstrations.episodes > 0"
        );
        if let Some([lo, hi]) = self.deadline_range {
            anyhow::ensure!(
                lo > 0.0 && lo <= hi && hi <= uav_core::scenario::limits::DEADLINE_S,
                "deadline_range must satisfy 0 < min <= max <= 10000, got [{lo}, {hi}]"
            );
        }
        Ok(())
    }
}
