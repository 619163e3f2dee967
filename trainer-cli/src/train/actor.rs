//! The actor's side of a run: it acts in the world with the network of two gradient steps ago,
//! samples each minibatch (with a share of demonstrations under DQfD), computes its
//! double-DQN targets with the folded networks (batched in burn) and sends it to the learner.

use std::collections::VecDeque;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::time::Instant;

use anyhow::{Context, Result};
use uav_core::lookahead::ActionSafety;
use uav_core::observation::Observer;
use uav_core::qnet::{QNet, Scratch, Standardizer};
use uav_core::rng::WorldRng;
use uav_core::shield::{ALL_ACTIONS, action_mask, argmax_masked};
use uav_core::world::World;

use super::burn_qnet::BurnQNet;
use super::checkpoint::{self, ActorState, RngState, RunDir, Version};
use super::config::TrainConfig;
use super::pipeline::{Published, RawPublished, Work};
use super::replay::{Batch, Replay};

/// The actor's state during a run.
pub(super) struct Actor<'a> {
    cfg: &'a TrainConfig,
    std_: Standardizer,
    /// The network the actor acts with (two gradient steps behind the learner).
    pub current: QNet,
    current_version: u64,
    target: QNet,
    /// The target network on the burn device (rebuilt when the target changes).
    target_burn: Option<BurnQNet>,
    inbox: VecDeque<Published>,
    pub_rx: Receiver<RawPublished>,
    /// Work to the learner thread.
    pub work_tx: SyncSender<Work>,
    sample_rng: WorldRng,
    /// Gradient steps requested so far.
    pub requests_sent: u64,
    device: burn::tensor::Device,
    observer: Observer,
    scratch: Scratch,
    safety: Vec<ActionSafety>,
    q: Vec<f32>,
    batch: Batch,
    /// The losses of the updates received during the current episode.
    pub losses: Vec<f32>,
    /// Time spent waiting for the learner.
    pub waited_s: f64,
    /// Time spent computing targets.
    pub targets_s: f64,
}

impl<'a> Actor<'a> {
    /// The actor of a run in `state` (fresh or restored from a checkpoint), talking to the
    /// learner through `published` and `work`.
    pub fn new(
        cfg: &'a TrainConfig,
        std_: Standardizer,
        state: &ActorState,
        published: Receiver<RawPublished>,
        work: SyncSender<Work>,
        n_actions: usize,
    ) -> Result<Self> {
        let inbox = state
            .inbox
            .iter()
            .map(|v| {
                Ok(Published {
                    version: v.version,
                    loss: v.loss.unwrap_or(f32::NAN),
                    net: v.net()?,
                })
            })
            .collect::<Result<VecDeque<_>>>()?;
        Ok(Self {
            cfg,
            std_,
            current: state.current.net()?,
            current_version: state.current.version,
            target: state.target.net()?,
            target_burn: None,
            inbox,
            pub_rx: published,
            work_tx: work,
            sample_rng: state.sample_rng.restore()?,
            requests_sent: state.requests_sent,
            device: cfg.backend.device(),
            observer: Observer::new(),
            scratch: Scratch::default(),
            safety: Vec::new(),
            q: vec![0.0; n_actions],
            batch: Batch::default(),
            losses: Vec::new(),
            waited_s: 0.0,
            targets_s: 0.0,
        })
    }

    /// The standardised observation of `w`.
    pub fn observe(&mut self, w: &World, out: &mut Vec<f32>) {
        self.observer.observe(w, out);
        self.std_.apply(out);
    }

    /// The greedy action of the current network in standardised state `s` among the actions
    /// of `mask` ([`Actor::mask`]: all of them unless training behind the shield).
    pub fn greedy(&mut self, s: &[f32], mask: u64) -> usize {
        self.current.forward(s, &mut self.scratch, &mut self.q);
        argmax_masked(&self.q, mask)
    }

    /// The actions the agent may take and bootstrap over in `w`: the shield's set when
    /// training behind it, else all.
    pub fn mask(&mut self, w: &World) -> u64 {
        match &self.cfg.shield_mask {
            Some(shield) => action_mask(w, shield, &mut self.safety),
            None => ALL_ACTIONS,
        }
    }

    /// The next published network, from the inbox or the learner.
    fn next_published(&mut self) -> Result<Published> {
        match self.inbox.pop_front() {
            Some(p) => Ok(p),
            None => {
                let t = Instant::now();
                let p = self.pub_rx.recv().context("the learner thread stopped");
                self.waited_s += t.elapsed().as_secs_f64();
                p.map(RawPublished::fold)
            }
        }
    }

    /// Prepares and sends gradient step `requests_sent + 1`, acting two steps behind: the
    /// network of step `requests_sent − 1` computes its targets. With demonstrations (their
    /// memory and the share of the minibatch drawn from it, [`super::DemoConfig::share_at`]),
    /// that share comes from them (all of the minibatch until the agent's memory holds
    /// `learn_start` transitions).
    pub fn request_update(&mut self, replay: &Replay, demo: Option<(&Replay, f64)>) -> Result<()> {
        let needed = self.requests_sent.saturating_sub(1);
        while self.current_version < needed {
            let p = self.next_published()?;
            self.losses.push(p.loss);
            self.current = p.net;
            self.current_version = p.version;
        }
        if self.requests_sent.is_multiple_of(self.cfg.target_update) {
            self.target = self.current.clone();
            self.target_burn = None;
        }
        let n = self.cfg.batch;
        let from_demo = match demo {
            None => 0,
            Some(_) if replay.len() < self.cfg.learn_start => n,
            Some((_, share)) => ((share * n as f64).round() as usize).min(n),
        };
        self.batch.clear();
        if let Some((d, _)) = demo {
            d.sample_append(from_demo, &mut self.sample_rng, &mut self.batch, true);
        }
        replay.sample_append(n - from_demo, &mut self.sample_rng, &mut self.batch, false);
        debug_assert_eq!(self.batch.len(), n);
        let a_count = self.q.len();
        let t_targets = Instant::now();
        // The target network changes every N_r updates: keep it uploaded.
        let target_burn = self
            .target_burn
            .get_or_insert_with(|| BurnQNet::new(&self.target, &self.device));
        let q_target = target_burn.forward_batch(&self.batch.next_states, n, &self.device);
        let q_online = if self.cfg.algo.double() {
            Some(BurnQNet::new(&self.current, &self.device).forward_batch(
                &self.batch.next_states,
                n,
                &self.device,
            ))
        } else {
            None
        };
        let mut targets = Vec::with_capacity(n);
        for i in 0..n {
            let row_t = &q_target[i * a_count..(i + 1) * a_count];
            // Behind the shield, the max runs over the actions it could take in s'.
            let pick = |q: &[f32]| argmax_masked(q, self.batch.next_masks[i]);
            let next = match &q_online {
                // Double DQN: the online network picks, the target network evaluates.
                Some(q) => row_t[pick(&q[i * a_count..(i + 1) * a_count])],
                None => row_t[pick(row_t)],
            };
            let cut = self.batch.terminal[i] > 0.0
                || (!self.cfg.bootstrap_truncated && self.batch.truncated[i] > 0.0);
            targets.push(
                self.batch.rewards[i]
                    + if cut {
                        0.0
                    } else {
                        self.batch.discount[i] * next
                    },
            );
        }
        self.targets_s += t_targets.elapsed().as_secs_f64();
        self.work_tx
            .send(Work::Update {
                states: self.batch.states.clone(),
                actions: self.batch.actions.clone(),
                targets,
                expert: self.batch.expert.clone(),
            })
            .map_err(|_| anyhow::anyhow!("the learner thread stopped"))?;
        self.requests_sent += 1;
        Ok(())
    }

    /// Waits for every update in flight, keeping the networks received in the inbox, in order.
    fn drain(&mut self) -> Result<()> {
        let mut last = self
            .inbox
            .back()
            .map_or(self.current_version, |p| p.version);
        while last < self.requests_sent {
            let p = self
                .pub_rx
                .recv()
                .context("the learner thread stopped")?
                .fold();
            last = p.version;
            self.inbox.push_back(p);
        }
        Ok(())
    }

    /// The newest network (after draining).
    pub fn latest_net(&mut self) -> Result<QNet> {
        self.drain()?;
        Ok(self
            .inbox
            .back()
            .map_or_else(|| self.current.clone(), |p| p.net.clone()))
    }
}

/// Writes a checkpoint of the run: the learner saves the network and the optimiser, the actor
/// its state and the replay memory, and the new checkpoint replaces the old one.
pub(super) fn save_checkpoint(
    run: &RunDir,
    ctx: &mut Actor,
    actor: &mut ActorState,
    replay: &Replay,
) -> Result<()> {
    ctx.drain()?;
    let dir = run.root.join("checkpoint.new");
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    std::fs::create_dir_all(&dir)?;
    let (tx, rx) = mpsc::channel();
    ctx.work_tx
        .send(Work::Save {
            dir: dir.clone(),
            reply: tx,
        })
        .map_err(|_| anyhow::anyhow!("the learner thread stopped"))?;
    rx.recv().context("the learner thread stopped")??;
    actor.requests_sent = ctx.requests_sent;
    actor.sample_rng = RngState::of(&ctx.sample_rng);
    actor.current = Version::new(ctx.current_version, f32::NAN, &ctx.current);
    actor.target = Version::new(0, f32::NAN, &ctx.target);
    actor.inbox = ctx
        .inbox
        .iter()
        .map(|p| Version::new(p.version, p.loss, &p.net))
        .collect();
    checkpoint::write_actor(&dir, actor, replay)?;
    checkpoint::commit(run)
}
