//! The learner on a thread of its own: the actor's [`LearnerLink`] is a pair of channels
//! ([`ChannelLink`]), minibatches (and checkpoint and stop requests) one way, the networks'
//! raw values after each step the other.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;
use std::time::Instant;

use anyhow::{Context, Result};

use super::config::TrainConfig;
use super::learner::Learner;
use super::link::{LearnerLink, RawPublished, Update, fresh_learner};

/// Work for the learner thread.
pub(super) enum Work {
    /// One gradient step.
    Update(Update),
    /// Save the network and the optimiser into `dir`, then reply.
    Save {
        dir: PathBuf,
        reply: mpsc::Sender<Result<()>>,
    },
    /// Stop and return the learner.
    Stop,
}

/// The actor's end of the channels to the learner thread.
pub(super) struct ChannelLink {
    /// Work to the learner.
    pub work: SyncSender<Work>,
    published: Receiver<RawPublished>,
    /// Time spent waiting for the learner.
    pub waited_s: f64,
}

impl LearnerLink for ChannelLink {
    fn update(&mut self, update: Update) -> Result<()> {
        self.work
            .send(Work::Update(update))
            .map_err(|_| anyhow::anyhow!("the learner thread stopped"))
    }

    fn published(&mut self) -> Result<RawPublished> {
        let t = Instant::now();
        let p = self.published.recv().context("the learner thread stopped");
        self.waited_s += t.elapsed().as_secs_f64();
        p
    }
}

impl ChannelLink {
    /// Has the learner save its network and optimiser into `dir` (after every update sent).
    pub fn save(&mut self, dir: PathBuf) -> Result<()> {
        let (tx, rx) = mpsc::channel();
        self.work
            .send(Work::Save { dir, reply: tx })
            .map_err(|_| anyhow::anyhow!("the learner thread stopped"))?;
        rx.recv().context("the learner thread stopped")?
    }
}

/// The learner thread of a run and the actor's link to it.
pub(super) struct LearnerThread {
    /// The thread; it returns the learner when told to stop.
    pub handle: JoinHandle<Result<Learner>>,
    /// The link (its first network is the initial or loaded one).
    pub link: ChannelLink,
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
    let cfg = cfg.clone();
    let handle =
        std::thread::Builder::new()
            .name("learner".into())
            .spawn(move || -> Result<Learner> {
                super::on_own_pool(move || -> Result<Learner> {
                    let mut learner = fresh_learner(&cfg, obs_len, n_actions, init_stream);
                    if let Some(dir) = &load_from {
                        learner.load(
                            &dir.join("model.bpk"),
                            &dir.join("optim.bpk"),
                            initial_steps,
                        )?;
                    }
                    let _ = pub_tx.send(RawPublished::of(&learner, f32::NAN));
                    learner_loop(&mut learner, work_rx, pub_tx);
                    Ok(learner)
                })
            })?;
    Ok(LearnerThread {
        handle,
        link: ChannelLink {
            work: work_tx,
            published: pub_rx,
            waited_s: 0.0,
        },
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
            Work::Update(u) => {
                let t1 = Instant::now();
                let loss = learner.step_with_experts(&u.states, &u.actions, &u.targets, &u.expert);
                let t2 = Instant::now();
                let published = RawPublished::of(learner, loss);
                step += (t2 - t1).as_secs_f64();
                fold += t2.elapsed().as_secs_f64();
                if publish.send(published).is_err() {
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
