//! The training loop: the actor on this thread, the learner on its own.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rand::RngExt;
use uav_core::actions::ActionSet;
use uav_core::metrics::Tally;
use uav_core::observation::{Observer, observation_len};
use uav_core::qnet::{
    BurnQNet, FORMAT, FORMAT_VERSION, PolicyFile, QNet, QPolicy, Scratch, Standardizer, argmax,
};
use uav_core::rng::{WorldRng, derive_seed, stream};
use uav_core::scenario::generate;
use uav_core::trajectory::{Outcome, evaluate};
use uav_core::world::{StepOutcome, World};

use super::checkpoint::{self, ActorState, RngState, RunDir, Version};
use super::config::TrainConfig;
use super::learner::{Learner, LearnerConfig};
use super::metrics::{CsvLog, EVAL_HEADER, EpisodeRow, HEADER};
use super::net::{QNetwork, RawNet};
use super::replay::{Batch, Replay};
use super::stats;

/// Stream offsets so that each use of the run's seed draws from its own sequence.
const SEED_INIT: u64 = 0x1;
const SEED_SAMPLE: u64 = 0x2;
const SEED_EXPLORE: u64 = 0x3;
const SEED_STATS: u64 = 0x4;
const SEED_DEMO: u64 = 0x5;
const SEED_DEADLINE: u64 = 0x6;
/// Validation episodes use a fixed seed of their own, never the test seed (2).
pub const VALIDATION_SEED: u64 = 0x5eed_0a11d;

/// How a run ended.
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    /// Episodes flown in total.
    pub episodes: u64,
    /// Stopped by a signal before the end.
    pub interrupted: bool,
    /// The exported policy.
    pub policy: PathBuf,
    /// Gradient steps per second over this invocation.
    pub updates_per_s: f64,
    /// Environment steps per second over this invocation.
    pub env_steps_per_s: f64,
}

enum Work {
    Update {
        states: Vec<f32>,
        actions: Vec<u32>,
        targets: Vec<f32>,
        expert: Vec<f32>,
    },
    Save {
        dir: PathBuf,
        reply: mpsc::Sender<Result<()>>,
    },
    Stop,
}

struct Published {
    version: u64,
    loss: f32,
    net: QNet,
}

/// What the learner sends after each update: the raw values, folded by the actor (whose core
/// has time to spare) rather than on the learner's.
struct RawPublished {
    version: u64,
    loss: f32,
    raw: RawNet,
}

impl RawPublished {
    fn fold(self) -> Published {
        Published {
            version: self.version,
            loss: self.loss,
            net: self.raw.fold(),
        }
    }
}

/// Trains `cfg` under `runs/NAME`, resuming from its checkpoint when `resume` is set.
pub fn train(
    cfg: &TrainConfig,
    runs: &Path,
    resume: bool,
    stop: Arc<AtomicBool>,
    progress: bool,
    command: &str,
) -> Result<TrainOutcome> {
    cfg.validate()?;
    // μ and σ use every core (rayon's global pool); the run itself is two threads, each on a
    // pool of its own (see `on_own_pool`).
    stats::cached(
        &cfg.env,
        &cfg.generator,
        cfg.stats_samples,
        derive_seed(cfg.seed, SEED_STATS),
        &runs.join("cache"),
    )?;
    super::on_own_pool(|| run(cfg, runs, resume, stop, progress, command))
}

fn run(
    cfg: &TrainConfig,
    runs: &Path,
    resume: bool,
    stop: Arc<AtomicBool>,
    progress: bool,
    command: &str,
) -> Result<TrainOutcome> {
    let run = RunDir::new(runs, &cfg.name);
    if resume {
        anyhow::ensure!(
            run.has_checkpoint(),
            "{} has no checkpoint to resume from",
            run.root.display()
        );
    } else {
        anyhow::ensure!(
            !run.config().exists(),
            "{} already exists: pass --resume to continue it, or choose another --name",
            run.root.display()
        );
        std::fs::create_dir_all(&run.root)
            .with_context(|| format!("cannot create {}", run.root.display()))?;
    }
    std::fs::write(run.config(), serde_json::to_string_pretty(cfg)?)?;

    let std_ = stats::cached(
        &cfg.env,
        &cfg.generator,
        cfg.stats_samples,
        derive_seed(cfg.seed, SEED_STATS),
        &runs.join("cache"),
    )?;
    let obs_len = observation_len(&cfg.env.sensing);
    let actions = ActionSet::new(&cfg.env.motion, cfg.env.world.dt)?;
    let n_actions = actions.len();

    // A resumed run starts from its checkpoint; a fresh one from the seeded initialisation.
    let resume_from = if resume {
        Some(checkpoint::resume_dir(&run)?)
    } else {
        None
    };
    let restored = match &resume_from {
        Some(dir) => Some(checkpoint::read_actor(dir)?),
        None => None,
    };
    let initial_steps = restored.as_ref().map_or(0, |(a, _)| a.requests_sent);

    // The learner thread owns burn's autodiff state.
    let (work_tx, work_rx) = mpsc::sync_channel::<Work>(2);
    let (pub_tx, pub_rx) = mpsc::channel::<RawPublished>();
    let learner_cfg = LearnerConfig {
        lr: cfg.lr,
        l2: cfg.l2,
        adam_epsilon: cfg.adam_epsilon,
        loss: cfg.loss,
        expert_margin: cfg.demonstrations.margin,
        expert_weight: cfg.demonstrations.weight,
    };
    let (backend, hidden, dueling, seed) = (
        cfg.backend,
        cfg.hidden.clone(),
        cfg.algo.dueling(),
        cfg.seed,
    );
    let load_from = resume_from.clone();
    let learner_thread =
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
                        &mut stream(seed, SEED_INIT),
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

    // The first publication is the initial (or loaded) network.
    let first = pub_rx
        .recv()
        .context("the learner thread failed to start")?
        .fold();
    let (mut actor, mut replay) = match restored {
        Some(r) => r,
        None => {
            let initial = Version::new(0, f32::NAN, &first.net);
            (
                ActorState {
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
                },
                Replay::new(cfg.replay, obs_len),
            )
        }
    };
    anyhow::ensure!(
        replay.capacity() == cfg.replay,
        "the checkpoint's replay memory does not match --replay"
    );

    let mut ctx = Actor {
        cfg,
        std_: std_.clone(),
        current: actor.current.net()?,
        current_version: actor.current.version,
        target: actor.target.net()?,
        target_burn: None,
        inbox: actor
            .inbox
            .iter()
            .map(|v| {
                Ok(Published {
                    version: v.version,
                    loss: v.loss.unwrap_or(f32::NAN),
                    net: v.net()?,
                })
            })
            .collect::<Result<VecDeque<_>>>()?,
        pub_rx,
        work_tx,
        sample_rng: actor.sample_rng.restore()?,
        requests_sent: actor.requests_sent,
        device: cfg.backend.device(),
        observer: Observer::new(),
        scratch: Scratch::default(),
        q: vec![0.0; n_actions],
        batch: Batch::default(),
        losses: Vec::new(),
        waited_s: 0.0,
        targets_s: 0.0,
    };
    // The planner's demonstrations (DQfD): rebuilt from their seeds on every start, so they
    // need no checkpoint; the network is pre-trained on them once, before the first episode.
    let demo = if cfg.demonstrations.episodes > 0 {
        Some(demonstrations(cfg, &mut ctx)?)
    } else {
        None
    };
    if let Some(d) = &demo
        && actor.next_episode == 0
        && ctx.requests_sent == 0
    {
        for _ in 0..cfg.demonstrations.pretrain_steps {
            ctx.request_update(&replay, Some(d))?;
        }
    }
    // A resumed run keeps the rows of the episodes before its checkpoint.
    let mut metrics = CsvLog::open(&run.metrics(), HEADER, actor.next_episode)?;
    let mut evals = CsvLog::open(&run.eval(), EVAL_HEADER, actor.next_episode)?;

    let bar = if progress {
        ProgressBar::new(cfg.episodes)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} {bar:30.cyan/blue} {pos}/{len} {msg} [{elapsed_precise} < {eta_precise}]",
        )
        .expect("template"),
    );
    bar.set_prefix(cfg.name.clone());
    bar.set_position(actor.next_episode);

    let started = Instant::now();
    let base_elapsed = actor.elapsed_s;
    let (start_updates, start_env_steps) = (actor.requests_sent, actor.env_steps);
    let mut recent: VecDeque<bool> = actor.recent_success.iter().copied().collect();
    let mut world: Option<World> = None;
    let mut interrupted = false;
    let policy_meta = |episodes: u64, updates: u64| {
        let mut m = std::collections::BTreeMap::new();
        m.insert("command".to_string(), command.to_string());
        m.insert(
            "commit".to_string(),
            option_env!("SKYHARVEST_COMMIT")
                .unwrap_or("unknown")
                .to_string(),
        );
        m.insert("episodes".to_string(), episodes.to_string());
        m.insert("updates".to_string(), updates.to_string());
        m
    };

    let mut e = actor.next_episode;
    // Validation every eval_every episodes and once more after the last one.
    while e <= cfg.episodes {
        if cfg.eval_every > 0 && (e % cfg.eval_every == 0 || e == cfg.episodes) {
            let file = export(cfg, &std_, &ctx.current, policy_meta(e, ctx.requests_sent));
            let summary = validate(cfg, &file)?;
            evals.row(&format!(
                "{e},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.2}",
                summary.episodes,
                summary.sr,
                summary.dr,
                summary.cr,
                summary.zone_rate,
                summary.timeout_rate,
                summary.mission_time_s
            ))?;
            let key = (
                summary.sr,
                if summary.dr.is_nan() { 0.0 } else { summary.dr },
                -summary.mission_time_s.min(1e9),
            );
            if actor.best_eval.is_none_or(|b| key > b) {
                actor.best_eval = Some(key);
                std::fs::write(run.best_policy(), file.to_json())?;
            }
        }

        if e == cfg.episodes {
            break;
        }
        let mut scenario = generate(&cfg.generator, &mut stream(cfg.seed, e))?;
        if let Some([lo, hi]) = cfg.deadline_range {
            scenario.deadline_s = uav_core::scenario::uniform(
                &mut stream(derive_seed(cfg.seed, SEED_DEADLINE), e),
                lo,
                hi,
            );
        }
        match &mut world {
            Some(w) => w.reset(&scenario)?,
            None => world = Some(World::new(&cfg.env, &scenario)?),
        }
        let w = world.as_mut().expect("the world exists");
        let mut explore = stream(derive_seed(cfg.seed, SEED_EXPLORE), e);
        let eps = cfg.epsilon(e);
        let mut reward = 0.0;
        ctx.losses.clear();
        let mut s = Vec::with_capacity(obs_len);
        let mut s_next = Vec::with_capacity(obs_len);
        ctx.observe(w, &mut s);
        // The last n (s, a, r) of the episode, waiting to become n-step transitions.
        let mut window: VecDeque<(Vec<f32>, usize, f64)> = VecDeque::with_capacity(cfg.n_step);
        while !w.is_done() {
            let a = if explore.random::<f64>() < eps {
                explore.random_range(0..n_actions)
            } else {
                ctx.greedy(&s)
            };
            let out = w.step(a);
            reward += out.reward;
            ctx.observe(w, &mut s_next);
            record(&mut replay, &mut window, &s, a, &out, &s_next, cfg);
            actor.env_steps += 1;
            if replay.len() >= cfg.learn_start || demo.is_some() {
                ctx.request_update(&replay, demo.as_ref())?;
            }
            std::mem::swap(&mut s, &mut s_next);
        }

        let o = Outcome::of(w);
        recent.push_back(o.success);
        if recent.len() > 100 {
            recent.pop_front();
        }
        let loss = if ctx.losses.is_empty() {
            f64::NAN
        } else {
            ctx.losses.iter().map(|&l| l as f64).sum::<f64>() / ctx.losses.len() as f64
        };
        let elapsed = base_elapsed + started.elapsed().as_secs_f64();
        metrics.row(
            &EpisodeRow {
                episode: e,
                steps: w.steps(),
                reward,
                success: o.success,
                arrived: o.arrived,
                collided_uav: o.collided_uav,
                collided_zone: o.collided_zone,
                timed_out: o.timed_out,
                data_ratio: o.data_ratio(),
                mission_time_s: o.mission_time_s,
                loss,
                epsilon: eps,
                updates: ctx.requests_sent,
                env_steps: actor.env_steps,
                elapsed_s: elapsed,
            }
            .csv(),
        )?;
        e += 1;
        let secs = started.elapsed().as_secs_f64().max(1e-9);
        bar.set_position(e);
        bar.set_message(format!(
            "ε {eps:.2} R {reward:7.1} SR100 {:3.0}% {:.0} upd/s {:.0} env/s",
            100.0 * recent.iter().filter(|&&x| x).count() as f64 / recent.len() as f64,
            (ctx.requests_sent - start_updates) as f64 / secs,
            (actor.env_steps - start_env_steps) as f64 / secs,
        ));

        let stopping = stop.load(Ordering::SeqCst);
        if e % cfg.checkpoint_every == 0 || e == cfg.episodes || stopping {
            actor.next_episode = e;
            actor.elapsed_s = elapsed;
            actor.recent_success = recent.iter().copied().collect();
            save_checkpoint(&run, &mut ctx, &mut actor, &replay)?;
            std::fs::write(
                run.policy(),
                export(
                    cfg,
                    &std_,
                    &ctx.latest_net()?,
                    policy_meta(e, ctx.requests_sent),
                )
                .to_json(),
            )?;
        }
        if stopping {
            interrupted = e < cfg.episodes;
            break;
        }
    }
    bar.finish_and_clear();

    if std::env::var_os("SKYHARVEST_PROFILE").is_some() {
        eprintln!(
            "actor: waiting {:.2} s, targets {:.2} s, total {:.2} s",
            ctx.waited_s,
            ctx.targets_s,
            started.elapsed().as_secs_f64()
        );
    }
    let _ = ctx.work_tx.send(Work::Stop);
    let learner = learner_thread
        .join()
        .map_err(|_| anyhow::anyhow!("the learner thread panicked"))??;
    if !interrupted {
        let file = export(
            cfg,
            &std_,
            &learner.folded(),
            policy_meta(e, learner.steps()),
        );
        std::fs::write(run.policy(), file.to_json())?;
    }
    let secs = started.elapsed().as_secs_f64().max(1e-9);
    Ok(TrainOutcome {
        episodes: e,
        interrupted,
        policy: run.policy(),
        updates_per_s: (ctx.requests_sent - start_updates) as f64 / secs,
        env_steps_per_s: (actor.env_steps - start_env_steps) as f64 / secs,
    })
}

/// Records step (s, a, out, s') of an episode: into `window`, and into `replay` each n-step
/// transition the step completes (with `td_both`, each 1-step one too).
fn record(
    replay: &mut Replay,
    window: &mut VecDeque<(Vec<f32>, usize, f64)>,
    s: &[f32],
    a: usize,
    out: &StepOutcome,
    s_next: &[f32],
    cfg: &TrainConfig,
) {
    window.push_back((s.to_vec(), a, out.reward));
    if cfg.td_both && cfg.n_step > 1 {
        replay.push(
            s,
            a,
            out.reward as f32,
            s_next,
            out.terminal,
            out.truncated,
            cfg.gamma as f32,
        );
    }
    if out.done {
        // Flush: every window start gets the rest of the episode.
        while !window.is_empty() {
            push_window(
                replay,
                window,
                s_next,
                out.terminal,
                out.truncated,
                cfg.gamma,
            );
            window.pop_front();
        }
    } else if window.len() == cfg.n_step {
        push_window(replay, window, s_next, false, false, cfg.gamma);
        window.pop_front();
    }
}

/// The demonstration memory: the planner (behind the shield) flies `demonstrations.episodes`
/// training-distribution missions of their own seeds; every step is recorded as the agent's
/// are, the planner's action as the demonstrated one.
fn demonstrations(cfg: &TrainConfig, ctx: &mut Actor) -> Result<Replay> {
    let obs_len = observation_len(&cfg.env.sensing);
    let d = &cfg.demonstrations;
    // About 80 steps a mission (more with td_both).
    let per = if cfg.td_both && cfg.n_step > 1 { 2 } else { 1 };
    let mut memory = Replay::new((d.episodes as usize * 120 * per).max(1), obs_len);
    let planner = uav_core::policy::PolicyChoice::planner();
    let mut s = Vec::with_capacity(obs_len);
    let mut s_next = Vec::with_capacity(obs_len);
    for i in 0..d.episodes {
        let mut scenario = generate(
            &cfg.generator,
            &mut stream(derive_seed(cfg.seed, SEED_DEMO), i),
        )?;
        if let Some([lo, hi]) = cfg.deadline_range {
            scenario.deadline_s = uav_core::scenario::uniform(
                &mut stream(derive_seed(cfg.seed, SEED_DEMO ^ SEED_DEADLINE), i),
                lo,
                hi,
            );
        }
        let mut w = World::new(&cfg.env, &scenario)?;
        let mut policy = planner.build();
        policy.reset(&w);
        let mut window = VecDeque::with_capacity(cfg.n_step);
        ctx.observe(&w, &mut s);
        while !w.is_done() {
            let a = policy.act(&w);
            let out = w.step(a);
            ctx.observe(&w, &mut s_next);
            record(&mut memory, &mut window, &s, a, &out, &s_next, cfg);
            std::mem::swap(&mut s, &mut s_next);
        }
    }
    Ok(memory)
}

/// Stores the n-step transition that starts at the window's front: the discounted rewards of
/// the window, then a bootstrap from `s_next` discounted by γ^len.
fn push_window(
    replay: &mut Replay,
    window: &VecDeque<(Vec<f32>, usize, f64)>,
    s_next: &[f32],
    terminal: bool,
    truncated: bool,
    gamma: f64,
) {
    let (s0, a0, _) = &window[0];
    let mut ret = 0.0;
    let mut g = 1.0;
    for (_, _, r) in window {
        ret += g * r;
        g *= gamma;
    }
    replay.push(s0, *a0, ret as f32, s_next, terminal, truncated, g as f32);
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

/// The actor's state during a run.
struct Actor<'a> {
    cfg: &'a TrainConfig,
    std_: Standardizer,
    current: QNet,
    current_version: u64,
    target: QNet,
    /// The target network on the burn device (rebuilt when the target changes).
    target_burn: Option<BurnQNet>,
    inbox: VecDeque<Published>,
    pub_rx: Receiver<RawPublished>,
    work_tx: SyncSender<Work>,
    sample_rng: WorldRng,
    requests_sent: u64,
    device: burn::tensor::Device,
    observer: Observer,
    scratch: Scratch,
    q: Vec<f32>,
    batch: Batch,
    losses: Vec<f32>,
    /// Time spent waiting for the learner.
    waited_s: f64,
    /// Time spent computing targets.
    targets_s: f64,
}

impl Actor<'_> {
    fn observe(&mut self, w: &World, out: &mut Vec<f32>) {
        self.observer.observe(w, out);
        self.std_.apply(out);
    }

    fn greedy(&mut self, s: &[f32]) -> usize {
        self.current.forward(s, &mut self.scratch, &mut self.q);
        argmax(&self.q)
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
    /// network of step `requests_sent − 1` computes its targets. With demonstrations, a share
    /// of the minibatch comes from them (all of it until the agent's memory holds
    /// `learn_start` transitions).
    fn request_update(&mut self, replay: &Replay, demo: Option<&Replay>) -> Result<()> {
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
            Some(_) => ((self.cfg.demonstrations.share * n as f64).round() as usize).min(n),
        };
        self.batch.clear();
        if let Some(d) = demo {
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
            let next = match &q_online {
                // Double DQN: the online network picks, the target network evaluates.
                Some(q) => row_t[argmax(&q[i * a_count..(i + 1) * a_count])],
                None => row_t[argmax(row_t)],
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

    /// Waits for every update in flight; returns the networks received, in order.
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
    fn latest_net(&mut self) -> Result<QNet> {
        self.drain()?;
        Ok(self
            .inbox
            .back()
            .map_or_else(|| self.current.clone(), |p| p.net.clone()))
    }
}

fn save_checkpoint(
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

/// A policy file of `net` for `cfg`.
pub fn export(
    cfg: &TrainConfig,
    std_: &Standardizer,
    net: &QNet,
    meta: std::collections::BTreeMap<String, String>,
) -> PolicyFile {
    let actions = ActionSet::new(&cfg.env.motion, cfg.env.world.dt).expect("validated");
    PolicyFile {
        format: FORMAT.into(),
        version: FORMAT_VERSION,
        name: cfg.name.clone(),
        algo: cfg.algo,
        setting: cfg.setting,
        seed: cfg.seed,
        env: cfg.env.clone(),
        trained_zones: cfg.generator.no_fly_zones.clone(),
        actions: actions.actions().to_vec(),
        standardizer: std_.clone(),
        layers: net.to_layer_files(),
        meta,
    }
}

/// Greedy validation of a policy on the run's own validation episodes.
fn validate(cfg: &TrainConfig, file: &PolicyFile) -> Result<uav_core::metrics::Summary> {
    let mut policy = QPolicy::from_file(file)?;
    let mut tally = Tally::default();
    for i in 0..cfg.eval_episodes {
        let s = generate(&cfg.generator, &mut stream(VALIDATION_SEED, i))?;
        tally.add(&evaluate(&cfg.env.for_evaluation(), &s, &mut policy)?);
    }
    Ok(tally.summary())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn n_step_windows_discount_and_flush() {
        let mut replay = Replay::new(16, 1);
        let mut window: VecDeque<(Vec<f32>, usize, f64)> = VecDeque::new();
        for (k, r) in [1.0, 2.0, 4.0].iter().enumerate() {
            window.push_back((vec![k as f32], k, *r));
        }
        // 3-step return from state 0: 1 + 0.5·2 + 0.25·4 = 3, bootstrap discount 0.125.
        push_window(&mut replay, &window, &[9.0], false, false, 0.5);
        let mut b = Batch::default();
        let mut rng = <uav_core::rng::WorldRng as uav_core::rng::SeedableRng>::seed_from_u64(1);
        replay.sample(1, &mut rng, &mut b);
        assert_eq!(
            (
                b.states[0],
                b.actions[0],
                b.rewards[0],
                b.next_states[0],
                b.discount[0]
            ),
            (0.0, 0, 3.0, 9.0, 0.125)
        );
    }
}
