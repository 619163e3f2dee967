//! `trainer-cli recipe`: a shipped policy's pipeline, end to end, resumable.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail, ensure};

use crate::cli::RecipeArgs;
use crate::recipe::{Recipe, Step};
use crate::train::TrainConfig;
use crate::train::checkpoint::RunDir;

pub fn run(args: RecipeArgs) -> Result<()> {
    let r = Recipe::read(&args.file)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.runs.join("recipes").join(format!("{}.json", r.policy)));
    if args.check {
        let verdict = super::recipe_check::run(&r, &args.file, args.record.as_deref())?;
        println!("{}: {}", r.policy, verdict.describe());
        return Ok(());
    }
    if args.dry_run {
        println!("{}: {}", r.policy, r.about);
        for i in 0..r.stages.len() {
            let step = r.step(i, &args.runs)?;
            let state = match state(&step)? {
                State::Fresh => "would run".to_string(),
                State::Resume(e) => format!("would resume after episode {e}"),
                State::Done => "done".to_string(),
                State::Rebuild => "would rebuild".to_string(),
            };
            println!("stage {}: {state}: {}", i + 1, r.command(i, &args.runs));
        }
        println!(
            "ships {} as {}",
            r.ship_path(&args.runs).display(),
            out.display()
        );
        return Ok(());
    }
    let stop = super::interrupt_flag("the running stage checkpoints")?;
    let bar = super::progress(r.stages.len() as u64 + 1, "recipe");
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} {msg} [{elapsed_precise}]",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    bar.set_prefix(r.policy.clone());
    match run_recipe(&r, &args.runs, &out, stop, &bar)? {
        Outcome::Shipped(path) => {
            bar.finish_and_clear();
            println!("{}: every stage done; wrote {}", r.policy, path.display());
        }
        Outcome::Interrupted => {
            bar.abandon();
            anyhow::bail!(
                "{}: interrupted; run the same command again to resume",
                r.policy
            );
        }
    }
    Ok(())
}

/// What running a stage would do now.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum State {
    /// Nothing yet: it runs from the start.
    Fresh,
    /// A training run with a checkpoint after this many episodes: it resumes.
    Resume(u64),
    /// Finished: it is skipped.
    Done,
    /// Rebuilt every time (an ensemble: a second's work).
    Rebuild,
}

/// What running `step` now would do.
pub fn state(step: &Step) -> Result<State> {
    Ok(match step {
        Step::Train(a) => {
            let run = RunDir::new(&a.runs, &a.name);
            if !run.config().exists() {
                return Ok(State::Fresh);
            }
            let want = super::train::config_from_args(a)?;
            let text = std::fs::read_to_string(run.config())
                .with_context(|| format!("cannot read {}", run.config().display()))?;
            let have = TrainConfig::from_json(&text)
                .with_context(|| format!("{} is not a training config", run.config().display()))?;
            ensure!(
                serde_json::to_value(&have)? == serde_json::to_value(&want)?,
                "{} holds another run than this stage's (its config.json differs): remove it or use another --runs",
                run.root.display()
            );
            match episodes_exported(&run)? {
                Some(e) if e >= want.episodes => State::Done,
                Some(e) if run.has_checkpoint() => State::Resume(e),
                _ if run.has_checkpoint() => State::Resume(0),
                _ => bail!(
                    "{} was started but has no checkpoint to resume from: remove it",
                    run.root.display()
                ),
            }
        }
        Step::Ensemble(_) => State::Rebuild,
        Step::Distil(a) => {
            if a.out.exists() {
                State::Done
            } else {
                State::Fresh
            }
        }
    })
}

/// The episodes after which a run last exported its network (`policy.json`'s meta), if any.
fn episodes_exported(run: &RunDir) -> Result<Option<u64>> {
    if !run.policy().exists() {
        return Ok(None);
    }
    let file = crate::policies::read_policy_file(&run.policy())?;
    Ok(file.meta.get("episodes").and_then(|e| e.parse().ok()))
}

/// How a recipe run ended.
#[derive(Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Every stage done, the policy written here.
    Shipped(PathBuf),
    /// Stopped by a signal: running it again resumes.
    Interrupted,
}

/// Runs `recipe` (stages in `runs`), writing its policy to `out`. `stop` is the interrupt
/// flag (Ctrl-C, SIGTERM): a training stage checkpoints and the recipe stops.
pub fn run_recipe(
    recipe: &Recipe,
    runs: &Path,
    out: &Path,
    stop: Arc<AtomicBool>,
    bar: &indicatif::ProgressBar,
) -> Result<Outcome> {
    let n = recipe.stages.len();
    bar.set_length(n as u64 + 1);
    for i in 0..n {
        let step = recipe.step(i, runs)?;
        let st = state(&step)?;
        let what = describe(&step);
        bar.set_position(i as u64);
        match st {
            State::Done => {
                say(bar, format!("stage {}/{n} {what}: done, skipped", i + 1));
                continue;
            }
            State::Resume(e) => say(
                bar,
                format!("stage {}/{n} {what}: resuming after episode {e}", i + 1),
            ),
            State::Fresh | State::Rebuild => {
                say(bar, format!("stage {}/{n} {what}: running", i + 1))
            }
        }
        bar.set_message(what.clone());
        let command = recipe.command(i, runs);
        let finished = bar.suspend(|| run_step(step, st == State::Fresh, &command, &stop))?;
        if !finished || stop.load(Ordering::SeqCst) {
            say(
                bar,
                format!(
                    "stage {}/{n} {what}: interrupted; run the recipe again to resume",
                    i + 1
                ),
            );
            return Ok(Outcome::Interrupted);
        }
    }
    bar.set_position(n as u64);
    ship(recipe, runs, out)?;
    bar.set_position(n as u64 + 1);
    Ok(Outcome::Shipped(out.to_path_buf()))
}

/// A line about the recipe's progress, above the bar (or alone where the bar is hidden: not a
/// terminal).
fn say(bar: &indicatif::ProgressBar, line: String) {
    if bar.is_hidden() {
        eprintln!("{line}");
    } else {
        bar.println(line);
    }
}

fn describe(step: &Step) -> String {
    match step {
        Step::Train(a) => format!("train {}", a.name),
        Step::Ensemble(a) => format!("ensemble {}", a.name),
        Step::Distil(a) => format!("distil {}", a.name),
    }
}

/// Runs one stage; false when a signal stopped it.
fn run_step(step: Step, fresh: bool, command: &str, stop: &Arc<AtomicBool>) -> Result<bool> {
    match step {
        Step::Train(a) => {
            let cfg = super::train::config_from_args(&a)?;
            let out = crate::train::train(&cfg, &a.runs, !fresh, stop.clone(), !a.quiet, command)?;
            Ok(!out.interrupted)
        }
        Step::Ensemble(a) => {
            super::ensemble::run_with(a, command)?;
            Ok(true)
        }
        Step::Distil(a) => {
            // An unfinished distillation starts again (it is deterministic); its folder's
            // rounds are written anew.
            super::distil::run_with(*a, command)?;
            Ok(true)
        }
    }
}

/// Copies the recipe's chosen network to `out` as the policy `recipe.policy`, with the recipe
/// and the choice in its meta.
fn ship(recipe: &Recipe, runs: &Path, out: &Path) -> Result<()> {
    let src = recipe.ship_path(runs);
    let mut file = crate::policies::read_policy_file(&src)
        .with_context(|| format!("ship: the recipe's network {}", src.display()))?;
    file.name = recipe.policy.clone();
    file.meta.insert(
        "recipe".into(),
        format!("trainer-cli recipe (policy {})", recipe.policy),
    );
    file.meta.insert("selected".into(), recipe.selected.clone());
    file.meta.insert("run".into(), src.display().to_string());
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    std::fs::write(out, file.to_json()).with_context(|| format!("cannot write {}", out.display()))
}
