//! A training run of the D3QN algorithm (paper III-C, Algorithm 1) and its variants as a state
//! machine: [`Reinforcement::advance`] flies up to a given number of steps of the current
//! ε-greedy episode (one gradient step requested per environment step once the memory holds
//! `learn_start` transitions) or validation chunks and returns, with an [`Event`] when that
//! ends an episode or a validation. `trainer-cli train` advances it a whole episode at a time
//! with its learner on a thread of its own; the browser's worker a few steps at a time with the
//! learner inline ([`super::link::InlineLearner`]). The actor works a fixed two updates behind
//! the learner either way, so the same config and seed give the same networks.

use std::collections::{BTreeMap, VecDeque};

use anyhow::Result;
use rand::RngExt;
use uav_core::actions::ActionSet;
use uav_core::metrics::Summary;
use uav_core::observation::observation_len;
use uav_core::qnet::{PolicyFile, QNet, Standardizer};
use uav_core::rng::{WorldRng, derive_seed, stream};
use uav_core::scenario::generate;
use uav_core::shield::in_mask;
use uav_core::trajectory::Outcome;
use uav_core::world::World;

use super::actor::Actor;
use super::config::TrainConfig;
use super::export::{export, validation_choice, validation_source};
use super::link::{InlineLearner, LearnerLink, Published, fresh_learner};
use super::replay::Replay;
use super::state::{ActorState, RngState, Version};
use super::transitions::{SEED_DEADLINE, demonstrations, record};
use crate::evaluate::ChunkedRun;

/// Stream offset of the network's initial weights.
pub const SEED_INIT: u64 = 0x1;
/// Stream offset of the minibatch sampler.
pub const SEED_SAMPLE: u64 = 0x2;
/// Stream offset of the ε-greedy exploration.
pub const SEED_EXPLORE: u64 = 0x3;
/// Stream offset of the statistics' random generations.
pub const SEED_STATS: u64 = 0x4;

/// One training episode.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeRow {
    /// Episode index (0-based).
    pub episode: u64,
    /// Steps taken.
    pub steps: u32,
    /// Accumulated reward.
    pub reward: f64,
    /// How it ended (success, arrival, collisions, time-out, data, mission time).
    pub outcome: Outcome,
    /// Mean loss of the updates during the episode (NaN before learning starts).
    pub loss: f64,
    /// ε used.
    pub epsilon: f64,
    /// Gradient steps so far.
    pub updates: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Wall time of the run so far (set by the caller, who has a clock).
    pub elapsed_s: f64,
}

impl EpisodeRow {
    /// The line of `metrics.csv`.
    pub fn csv(&self) -> String {
        let o = &self.outcome;
        format!(
            "{},{},{:.4},{},{},{},{},{},{:.4},{:.3},{:.6},{:.4},{},{},{:.1}",
            self.episode,
            self.steps,
            self.reward,
            o.success as u8,
            o.arrived as u8,
            o.collided_uav as u8,
            o.collided_zone as u8,
            o.timed_out as u8,
            o.data_ratio(),
            o.mission_time_s,
            self.loss,
            self.epsilon,
            self.updates,
            self.env_steps,
            self.elapsed_s
        )
    }
}

/// What a piece of work ended.
pub enum Event {
    /// A training episode.
    Episode(EpisodeRow),
    /// A greedy validation of the network after `episode` episodes, and that network's file.
    Validated {
        /// Episodes flown before it.
        episode: u64,
        /// Its figures.
        summary: Summary,
        /// The network validated.
        file: Box<PolicyFile>,
    },
}

/// What a run is doing now.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Flying a training episode (units: environment steps).
    Explore,
    /// Validating the network (units: chunks of [`crate::evaluate::LOCKSTEP`] missions).
    Validate,
    /// Every episode is flown and validated.
    Done,
}

/// Where a run stands.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Standing {
    /// Its phase.
    pub phase: Phase,
    /// The episodes flown.
    pub episodes: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Gradient steps so far.
    pub updates: u64,
    /// Validation chunks done and in all (0 and 0 outside a validation).
    pub chunks: (u64, u64),
    /// ε of the episode under way (or of the next one).
    pub epsilon: f64,
}

/// A training episode's position.
struct Flight {
    episode: u64,
    eps: f64,
    explore: WorldRng,
    reward: f64,
    s: Vec<f32>,
    s_next: Vec<f32>,
    /// The actions allowed in s (all, unless training behind the shield).
    mask: u64,
    /// The last n (s, a, r) of the episode, waiting to become n-step transitions.
    window: VecDeque<(Vec<f32>, usize, f64)>,
}

/// A validation's position: the network's file and its flight.
struct Validation {
    episode: u64,
    file: PolicyFile,
    run: ChunkedRun,
}

enum Stage {
    Between,
    Flying(Box<Flight>),
    Validating(Box<Validation>),
    Done,
}

/// The actor's state at the start of a fresh run whose learner published `first`.
pub fn fresh_state(cfg: &TrainConfig, first: &Published, obs_len: usize) -> (ActorState, Replay) {
    let initial = Version::new(0, f32::NAN, &first.net);
    let state = ActorState {
        next_episode: 0,
        requests_sent: 0,
        env_steps: 0,
        elapsed_s: 0.0,
        sample_rng: RngState::of(&stream(cfg.seed, SEED_SAMPLE)),
        current: initial.clone(),
        target: initial,
        inbox: Vec::new(),
        best_eval: None,
        recent_success: Vec::new(),
    };
    (state, Replay::new(cfg.replay, obs_len))
}

/// The provenance of a run's policy files: `base` (the command, the commit) with the training
/// facts a reader needs beyond the file's environment: whether the network learned from the
/// planner's demonstrations (`demonstrations`: their episodes) and behind the shield
/// (`shield_mask`), and the episodes and updates behind it.
pub fn run_meta(
    cfg: &TrainConfig,
    base: &BTreeMap<String, String>,
    episodes: u64,
    updates: u64,
) -> BTreeMap<String, String> {
    let mut m = base.clone();
    if cfg.demonstrations.episodes > 0 {
        m.insert(
            "demonstrations".to_string(),
            cfg.demonstrations.episodes.to_string(),
        );
    }
    if cfg.shield_mask.is_some() {
        m.insert("shield_mask".to_string(), "true".to_string());
    }
    m.insert("episodes".to_string(), episodes.to_string());
    m.insert("updates".to_string(), updates.to_string());
    m
}

impl Reinforcement<InlineLearner> {
    /// A fresh run of `cfg` standardising with `std_`, its learner inline (on the caller's
    /// thread, as in the browser's worker), its network initialised from the run's seed.
    pub fn inline(
        cfg: &TrainConfig,
        std_: Standardizer,
        meta: BTreeMap<String, String>,
    ) -> Result<Self> {
        cfg.validate()?;
        let obs_len = observation_len(&cfg.env);
        let n_actions = ActionSet::new(&cfg.env.motion, cfg.env.world.dt)?.len();
        let mut link = InlineLearner::new(fresh_learner(cfg, obs_len, n_actions, SEED_INIT));
        let first = link.published()?.fold();
        let (state, replay) = fresh_state(cfg, &first, obs_len);
        Self::new(cfg, std_, &state, replay, link, meta)
    }
}

/// A training run (see the module's documentation).
pub struct Reinforcement<L> {
    cfg: TrainConfig,
    std_: Standardizer,
    actor: Actor<L>,
    replay: Replay,
    demo: Option<Replay>,
    world: Option<World>,
    next_episode: u64,
    env_steps: u64,
    /// The episode count of the last validation.
    validated: Option<u64>,
    stage: Stage,
    meta: BTreeMap<String, String>,
}

impl<L: LearnerLink> Reinforcement<L> {
    /// A run of `cfg` standardising with `std_`, in `state` with `replay` (fresh from
    /// [`fresh_state`], or a checkpoint's), talking to its learner through `link` (whose
    /// networks are those `state` was saved with); `meta` goes into every exported file
    /// ([`run_meta`]). With demonstrations, they are flown now, and a fresh run's network
    /// pre-trained on them.
    pub fn new(
        cfg: &TrainConfig,
        std_: Standardizer,
        state: &ActorState,
        replay: Replay,
        link: L,
        meta: BTreeMap<String, String>,
    ) -> Result<Self> {
        cfg.validate()?;
        anyhow::ensure!(
            replay.capacity() == cfg.replay,
            "the checkpoint's replay memory does not match --replay"
        );
        let n_actions = ActionSet::new(&cfg.env.motion, cfg.env.world.dt)?.len();
        let mut actor = Actor::new(cfg, std_.clone(), state, link, n_actions)?;
        // The planner's demonstrations (DQfD) are rebuilt from their seeds on every start, so
        // they need no checkpoint; the network is pre-trained on them once, before the first
        // episode of a fresh run.
        let demo = if cfg.demonstrations.episodes == 0 {
            None
        } else {
            let demo = demonstrations(cfg, &mut actor)?;
            if state.next_episode == 0 && actor.requests_sent == 0 {
                for _ in 0..cfg.demonstrations.pretrain_steps {
                    actor.request_update(&replay, Some((&demo, cfg.demonstrations.share_at(0))))?;
                }
            }
            Some(demo)
        };
        Ok(Self {
            cfg: cfg.clone(),
            std_,
            actor,
            replay,
            demo,
            world: None,
            next_episode: state.next_episode,
            env_steps: state.env_steps,
            validated: None,
            stage: Stage::Between,
            meta,
        })
    }

    /// The run's config.
    pub fn config(&self) -> &TrainConfig {
        &self.cfg
    }

    /// The first episode not yet flown.
    pub fn next_episode(&self) -> u64 {
        self.next_episode
    }

    /// Environment steps so far.
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }

    /// Gradient steps requested so far.
    pub fn updates(&self) -> u64 {
        self.actor.requests_sent
    }

    /// Whether every episode is flown and validated.
    pub fn is_done(&self) -> bool {
        matches!(self.stage, Stage::Done)
    }

    /// The standardiser of the observations.
    pub fn standardizer(&self) -> &Standardizer {
        &self.std_
    }

    /// The replay memory.
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// The actor (a checkpoint saves its state, [`Actor::save_into`]; its link reaches the
    /// learner).
    pub fn actor_mut(&mut self) -> &mut Actor<L> {
        &mut self.actor
    }

    /// Ends the run, returning its link to the learner.
    pub fn into_link(self) -> L {
        self.actor.link
    }

    /// The provenance of a file exported now.
    pub fn meta(&self) -> BTreeMap<String, String> {
        run_meta(&self.cfg, &self.meta, self.next_episode, self.updates())
    }

    /// A policy file of `net` with the run's standardiser and provenance.
    pub fn file_of(&self, net: &QNet) -> PolicyFile {
        export(&self.cfg, &self.std_, net, self.meta())
    }

    /// The newest network (after every update requested), as a policy file.
    pub fn latest(&mut self) -> Result<PolicyFile> {
        let net = self.actor.latest_net()?;
        Ok(self.file_of(&net))
    }

    /// Where the run stands.
    pub fn standing(&self) -> Standing {
        let (phase, chunks, epsilon) = match &self.stage {
            Stage::Between => (Phase::Explore, (0, 0), self.cfg.epsilon(self.next_episode)),
            Stage::Flying(f) => (Phase::Explore, (0, 0), f.eps),
            Stage::Validating(v) => (
                Phase::Validate,
                v.run.progress(),
                self.cfg.epsilon(self.next_episode),
            ),
            Stage::Done => (Phase::Done, (0, 0), self.cfg.eps_end),
        };
        Standing {
            phase,
            episodes: self.next_episode,
            env_steps: self.env_steps,
            updates: self.updates(),
            chunks,
            epsilon,
        }
    }

    /// Does up to `units` units of work (environment steps of the episode under way, or
    /// validation chunks; the whole episode or validation with `None`), moving on to the next
    /// when one ends: validation every `eval_every` episodes (first of the untrained network)
    /// and after the last. Returns what the piece ended, if anything.
    pub fn advance(&mut self, units: Option<u64>) -> Result<Option<Event>> {
        let budget = units.map_or(u64::MAX, |u| u.max(1));
        match std::mem::replace(&mut self.stage, Stage::Done) {
            Stage::Between => {
                let e = self.next_episode;
                let due = self.cfg.eval_every > 0
                    && (e.is_multiple_of(self.cfg.eval_every) || e == self.cfg.episodes);
                self.stage = if due && self.validated != Some(e) {
                    Stage::Validating(Box::new(self.start_validation(e)?))
                } else if e >= self.cfg.episodes {
                    Stage::Done
                } else {
                    Stage::Flying(Box::new(self.start_episode(e)?))
                };
                Ok(None)
            }
            Stage::Flying(mut f) => {
                for _ in 0..budget {
                    if self.world.as_ref().is_some_and(World::is_done) {
                        break;
                    }
                    self.step(&mut f)?;
                }
                if self.world.as_ref().is_some_and(World::is_done) {
                    self.stage = Stage::Between;
                    Ok(Some(Event::Episode(self.end_episode(&f))))
                } else {
                    self.stage = Stage::Flying(f);
                    Ok(None)
                }
            }
            Stage::Validating(mut v) => {
                let env = self.cfg.env.for_evaluation();
                if !v.run.fly(&validation_source(&self.cfg), &env, budget)? {
                    self.stage = Stage::Validating(v);
                    return Ok(None);
                }
                self.validated = Some(v.episode);
                self.stage = Stage::Between;
                Ok(Some(Event::Validated {
                    episode: v.episode,
                    summary: v.run.summary(),
                    file: Box::new(v.file),
                }))
            }
            Stage::Done => Ok(None),
        }
    }

    /// Starts the greedy validation of the current network after `episode` episodes.
    fn start_validation(&self, episode: u64) -> Result<Validation> {
        let file = self.file_of(&self.actor.current);
        let choice = validation_choice(&self.cfg, &file)?;
        let run = ChunkedRun::new(choice, &validation_source(&self.cfg));
        Ok(Validation { episode, file, run })
    }

    /// Starts training episode `e`: its mission (and deadline, with `deadline_range`) drawn
    /// from the run's seed, its exploration from a stream of its own.
    fn start_episode(&mut self, e: u64) -> Result<Flight> {
        let cfg = &self.cfg;
        let mut scenario = generate(&cfg.generator, &mut stream(cfg.seed, e))?;
        if let Some([lo, hi]) = cfg.deadline_range {
            let mut rng = stream(derive_seed(cfg.seed, SEED_DEADLINE), e);
            scenario.deadline_s = uav_core::scenario::uniform(&mut rng, lo, hi);
        }
        match &mut self.world {
            Some(w) => w.reset(&scenario)?,
            None => self.world = Some(World::new(&cfg.env, &scenario)?),
        }
        let w = self.world.as_ref().expect("the world exists");
        let obs_len = observation_len(&cfg.env);
        self.actor.losses.clear();
        let mut s = Vec::with_capacity(obs_len);
        self.actor.observe(w, &mut s);
        let mask = self.actor.mask(w);
        Ok(Flight {
            episode: e,
            eps: cfg.epsilon(e),
            explore: stream(derive_seed(cfg.seed, SEED_EXPLORE), e),
            reward: 0.0,
            s,
            s_next: Vec::with_capacity(obs_len),
            mask,
            window: VecDeque::with_capacity(cfg.n_step),
        })
    }

    /// One ε-greedy step of the episode, its transitions recorded, a gradient step requested.
    fn step(&mut self, f: &mut Flight) -> Result<()> {
        let w = self.world.as_mut().expect("an episode is under way");
        let n_actions = w.actions().len();
        let a = if f.explore.random::<f64>() < f.eps {
            // A random allowed action: the k-th (with every action allowed, action k).
            let mask = f.mask;
            let allowed = || (0..n_actions).filter(move |&i| in_mask(mask, i));
            let k = f.explore.random_range(0..allowed().count());
            allowed().nth(k).expect("k is below the count")
        } else {
            self.actor.greedy(&f.s, f.mask)
        };
        let out = w.step(a);
        f.reward += out.reward;
        self.actor.observe(w, &mut f.s_next);
        let next_mask = self.actor.mask(w);
        record(
            &mut self.replay,
            &mut f.window,
            &f.s,
            a,
            &out,
            &f.s_next,
            next_mask,
            &self.cfg,
        );
        f.mask = next_mask;
        self.env_steps += 1;
        let demo = self
            .demo
            .as_ref()
            .map(|d| (d, self.cfg.demonstrations.share_at(f.episode)));
        if self.replay.len() >= self.cfg.learn_start || demo.is_some() {
            self.actor.request_update(&self.replay, demo)?;
        }
        std::mem::swap(&mut f.s, &mut f.s_next);
        Ok(())
    }

    /// The finished episode's row (its elapsed time left to the caller).
    fn end_episode(&mut self, f: &Flight) -> EpisodeRow {
        let w = self.world.as_ref().expect("an episode was flown");
        let o = Outcome::of(w);
        let losses = &self.actor.losses;
        let loss = if losses.is_empty() {
            f64::NAN
        } else {
            losses.iter().map(|&l| l as f64).sum::<f64>() / losses.len() as f64
        };
        self.next_episode = f.episode + 1;
        EpisodeRow {
            episode: f.episode,
            steps: w.steps(),
            reward: f.reward,
            outcome: o,
            loss,
            epsilon: f.eps,
            updates: self.actor.requests_sent,
            env_steps: self.env_steps,
            elapsed_s: 0.0,
        }
    }
}
