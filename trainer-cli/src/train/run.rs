//! The training loop: the actor on this thread (`actor.rs`), the learner on its own
//! (`pipeline.rs`); validation and export in `export.rs`, transitions in `transitions.rs`.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use uav_core::actions::ActionSet;
use uav_core::observation::observation_len;
use uav_core::qnet::Standardizer;
use uav_core::rng::derive_seed;

use super::checkpoint::{self, ActorState, RunDir};
use super::config::TrainConfig;
use super::link::LearnerLink;
use super::metrics::{CsvLog, EVAL_HEADER, HEADER};
use super::pipeline::{ChannelLink, Work, start_learner};
use super::reinforce::{Event, Reinforcement, SEED_INIT, SEED_STATS, fresh_state};
use super::stats;

pub use super::export::VALIDATION_SEED;

/// A run of the CLI: the learner on its own thread.
type Run = Reinforcement<ChannelLink>;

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

fn run(
    cfg: &TrainConfig,
    runs: &Path,
    std_: Standardizer,
    resume: bool,
    stop: Arc<AtomicBool>,
    progress: bool,
    command: &str,
) -> Result<TrainOutcome> {
    let run_dir = open_run_dir(runs, cfg, resume)?;
    let obs_len = observation_len(&cfg.env);
    let n_actions = ActionSet::new(&cfg.env.motion, cfg.env.world.dt)?.len();

    // A resumed run starts from its checkpoint; a fresh one from the seeded initialisation.
    let resume_from = if resume {
        Some(checkpoint::resume_dir(&run_dir)?)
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
    let mut link = learner.link;
    let first = match link.published() {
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
    let (mut actor, replay) = restored.unwrap_or_else(|| fresh_state(cfg, &first, obs_len));
    let meta = crate::provenance_meta(command);
    let mut rl = Reinforcement::new(cfg, std_, &actor, replay, link, meta)?;

    // A resumed run keeps the rows of the episodes before its checkpoint.
    let mut metrics = CsvLog::open(&run_dir.metrics(), HEADER, actor.next_episode)?;
    let mut evals = CsvLog::open(&run_dir.eval(), EVAL_HEADER, actor.next_episode)?;
    let bar = progress_bar(cfg, progress, actor.next_episode);

    let started = Instant::now();
    let base_elapsed = actor.elapsed_s;
    let (start_updates, start_env_steps) = (rl.updates(), rl.env_steps());
    let mut recent: VecDeque<bool> = actor.recent_success.iter().copied().collect();
    let mut interrupted = false;

    // Validation every eval_every episodes and once more after the last one (the run's
    // events, in order); a checkpoint every checkpoint_every episodes.
    while !rl.is_done() {
        match rl.advance(None)? {
            None => {}
            Some(Event::Validated {
                episode,
                summary,
                file,
            }) => keep_validated(&run_dir, &mut actor, &mut evals, episode, &summary, &file)?,
            Some(Event::Episode(mut row)) => {
                recent.push_back(row.outcome.success);
                if recent.len() > 100 {
                    recent.pop_front();
                }
                let elapsed = base_elapsed + started.elapsed().as_secs_f64();
                row.elapsed_s = elapsed;
                metrics.row(&row.csv())?;
                let e = rl.next_episode();
                let secs = started.elapsed().as_secs_f64().max(1e-9);
                bar.set_position(e);
                bar.set_message(format!(
                    "ε {:.2} R {:7.1} SR100 {:3.0}% {:.0} upd/s {:.0} env/s",
                    row.epsilon,
                    row.reward,
                    100.0 * recent.iter().filter(|&&x| x).count() as f64 / recent.len() as f64,
                    (rl.updates() - start_updates) as f64 / secs,
                    (rl.env_steps() - start_env_steps) as f64 / secs,
                ));

                let stopping = stop.load(Ordering::SeqCst);
                if e % cfg.checkpoint_every == 0 || e == cfg.episodes || stopping {
                    actor.elapsed_s = elapsed;
                    actor.recent_success = recent.iter().copied().collect();
                    checkpoint_and_export(&run_dir, &mut rl, &mut actor)?;
                }
                if stopping {
                    interrupted = e < cfg.episodes;
                    break;
                }
            }
        }
    }
    bar.finish_and_clear();

    let (e, updates, env_steps) = (rl.next_episode(), rl.updates(), rl.env_steps());
    let final_meta = rl.meta();
    let std_ = rl.standardizer().clone();
    let link = rl.into_link();
    if std::env::var_os("SKYHARVEST_PROFILE").is_some() {
        eprintln!(
            "actor: waiting {:.2} s, total {:.2} s",
            link.waited_s,
            started.elapsed().as_secs_f64()
        );
    }
    let _ = link.work.send(Work::Stop);
    let learner = learner
        .handle
        .join()
        .map_err(|_| anyhow::anyhow!("the learner thread panicked"))??;
    if !interrupted {
        let mut meta = final_meta;
        meta.insert("updates".to_string(), learner.steps().to_string());
        checkpoint::write_atomically(
            &run_dir.policy(),
            &super::export::export(cfg, &std_, &learner.folded(), meta).to_json(),
        )?;
    }
    let secs = started.elapsed().as_secs_f64().max(1e-9);
    Ok(TrainOutcome {
        episodes: e,
        interrupted,
        policy: run_dir.policy(),
        updates_per_s: (updates - start_updates) as f64 / secs,
        env_steps_per_s: (env_steps - start_env_steps) as f64 / secs,
    })
}

/// Saves the checkpoint (network, optimiser, replay memory, actor state) and writes the
/// latest network as `policy.json`.
fn checkpoint_and_export(run_dir: &RunDir, rl: &mut Run, actor: &mut ActorState) -> Result<()> {
    actor.next_episode = rl.next_episode();
    actor.env_steps = rl.env_steps();
    if let Err(e) = save_checkpoint(run_dir, rl, actor) {
        // Free what the failed write took; the previous checkpoint was not touched.
        let _ = std::fs::remove_dir_all(run_dir.root.join("checkpoint.new"));
        let kept = match checkpoint::episodes_of(&run_dir.checkpoint()) {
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
    let file = rl.latest()?;
    checkpoint::write_atomically(&run_dir.policy(), &file.to_json())
}

/// Writes a checkpoint of the run: the learner saves the network and the optimiser, the actor
/// its state and the replay memory, and the new checkpoint replaces the old one.
fn save_checkpoint(run_dir: &RunDir, rl: &mut Run, actor: &mut ActorState) -> Result<()> {
    rl.actor_mut().save_into(actor)?;
    let dir = run_dir.root.join("checkpoint.new");
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    std::fs::create_dir_all(&dir)?;
    rl.actor_mut().link.save(dir.clone())?;
    checkpoint::write_actor(&dir, actor, rl.replay())?;
    checkpoint::commit(run_dir)
}

/// Keeps a validation: its row goes to `eval.csv`, the network to `networks/ep-NNNNNN.json`
/// (every one is kept, so a network can be chosen afterwards by a longer validation than the
/// run's own), and the file becomes `policy-best.json` when it beats the best so far by (SR,
/// DR, −mission time).
fn keep_validated(
    run_dir: &RunDir,
    actor: &mut ActorState,
    evals: &mut CsvLog,
    episode: u64,
    summary: &uav_core::metrics::Summary,
    file: &uav_core::qnet::PolicyFile,
) -> Result<()> {
    std::fs::create_dir_all(run_dir.networks())?;
    std::fs::write(run_dir.network_at(episode), file.to_json())?;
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
        std::fs::write(run_dir.best_policy(), file.to_json())?;
    }
    Ok(())
}
