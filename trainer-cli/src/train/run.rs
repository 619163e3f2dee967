//! The training loop: the actor on this thread (`actor.rs`), the learner on its own
//! (`pipeline.rs`); validation and export in `export.rs`, transitions in `transitions.rs`.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rand::RngExt;
use uav_core::actions::ActionSet;
use uav_core::observation::observation_len;
use uav_core::qnet::Standardizer;
use uav_core::rng::{derive_seed, stream};
use uav_core::scenario::generate;
use uav_core::shield::in_mask;
use uav_core::trajectory::Outcome;
use uav_core::world::World;

use super::actor::{Actor, save_checkpoint};
use super::checkpoint::{self, ActorState, RngState, RunDir, Version};
use super::config::TrainConfig;
use super::export::{export, validate};
use super::metrics::{CsvLog, EVAL_HEADER, EpisodeRow, HEADER};
use super::pipeline::{Published, Work, start_learner};
use super::replay::Replay;
use super::stats;
use super::transitions::{SEED_DEADLINE, demonstrations, record};

pub use super::export::VALIDATION_SEED;

/// Stream offsets so that each use of the run's seed draws from its own sequence.
const SEED_INIT: u64 = 0x1;
const SEED_SAMPLE: u64 = 0x2;
const SEED_EXPLORE: u64 = 0x3;
const SEED_STATS: u64 = 0x4;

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
    let std_ = statistics(cfg, runs)?;
    super::on_own_pool(|| run(cfg, runs, std_, resume, stop, progress, command))
}

/// μ and σ of the observation (computed once, then read from `runs/cache`).
fn statistics(cfg: &TrainConfig, runs: &Path) -> Result<Standardizer> {
    stats::cached(
        &cfg.env,
        &cfg.generator,
        cfg.stats_samples,
        derive_seed(cfg.seed, SEED_STATS),
        &runs.join("cache"),
    )
}

/// The run's folder: a fresh one (refused if it exists), or one with a checkpoint to resume.
fn open_run_dir(runs: &Path, cfg: &TrainConfig, resume: bool) -> Result<RunDir> {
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
    record_machine(&run, resume)?;
    Ok(run)
}

/// Appends a line to `RUN/machine.log` for each start or resume: which it was and the CPU's
/// features (a resumed run may continue on another machine).
fn record_machine(run: &RunDir, resume: bool) -> Result<()> {
    use std::io::Write as _;
    let path = run.root.join("machine.log");
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    let how = if resume { "resume" } else { "start" };
    writeln!(file, "{how} {}", super::machine::cpu_features())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// The actor's state at the start of a fresh run.
fn fresh_state(cfg: &TrainConfig, first: &Published, obs_len: usize) -> (ActorState, Replay) {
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

fn progress_bar(cfg: &TrainConfig, progress: bool, position: u64) -> ProgressBar {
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
    bar.set_position(position);
    bar
}

/// Provenance written into every exported policy file, with the training facts a reader (or
/// a test) needs beyond the file's environment: whether the network learned from the planner's
/// demonstrations (`demonstrations`: their episodes) and behind the shield (`shield_mask`).
fn policy_meta(
    cfg: &TrainConfig,
    command: &str,
    episodes: u64,
    updates: u64,
) -> std::collections::BTreeMap<String, String> {
    let mut m = crate::provenance_meta(command);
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

fn run(
    cfg: &TrainConfig,
    runs: &Path,
    std_: Standardizer,
    resume: bool,
    stop: Arc<AtomicBool>,
    progress: bool,
    command: &str,
) -> Result<TrainOutcome> {
    let run = open_run_dir(runs, cfg, resume)?;
    let obs_len = observation_len(&cfg.env);
    let n_actions = ActionSet::new(&cfg.env.motion, cfg.env.world.dt)?.len();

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

    // The learner thread owns burn's autodiff state; its first publication is the initial
    // (or loaded) network.
    let learner = start_learner(
        cfg,
        obs_len,
        n_actions,
        SEED_INIT,
        resume_from,
        initial_steps,
    )?;
    let first = match learner.published.recv() {
        Ok(p) => p.fold(),
        // The thread ended before its first network: its error (a checkpoint that does not
        // load) says why.
        Err(_) => {
            return Err(match learner.handle.join() {
                Ok(Err(e)) => e,
                Ok(Ok(_)) => anyhow::anyhow!("the learner thread stopped before it started"),
                Err(_) => anyhow::anyhow!("the learner thread panicked"),
            });
        }
    };
    let (mut actor, mut replay) = restored.unwrap_or_else(|| fresh_state(cfg, &first, obs_len));
    anyhow::ensure!(
        replay.capacity() == cfg.replay,
        "the checkpoint's replay memory does not match --replay"
    );
    let mut ctx = Actor::new(
        cfg,
        std_.clone(),
        &actor,
        learner.published,
        learner.work,
        n_actions,
    )?;

    let demo = demonstrations_and_pretraining(cfg, &mut ctx, &actor, &replay)?;
    // A resumed run keeps the rows of the episodes before its checkpoint.
    let mut metrics = CsvLog::open(&run.metrics(), HEADER, actor.next_episode)?;
    let mut evals = CsvLog::open(&run.eval(), EVAL_HEADER, actor.next_episode)?;
    let bar = progress_bar(cfg, progress, actor.next_episode);

    let started = Instant::now();
    let base_elapsed = actor.elapsed_s;
    let (start_updates, start_env_steps) = (actor.requests_sent, actor.env_steps);
    let mut recent: VecDeque<bool> = actor.recent_success.iter().copied().collect();
    let mut world: Option<World> = None;
    let mut interrupted = false;

    let mut e = actor.next_episode;
    // Validation every eval_every episodes and once more after the last one.
    while e <= cfg.episodes {
        if cfg.eval_every > 0 && (e % cfg.eval_every == 0 || e == cfg.episodes) {
            let meta = policy_meta(cfg, command, e, ctx.requests_sent);
            validate_and_keep_best(cfg, &run, &std_, &ctx, &mut actor, &mut evals, e, meta)?;
        }
        if e == cfg.episodes {
            break;
        }

        let (mut row, success) = fly_episode(
            cfg,
            &mut ctx,
            &mut world,
            &mut replay,
            demo.as_ref(),
            &mut actor,
            e,
        )?;
        recent.push_back(success);
        if recent.len() > 100 {
            recent.pop_front();
        }
        let elapsed = base_elapsed + started.elapsed().as_secs_f64();
        row.elapsed_s = elapsed;
        metrics.row(&row.csv())?;
        e += 1;
        let secs = started.elapsed().as_secs_f64().max(1e-9);
        bar.set_position(e);
        bar.set_message(format!(
            "ε {:.2} R {:7.1} SR100 {:3.0}% {:.0} upd/s {:.0} env/s",
            row.epsilon,
            row.reward,
            100.0 * recent.iter().filter(|&&x| x).count() as f64 / recent.len() as f64,
            (ctx.requests_sent - start_updates) as f64 / secs,
            (actor.env_steps - start_env_steps) as f64 / secs,
        ));

        let stopping = stop.load(Ordering::SeqCst);
        if e % cfg.checkpoint_every == 0 || e == cfg.episodes || stopping {
            actor.next_episode = e;
            actor.elapsed_s = elapsed;
            actor.recent_success = recent.iter().copied().collect();
            checkpoint_and_export(cfg, &run, &std_, &mut ctx, &mut actor, &replay, command)?;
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
    let learner = learner
        .handle
        .join()
        .map_err(|_| anyhow::anyhow!("the learner thread panicked"))??;
    if !interrupted {
        let meta = policy_meta(cfg, command, e, learner.steps());
        checkpoint::write_atomically(
            &run.policy(),
            &export(cfg, &std_, &learner.folded(), meta).to_json(),
        )?;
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

/// The planner's demonstrations (DQfD), if asked for: rebuilt from their seeds on every
/// start, so they need no checkpoint; the network is pre-trained on them once, before the
/// first episode of a fresh run.
fn demonstrations_and_pretraining(
    cfg: &TrainConfig,
    ctx: &mut Actor,
    actor: &ActorState,
    replay: &Replay,
) -> Result<Option<Replay>> {
    if cfg.demonstrations.episodes == 0 {
        return Ok(None);
    }
    let demo = demonstrations(cfg, ctx)?;
    if actor.next_episode == 0 && ctx.requests_sent == 0 {
        for _ in 0..cfg.demonstrations.pretrain_steps {
            ctx.request_update(replay, Some((&demo, cfg.demonstrations.share_at(0))))?;
        }
    }
    Ok(Some(demo))
}

/// Saves the checkpoint (network, optimiser, replay memory, actor state) and writes the
/// latest network as `policy.json`.
fn checkpoint_and_export(
    cfg: &TrainConfig,
    run: &RunDir,
    std_: &Standardizer,
    ctx: &mut Actor,
    actor: &mut ActorState,
    replay: &Replay,
    command: &str,
) -> Result<()> {
    if let Err(e) = save_checkpoint(run, ctx, actor, replay) {
        // Free what the failed write took; the previous checkpoint was not touched.
        let _ = std::fs::remove_dir_all(run.root.join("checkpoint.new"));
        let kept = match checkpoint::episodes_of(&run.checkpoint()) {
            Some(n) => format!(
                "the previous checkpoint (after episode {n}) is intact: free space and run the same command with --resume"
            ),
            None => "no earlier checkpoint was kept".to_string(),
        };
        return Err(e.context(format!(
            "the checkpoint after episode {} could not be written; {kept}",
            actor.next_episode
        )));
    }
    let net = ctx.latest_net()?;
    let file = export(
        cfg,
        std_,
        &net,
        policy_meta(cfg, command, actor.next_episode, ctx.requests_sent),
    );
    checkpoint::write_atomically(&run.policy(), &file.to_json())
}

/// Greedy validation of the current network after `episode` episodes; its row goes to
/// `eval.csv`, the network to `networks/ep-NNNNNN.json` (every one is kept, so a network can be
/// chosen afterwards by a longer validation than the run's own), and the file becomes
/// `policy-best.json` when it beats the best so far by (SR, DR, −mission time).
#[allow(clippy::too_many_arguments)]
fn validate_and_keep_best(
    cfg: &TrainConfig,
    run: &RunDir,
    std_: &Standardizer,
    ctx: &Actor,
    actor: &mut ActorState,
    evals: &mut CsvLog,
    episode: u64,
    meta: std::collections::BTreeMap<String, String>,
) -> Result<()> {
    let file = export(cfg, std_, &ctx.current, meta);
    let summary = validate(cfg, &file)?;
    std::fs::create_dir_all(run.networks())?;
    std::fs::write(run.network_at(episode), file.to_json())?;
    evals.row(&format!(
        "{episode},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.2}",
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
    Ok(())
}

/// Flies training episode `e` with ε-greedy actions, recording its transitions and requesting
/// one gradient step per environment step; returns its metrics row (without the elapsed time)
/// and whether it succeeded.
fn fly_episode(
    cfg: &TrainConfig,
    ctx: &mut Actor,
    world: &mut Option<World>,
    replay: &mut Replay,
    demo: Option<&Replay>,
    actor: &mut ActorState,
    e: u64,
) -> Result<(EpisodeRow, bool)> {
    let mut scenario = generate(&cfg.generator, &mut stream(cfg.seed, e))?;
    if let Some([lo, hi]) = cfg.deadline_range {
        let mut rng = stream(derive_seed(cfg.seed, SEED_DEADLINE), e);
        scenario.deadline_s = uav_core::scenario::uniform(&mut rng, lo, hi);
    }
    match world {
        Some(w) => w.reset(&scenario)?,
        None => *world = Some(World::new(&cfg.env, &scenario)?),
    }
    let w = world.as_mut().expect("the world exists");
    let n_actions = w.actions().len();
    let obs_len = observation_len(&cfg.env);
    let mut explore = stream(derive_seed(cfg.seed, SEED_EXPLORE), e);
    let eps = cfg.epsilon(e);
    let demo = demo.map(|d| (d, cfg.demonstrations.share_at(e)));
    let mut reward = 0.0;
    ctx.losses.clear();
    let mut s = Vec::with_capacity(obs_len);
    let mut s_next = Vec::with_capacity(obs_len);
    ctx.observe(w, &mut s);
    // The actions allowed in s (all, unless training behind the shield).
    let mut mask = ctx.mask(w);
    // The last n (s, a, r) of the episode, waiting to become n-step transitions.
    let mut window: VecDeque<(Vec<f32>, usize, f64)> = VecDeque::with_capacity(cfg.n_step);
    while !w.is_done() {
        let a = if explore.random::<f64>() < eps {
            // A random allowed action: the k-th (with every action allowed, action k).
            let allowed = || (0..n_actions).filter(|&i| in_mask(mask, i));
            let k = explore.random_range(0..allowed().count());
            allowed().nth(k).expect("k is below the count")
        } else {
            ctx.greedy(&s, mask)
        };
        let out = w.step(a);
        reward += out.reward;
        ctx.observe(w, &mut s_next);
        let next_mask = ctx.mask(w);
        record(replay, &mut window, &s, a, &out, &s_next, next_mask, cfg);
        mask = next_mask;
        actor.env_steps += 1;
        if replay.len() >= cfg.learn_start || demo.is_some() {
            ctx.request_update(replay, demo)?;
        }
        std::mem::swap(&mut s, &mut s_next);
    }

    let o = Outcome::of(w);
    let loss = if ctx.losses.is_empty() {
        f64::NAN
    } else {
        ctx.losses.iter().map(|&l| l as f64).sum::<f64>() / ctx.losses.len() as f64
    };
    let row = EpisodeRow {
        episode: e,
        steps: w.steps(),
        reward,
        outcome: o,
        loss,
        epsilon: eps,
        updates: ctx.requests_sent,
        env_steps: actor.env_steps,
        elapsed_s: 0.0,
    };
    Ok((row, o.success))
}
