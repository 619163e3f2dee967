//! `trainer-cli sweep`: plan a sweep into tasks and a Slurm array script, run a task (or every
//! task on this machine), gather the table.
//!
//! A planned sweep's folder holds `tasks.json` (the sweep and its expanded tasks, the project
//! folder the tasks run in and the trainer that planned them), `sweep.toml` (the file as
//! written), `sweep.sbatch`, `runs/` (every task's runs), `done/NAME.json` (a finished task's
//! network: the only mark of a finished task), `status/NAME` (running, interrupted or failed,
//! with the reason), `logs/` and, after `gather`, `results.md` and `results.csv`.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, bail, ensure};

use super::recipe::{Outcome, run_recipe};
use super::sweep_folder::{Planned, absolute, done_path, read_planned, status_path};
use crate::cli::{SweepAction, SweepArgs, SweepPlanArgs, SweepRunArgs, SweepTasksArgs};
use crate::sweep::{Sweep, Task, slurm};

/// A task stopped by a signal after checkpointing: the process exits with
/// [`slurm::INTERRUPTED`] so that the array script requeues it.
#[derive(Debug, thiserror::Error)]
#[error("{0}: interrupted after a checkpoint; run it again to resume")]
pub struct Interrupted(pub String);

pub fn run(args: SweepArgs) -> Result<()> {
    match args.action {
        SweepAction::Tasks(a) => list(&a),
        SweepAction::Plan(a) => plan(&a),
        SweepAction::Run(a) if a.local => run_local(&a),
        SweepAction::Run(a) => run_task(&a.dir, a.task.context("--task or --local")?),
        SweepAction::Gather(a) => super::sweep_gather::gather(&a),
    }
}

fn list(a: &SweepTasksArgs) -> Result<()> {
    let (sweep, _) = Sweep::read(&a.file)?;
    let tasks = sweep.tasks()?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&tasks)?);
    } else {
        for t in &tasks {
            println!("{}", t.name);
        }
    }
    Ok(())
}

fn plan(a: &SweepPlanArgs) -> Result<()> {
    let (sweep, text) = Sweep::read(&a.file)?;
    let tasks = sweep.tasks()?;
    let dir = absolute(&a.out)?;
    let planned = Planned {
        sweep,
        root: std::env::current_dir().context("cannot read the current folder")?,
        bin: std::env::current_exe().context("cannot find this trainer's path")?,
        tasks,
    };
    if dir.join("tasks.json").exists() {
        let old = read_planned(&dir)?;
        ensure!(
            old.sweep == planned.sweep && old.tasks == planned.tasks,
            "{} holds another sweep ({}): plan into another --out, or remove it",
            dir.display(),
            old.sweep.name
        );
    }
    for sub in ["runs", "done", "status", "logs"] {
        std::fs::create_dir_all(dir.join(sub))
            .with_context(|| format!("cannot create {}", dir.join(sub).display()))?;
    }
    let write = |name: &str, body: &str| {
        let path = dir.join(name);
        crate::train::checkpoint::write_atomically(&path, body)
            .with_context(|| format!("cannot write {}", path.display()))
    };
    write("tasks.json", &serde_json::to_string_pretty(&planned)?)?;
    write("sweep.toml", &text)?;
    let script = slurm::script(
        &planned.sweep.name,
        planned.tasks.len(),
        &planned.sweep.slurm,
        &dir,
        &planned.root,
        &planned.bin,
    );
    write("sweep.sbatch", &script)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(
            dir.join("sweep.sbatch"),
            std::fs::Permissions::from_mode(0o755),
        )?;
    }
    println!(
        "sweep {}: {} tasks planned in {}",
        planned.sweep.name,
        planned.tasks.len(),
        dir.display()
    );
    for t in &planned.tasks {
        println!("  task {}: {}", t.index, t.name);
    }
    println!("submit:    sbatch {}", dir.join("sweep.sbatch").display());
    println!(
        "or here:   trainer-cli sweep run {} --local --parallel 2",
        dir.display()
    );
    println!("then:      trainer-cli sweep gather {}", dir.display());
    Ok(())
}

fn set_status(dir: &Path, t: &Task, status: &str) -> Result<()> {
    let path = status_path(dir, t);
    crate::train::checkpoint::write_atomically(&path, &format!("{status}\n"))
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Runs task `index` of the sweep in `dir` (nothing when it is done).
fn run_task(dir: &Path, index: usize) -> Result<()> {
    let dir = absolute(dir)?;
    let planned = read_planned(&dir)?;
    let t = planned.tasks.get(index).with_context(|| {
        format!(
            "--task {index}: the sweep has {} tasks (0 to {})",
            planned.tasks.len(),
            planned.tasks.len().saturating_sub(1)
        )
    })?;
    let done = done_path(&dir, t);
    if done.exists() {
        println!("task {index} ({}): done; nothing to run", t.name);
        return Ok(());
    }
    std::env::set_current_dir(&planned.root)
        .with_context(|| format!("cannot enter the project folder {}", planned.root.display()))?;
    set_status(&dir, t, "running")?;
    let stop = super::patient_interrupt_flag("the task checkpoints and exits")?;
    let bar = super::progress(t.stages.len() as u64 + 1, "task");
    bar.set_prefix(t.name.clone());
    let partial = dir.join("done").join(format!(".{}.json.partial", t.name));
    let outcome = run_recipe(
        &t.recipe(),
        &t.runs_folder(&dir.join("runs")),
        &partial,
        stop,
        &bar,
    );
    bar.finish_and_clear();
    match outcome {
        Ok(Outcome::Shipped(_)) => {
            std::fs::rename(&partial, &done)
                .with_context(|| format!("cannot write {}", done.display()))?;
            set_status(&dir, t, "done")?;
            println!(
                "task {index} ({}): done; its network is {}",
                t.name,
                done.display()
            );
            Ok(())
        }
        Ok(Outcome::Interrupted) => {
            set_status(&dir, t, "interrupted")?;
            Err(Interrupted(format!("task {index} ({})", t.name)).into())
        }
        Err(e) => {
            set_status(&dir, t, &format!("failed: {e:#}"))?;
            Err(e.context(format!("task {index} ({})", t.name)))
        }
    }
}

/// Sends SIGTERM to a child (a task checkpoints on it); elsewhere than Linux, kills it.
fn terminate(child: &mut Child) {
    #[cfg(target_os = "linux")]
    {
        if let Ok(pid) = i32::try_from(child.id()) {
            // SAFETY: kill(2) with a pid this process spawned and has not reaped.
            #[allow(unsafe_code)]
            unsafe {
                libc::kill(pid, libc::SIGTERM);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = child.kill();
    }
}

/// Runs every task not yet done, `parallel` at a time, each as `sweep run DIR --task I` with its
/// log in DIR/logs/task-I.log.
fn run_local(a: &SweepRunArgs) -> Result<()> {
    ensure!(a.parallel >= 1, "--parallel: at least 1");
    let dir = absolute(&a.dir)?;
    let planned = read_planned(&dir)?;
    for name in &a.only {
        ensure!(
            planned.tasks.iter().any(|t| &t.name == name),
            "--only: the sweep has no task `{name}` (trainer-cli sweep plan lists them)"
        );
    }
    let chosen: Vec<&Task> = planned
        .tasks
        .iter()
        .filter(|t| a.only.is_empty() || a.only.contains(&t.name))
        .collect();
    let todo: Vec<&Task> = chosen
        .iter()
        .copied()
        .filter(|t| !done_path(&dir, t).exists())
        .collect();
    let skipped = chosen.len() - todo.len();
    if skipped > 0 {
        println!("{skipped} of {} tasks already done", chosen.len());
    }
    let stop: Arc<AtomicBool> = super::interrupt_flag("the running tasks checkpoint")?;
    let bin = std::env::current_exe().context("cannot find this trainer's path")?;
    let bar = super::progress(todo.len() as u64, "tasks");
    let mut queue = todo.into_iter();
    let mut running: Vec<(&Task, Child)> = Vec::new();
    let mut failed: Vec<String> = Vec::new();
    let mut interrupted: Vec<String> = Vec::new();
    let mut signalled = false;
    loop {
        while running.len() < a.parallel && !stop.load(Ordering::SeqCst) {
            let Some(t) = queue.next() else { break };
            let log_path = dir.join("logs").join(format!("task-{}.log", t.index));
            let log = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&log_path)
                .with_context(|| format!("cannot open {}", log_path.display()))?;
            let mut cmd = Command::new(&bin);
            // Its own process group: a Ctrl-C in the terminal reaches this process only, which
            // passes one SIGTERM on to each task.
            #[cfg(unix)]
            std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
            let child = cmd
                .args(["sweep", "run"])
                .arg(&dir)
                .args(["--task", &t.index.to_string()])
                .stdin(Stdio::null())
                .stdout(log.try_clone()?)
                .stderr(log)
                .spawn()
                .with_context(|| format!("cannot start task {}", t.index))?;
            bar.println(format!("task {} ({}): started", t.index, t.name));
            running.push((t, child));
        }
        if running.is_empty() {
            break;
        }
        if stop.load(Ordering::SeqCst) && !signalled {
            signalled = true;
            for (_, c) in &mut running {
                terminate(c);
            }
        }
        std::thread::sleep(Duration::from_millis(100));
        let mut i = 0;
        while i < running.len() {
            match running[i].1.try_wait()? {
                None => i += 1,
                Some(status) => {
                    let (t, _) = running.swap_remove(i);
                    let what = format!("task {} ({})", t.index, t.name);
                    let log = dir.join("logs").join(format!("task-{}.log", t.index));
                    match status.code() {
                        Some(0) => bar.println(format!("{what}: done")),
                        Some(slurm::INTERRUPTED) => {
                            bar.println(format!("{what}: interrupted after a checkpoint"));
                            interrupted.push(what);
                        }
                        _ => {
                            bar.println(format!(
                                "{what}: failed ({status}); its log: {}",
                                log.display()
                            ));
                            failed.push(format!("{what} (log {})", log.display()));
                        }
                    }
                    bar.inc(1);
                }
            }
        }
    }
    bar.finish_and_clear();
    if !failed.is_empty() {
        bail!("{} tasks failed: {}", failed.len(), failed.join("; "));
    }
    if stop.load(Ordering::SeqCst) || !interrupted.is_empty() {
        return Err(Interrupted(format!("sweep {}", planned.sweep.name)).into());
    }
    println!(
        "sweep {}: every task done; trainer-cli sweep gather {}",
        planned.sweep.name,
        dir.display()
    );
    Ok(())
}
