//! What passes between the actor and the learner of a run: the actor hands over each
//! minibatch with its targets ([`Update`]); the learner takes the gradient step and publishes
//! the network's raw values after it ([`RawPublished`]). [`LearnerLink`] is the way across:
//! `trainer-cli` runs the learner on a thread of its own behind channels, the browser's worker
//! on the same thread ([`InlineLearner`]). The actor works a fixed two updates behind the
//! learner, so both give the same networks in the same order.

use std::collections::VecDeque;

use anyhow::Result;
use uav_core::qnet::QNet;
use uav_core::rng::stream;

use super::config::TrainConfig;
use super::learner::{Learner, LearnerConfig};
use super::net::{QNetwork, RawNet};

/// One gradient step's minibatch: states `[batch × obs]`, actions, targets and the
/// demonstration mask.
pub struct Update {
    /// States s.
    pub states: Vec<f32>,
    /// Actions a.
    pub actions: Vec<u32>,
    /// Targets y.
    pub targets: Vec<f32>,
    /// 1 where the transition is a demonstration.
    pub expert: Vec<f32>,
}

/// A published network, folded.
pub struct Published {
    /// Gradient steps behind it.
    pub version: u64,
    /// The loss of its last step (NaN for the initial network).
    pub loss: f32,
    /// The folded network.
    pub net: QNet,
}

/// What the learner publishes after each update: the raw values, folded by the actor (whose
/// core has time to spare) rather than by the learner.
pub struct RawPublished {
    version: u64,
    loss: f32,
    raw: RawNet,
}

impl RawPublished {
    /// The network of `learner` now, after the step whose loss was `loss`.
    pub fn of(learner: &Learner, loss: f32) -> Self {
        Self {
            version: learner.steps(),
            loss,
            raw: learner.raw(),
        }
    }

    /// Folds the network for inference.
    pub fn fold(self) -> Published {
        Published {
            version: self.version,
            loss: self.loss,
            net: self.raw.fold(),
        }
    }
}

/// The actor's way to its learner.
pub trait LearnerLink {
    /// Hands the learner the next gradient step.
    fn update(&mut self, update: Update) -> Result<()>;
    /// The next network the learner published, in order (the first is the initial one);
    /// waits for it if the learner is still computing it.
    fn published(&mut self) -> Result<RawPublished>;
}

/// The learner of `cfg` as initialised: a fresh network drawn from the stream
/// (`cfg.seed`, `init_stream`) on the device of `cfg.backend`.
pub fn fresh_learner(
    cfg: &TrainConfig,
    obs_len: usize,
    n_actions: usize,
    init_stream: u64,
) -> Learner {
    let device = cfg.backend.device().autodiff();
    let net = QNetwork::new(
        obs_len,
        &cfg.hidden,
        n_actions,
        cfg.algo.dueling(),
        &mut stream(cfg.seed, init_stream),
        &device,
    );
    Learner::new(net, &device, LearnerConfig::of(cfg))
}

/// A learner on the caller's thread: each update is stepped at once and its network queued
/// until the actor asks for it.
pub struct InlineLearner {
    learner: Learner,
    queue: VecDeque<RawPublished>,
}

impl InlineLearner {
    /// The learner, its network as it stands published first.
    pub fn new(learner: Learner) -> Self {
        let first = RawPublished::of(&learner, f32::NAN);
        Self {
            learner,
            queue: VecDeque::from([first]),
        }
    }

    /// The learner.
    pub fn learner(&self) -> &Learner {
        &self.learner
    }
}

impl LearnerLink for InlineLearner {
    fn update(&mut self, u: Update) -> Result<()> {
        let loss = self
            .learner
            .step_with_experts(&u.states, &u.actions, &u.targets, &u.expert);
        self.queue.push_back(RawPublished::of(&self.learner, loss));
        Ok(())
    }

    fn published(&mut self) -> Result<RawPublished> {
        self.queue
            .pop_front()
            .ok_or_else(|| anyhow::anyhow!("the learner has published every network it has"))
    }
}
