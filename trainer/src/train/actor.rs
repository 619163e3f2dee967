//! The actor's side of a run: it acts in the world with the network of two gradient steps ago,
//! samples each minibatch (with a share of demonstrations under DQfD), computes its
//! double-DQN targets with the folded networks (batched in burn) and hands it to the learner
//! over a [`LearnerLink`].

use std::collections::VecDeque;

use anyhow::Result;
use uav_core::lookahead::ActionSafety;
use uav_core::observation::Observer;
use uav_core::qnet::{QNet, Scratch, Standardizer};
use uav_core::rng::WorldRng;
use uav_core::shield::{ALL_ACTIONS, action_mask, argmax_masked};
use uav_core::world::World;

use super::burn_qnet::BurnQNet;
use super::config::TrainConfig;
use super::link::{LearnerLink, Published, RawPublished, Update};
use super::replay::{Batch, Replay};
use super::state::{ActorState, RngState, Version};

/// The actor's state during a run.
pub struct Actor<L> {
    cfg: TrainConfig,
    std_: Standardizer,
    /// The network the actor acts with (two gradient steps behind the learner).
    pub current: QNet,
    current_version: u64,
    target: QNet,
    /// The target network on the burn device (rebuilt when the target changes).
    target_burn: Option<BurnQNet>,
    inbox: VecDeque<Published>,
    /// The way to the learner.
    pub link: L,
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
}

impl<L: LearnerLink> Actor<L> {
    /// The actor of a run in `state` (fresh or restored from a checkpoint), talking to the
    /// learner through `link`.
    pub fn new(
        cfg: &TrainConfig,
        std_: Standardizer,
        state: &ActorState,
        link: L,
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
            cfg: cfg.clone(),
            std_,
            current: state.current.net()?,
            current_version: state.current.version,
            target: state.target.net()?,
            target_burn: None,
            inbox,
            link,
            sample_rng: state.sample_rng.restore()?,
            requests_sent: state.requests_sent,
            device: cfg.backend.device(),
            observer: Observer::new(),
            scratch: Scratch::default(),
            safety: Vec::new(),
            q: vec![0.0; n_actions],
            batch: Batch::default(),
            losses: Vec::new(),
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
            None => self.link.published().map(RawPublished::fold),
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
        self.link.update(Update {
            states: self.batch.states.clone(),
            actions: self.batch.actions.clone(),
            targets,
            expert: self.batch.expert.clone(),
        })?;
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
            let p = self.link.published()?.fold();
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

    /// Waits for every update in flight and writes the actor's part of a checkpoint into
    /// `state`: the updates requested, the minibatch generator, the networks held and those
    /// received but not yet used.
    pub fn save_into(&mut self, state: &mut ActorState) -> Result<()> {
        self.drain()?;
        state.requests_sent = self.requests_sent;
        state.sample_rng = RngState::of(&self.sample_rng);
        state.current = Version::new(self.current_version, f32::NAN, &self.current);
        state.target = Version::new(0, f32::NAN, &self.target);
        state.inbox = self
            .inbox
            .iter()
            .map(|p| Version::new(p.version, p.loss, &p.net))
            .collect();
        Ok(())
    }
}
