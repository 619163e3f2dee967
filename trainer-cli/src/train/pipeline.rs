//! What crosses between the two threads of a run, and the learner thread itself: the actor
//! sends minibatches with their targets (and checkpoint and stop requests); the learner takes
//! the gradient step and publishes the network's raw values after each.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;
use std::time::Instant;

use anyhow::Result;
use uav_core::qnet::QNet;
use uav_core::rng::stream;

use super::config::TrainConfig;
use super::learner::{Learner, LearnerConfig};
use super::net::{QNetwork, RawNet};

/// Work for the learner thread.
pub(super) enum Work {
    /// One gradient step on a minibatch: states `[batch × obs]`, actions, targets and the
    /// demonstration mask.
    Update {
        states: Vec<f32>,
        actions: Vec<u32>,
        targets: Vec<f32>,
        expert: Vec<f32>,
    },
    /// Save the network and the optimiser into `dir`, then reply.
    Save {
        dir: PathBuf,
        reply: mpsc::Sender<Result<()>>,
    },
    /// Stop and return the learner.
    Stop,
}

/// A published network, folded.
pub(super) struct Published {
    /// Gradient steps behind it.
    pub version: u64,
    /// The loss of its last step (NaN for the initial network).
    pub loss: f32,
    /// The folded network.
    pub net: QNet,
}

/// What the learner sends after each update: the raw values, folded by the actor (whose core
/// has time to spare) rather than on the learner's.
pub(super) struct RawPublished {
    version: u64,
    loss: f32,
    raw: RawNet,
}

impl RawPublished {
    /// Folds the network for inference.
    pub(super) fn fold(self) -> Published {
        Published {
            version: self.version,
            loss: self.loss,
            net: self.raw.fold(),
        }
    }
}

/// The learner thread of a run and the two ends of its channels.
pub(super) struct LearnerThread {
    /// The thread; it returns the learner when told to stop.
    pub handle: JoinHandle<Result<Learner>>,
    /// Work to the learner.
    pub work: SyncSender<Work>,
    /// Networks from the learner (the first is the initial or loaded one).
    pub published: Receiver<RawPublished>,
}

/// Starts the learner thread for `cfg`: a fresh network drawn from the stream
/// (`cfg.seed`, `init_stream`), or the one saved in `load_from` after `initial_steps`
/// gradient steps.
pub(super) fn start_learner(
    cfg: &TrainConfig,
    obs_len: usize,
    n_actions: usize,
    init_stream: u64,
    load_from: Option<std::path::PathBuf>,
    initial_steps: u64,
) -> Result<LearnerThread> {
    let (work_tx, work_rx) = mpsc::sync_channel::<Work>(2);
    let (pub_tx, pub_rx) = mpsc::channel::<RawPublished>();
    let learner_cfg = LearnerConfig::of(cfg);
    let (backend, hidden, dueling, seed) = (
        cfg.backend,
        cfg.hidden.clone(),
        cfg.algo.dueling(),
        cfg.seed,
    );
    let handle =
        std::thread::Builder::new()
            .name("learner".into())
            .spawn(move || -> Result<Learner> {
                super::on_own_pool(move || -> Result<Learner> {
                    let device = backend.device().autodiff();
                    let net = QNetwork::new(
                        obs_len,
                        &hidden,
                        n_actions,
                        dueling,
                        &mut stream(seed, init_stream),
                        &device,
                    );
                    let mut learner = Learner::new(net, &device, learner_cfg);
                    if let Some(dir) = &load_from {
                        learner.load(
                            &dir.join("model.bpk"),
                            &dir.join("optim.bpk"),
                            initial_steps,
                        )?;
                    }
                    let _ = pub_tx.send(RawPublished {
                        version: learner.steps(),
                        loss: f32::NAN,
                        raw: learner.raw(),
                    });
                    learner_loop(&mut learner, work_rx, pub_tx);
                    Ok(learner)
                })
            })?;
    Ok(LearnerThread {
        handle,
        work: work_tx,
        published: pub_rx,
    })
}

fn learner_loop(learner: &mut Learner, work: Receiver<Work>, publish: mpsc::Sender<RawPublished>) {
    let profile = std::env::var_os("SKYHARVEST_PROFILE").is_some();
    let (mut wait, mut step, mut fold) = (0.0f64, 0.0f64, 0.0f64);
    loop {
        let t0 = Instant::now();
        let Ok(job) = work.recv() else { break };
        wait += t0.elapsed().as_secs_f64();
        match job {
            Work::Update {
                states,
                actions,
                targets,
                expert,
            } => {
                let t1 = Instant::now();
                let loss = learner.step_with_experts(&states, &actions, &targets, &expert);
                let t2 = Instant::now();
                let raw = learner.raw();
                step += (t2 - t1).as_secs_f64();
                fold += t2.elapsed().as_secs_f64();
                if publish
                    .send(RawPublished {
                        version: learner.steps(),
                        loss,
                        raw,
                    })
                    .is_err()
                {
                    break;
                }
            }
            Work::Save { dir, reply } => {
                let _ = reply.send(learner.save(&dir.join("model.bpk"), &dir.join("optim.bpk")));
            }
            Work::Stop => break,
        }
    }
    if profile {
        eprintln!(
            "learner: waiting {wait:.2} s, stepping {step:.2} s, reading the network {fold:.2} s"
        );
    }
}
