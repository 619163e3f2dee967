//! `trainer-cli sweep`: plan a sweep into tasks and a Slurm array script, run a task (or every
//! task on this machine), gather the table.
//!
//! A planned sweep's folder holds `tasks.json` (the sweep and its expanded tasks, the project
//! folder the tasks run in and the trainer that planned them), `sweep.toml` (the file as
//! written), `sweep.sbatch`, `runs/` (every task's runs), `done/NAME.json` (a finished task's
//! network: the only mark of a finished task), `status/NAME` (running, interrupted or failed,
//! with the reason), `logs/` and, after `gather`, `results.md` and `results.csv`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, bail, ensure};
use serde::{Deserialize, Serialize};

use super::recipe::{Outcome, run_recipe};
use crate::cli::{Cli, SweepAction, SweepArgs, SweepGatherArgs, SweepPlanArgs, SweepRunArgs};
use crate::sweep::{Sweep, Task, slurm, stats};

/// A task stopped by a signal after checkpointing: the process exits with
/// [`slurm::INTERRUPTED`] so that the array script requeues it.
#[derive(Debug, thiserror::Error)]
#[error("{0}: interrupted after a checkpoint; run it again to resume")]
pub struct Interrupted(pub String);

/// `tasks.json`: a planned sweep.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Planned {
    /// The sweep file, parsed.
    sweep: Sweep,
    /// The project folder the tasks run in (their relative paths start there).
    root: PathBuf,
    /// The trainer that planned the sweep (the array script runs it).
    bin: PathBuf,
    /// The tasks.
    tasks: Vec<Task>,
}

pub fn run(args: SweepArgs) -> Result<()> {
    match args.action {
        SweepAction::Plan(a) => plan(&a),
        SweepAction::Run(a) if a.local => run_local(&a),
        SweepAction::Run(a) => run_task(&a.dir, a.task.context("--task or --local")?),
        SweepAction::Gather(a) => gather(&a),
    }
}

fn absolute(p: &Path) -> Result<PathBuf> {
    std::path::absolute(p).with_context(|| format!("cannot resolve {}", p.display()))
}

fn read_planned(dir: &Path) -> Result<Planned> {
    let path = dir.join("tasks.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "cannot read {} (plan the sweep first: trainer-cli sweep plan FILE --out DIR)",
            path.display()
        )
    })?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a planned sweep", path.display()))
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

fn done_path(dir: &Path, t: &Task) -> PathBuf {
    dir.join("done").join(format!("{}.json", t.name))
}

fn status_path(dir: &Path, t: &Task) -> PathBuf {
    dir.join("status").join(&t.name)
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
    let outcome = run_recipe(&t.recipe(), &dir.join("runs"), &partial, stop, &bar);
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
    let todo: Vec<&Task> = planned
        .tasks
        .iter()
        .filter(|t| !done_path(&dir, t).exists())
        .collect();
    let skipped = planned.tasks.len() - todo.len();
    if skipped > 0 {
        println!("{skipped} of {} tasks already done", planned.tasks.len());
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

/// One task's figures on the gather missions.
struct Row<'a> {
    task: &'a Task,
    summary: uav_core::metrics::Summary,
}

fn gather(a: &SweepGatherArgs) -> Result<()> {
    let dir = absolute(&a.dir)?;
    let planned = read_planned(&dir)?;
    // Every task must be finished: an average over what is there would hide the failures.
    let mut missing = Vec::new();
    for t in &planned.tasks {
        if done_path(&dir, t).exists() {
            continue;
        }
        let status = std::fs::read_to_string(status_path(&dir, t))
            .map(|s| s.trim().to_string())
            .unwrap_or_else(|_| "never run".into());
        missing.push(format!(
            "task {} ({}): {status} (log {})",
            t.index,
            t.name,
            dir.join("logs")
                .join(format!("task-{}.log", t.index))
                .display()
        ));
    }
    ensure!(
        missing.is_empty(),
        "gather: {} of {} tasks are not finished, so nothing is averaged:\n  {}",
        missing.len(),
        planned.tasks.len(),
        missing.join("\n  ")
    );
    let g = &planned.sweep.gather;
    let bar = super::progress(0, "gathering");
    // eval's options, parsed once; each task's network is set below.
    let mut argv: Vec<String> = ["trainer-cli", "eval", "--policy", "d3qn", "--weights", "-"]
        .map(String::from)
        .into();
    argv.extend(shlex::split(&g.eval).context("gather.eval: unbalanced quotes")?);
    let cli = <Cli as clap::Parser>::try_parse_from(&argv).map_err(|e| {
        anyhow::anyhow!(
            "gather.eval: {}",
            e.to_string().lines().next().unwrap_or("")
        )
    })?;
    let crate::cli::Command::Eval(mut args) = cli.command else {
        bail!("gather.eval: not eval's options")
    };
    let mut rows = Vec::new();
    for t in &planned.tasks {
        args.policy.weights = Some(done_path(&dir, t));
        bar.set_message(format!("task {} ({})", t.index, t.name));
        bar.set_position(0);
        let e = super::eval::evaluate(&args, &bar)
            .with_context(|| format!("gather: task {} ({})", t.index, t.name))?;
        rows.push(Row {
            task: t,
            summary: e.summary,
        });
    }
    bar.finish_and_clear();
    let (md, csv) = tabulate(&planned, &rows);
    for (name, body) in [("results.md", &md), ("results.csv", &csv)] {
        let path = dir.join(name);
        std::fs::write(&path, body).with_context(|| format!("cannot write {}", path.display()))?;
    }
    print!("{md}");
    println!(
        "\nwrote {} and {}",
        dir.join("results.md").display(),
        dir.join("results.csv").display()
    );
    Ok(())
}

/// The results: one row per task, one per group value, the paired comparisons.
fn tabulate(planned: &Planned, rows: &[Row]) -> (String, String) {
    let sweep = &planned.sweep;
    let g = &sweep.gather;
    let names: Vec<&str> = sweep.vary.iter().map(|v| v.name.as_str()).collect();
    // A rate over no missions (DR with no success) is a dash.
    let pct = |x: f64| {
        if x.is_nan() {
            "—".to_string()
        } else {
            format!("{:.2}", 100.0 * x)
        }
    };
    let mut md = format!("# Sweep {}\n\n", sweep.name);
    if !sweep.about.is_empty() {
        md += &format!("{}\n\n", sweep.about);
    }
    md += &format!(
        "Every task's network on the same missions (`trainer-cli eval {}`); rates in %, SR with its 95 % Wilson interval.\n\n",
        g.eval
    );
    md += &format!(
        "| task | {} | SR | DR | CR | DSR | mission time (s) |\n",
        names.join(" | ")
    );
    md += &format!("|---|{}---|---|---|---|---|\n", "---|".repeat(names.len()));
    let mut csv = format!(
        "task,{},episodes,sr,sr_lo,sr_hi,dr,cr,dsr,mission_time_s\n",
        names.join(",")
    );
    for r in rows {
        let s = &r.summary;
        let vars: Vec<&str> = names.iter().map(|n| r.task.vars[*n].as_str()).collect();
        md += &format!(
            "| {} | {} | {} [{}, {}] | {} | {} | {} | {} |\n",
            r.task.name,
            vars.join(" | "),
            pct(s.sr),
            pct(s.sr_ci.0),
            pct(s.sr_ci.1),
            pct(s.dr),
            pct(s.cr),
            pct(s.dsr),
            if s.mission_time_s.is_nan() {
                "—".to_string()
            } else {
                format!("{:.2}", s.mission_time_s)
            }
        );
        let _ = writeln!(
            csv,
            "{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.3}",
            r.task.name,
            vars.join(","),
            s.episodes,
            s.sr,
            s.sr_ci.0,
            s.sr_ci.1,
            s.dr,
            s.cr,
            s.dsr,
            s.mission_time_s
        );
    }
    // One row per group value: the mean over its tasks and the range.
    let group_values = sweep.values_of(&g.group).expect("checked by parse");
    let of = |value: &str| {
        rows.iter()
            .filter(|r| r.task.vars[&g.group] == value)
            .collect::<Vec<&Row>>()
    };
    md += &format!("\nBy {} (mean over its tasks; range):\n\n", g.group);
    md += &format!(
        "| {} | tasks | SR | DR | CR | DSR |{}\n",
        g.group,
        if g.paper.is_empty() {
            ""
        } else {
            " paper's SR |"
        }
    );
    md += &format!(
        "|---|---|---|---|---|---|{}\n",
        if g.paper.is_empty() { "" } else { "---|" }
    );
    for value in &group_values {
        let rs = of(value);
        let col = |f: &dyn Fn(&uav_core::metrics::Summary) -> f64| {
            let xs: Vec<f64> = rs
                .iter()
                .map(|r| 100.0 * f(&r.summary))
                .filter(|x| !x.is_nan())
                .collect();
            if xs.is_empty() {
                return "—".to_string();
            }
            let (lo, hi) = xs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            format!("{:.2} ({lo:.2}-{hi:.2})", stats::mean(&xs))
        };
        md += &format!(
            "| {value} | {} | {} | {} | {} | {} |{}\n",
            rs.len(),
            col(&|s| s.sr),
            col(&|s| s.dr),
            col(&|s| s.cr),
            col(&|s| s.dsr),
            if g.paper.is_empty() {
                String::new()
            } else {
                g.paper
                    .get(value)
                    .map_or(" |".into(), |p| format!(" {p} |"))
            }
        );
    }
    if let Some(pair) = &g.pair
        && !g.compare.is_empty()
    {
        {
            md += &format!(
                "\nPaired by {pair} (the tasks of both with the same {pair}): the mean SR difference in points with a 95 % t interval over the pairs.\n\n"
            );
            md += &format!(
                "| difference | pairs | SR difference |{}\n",
                if g.paper.is_empty() { "" } else { " paper's |" }
            );
            md += &format!(
                "|---|---|---|{}\n",
                if g.paper.is_empty() { "" } else { "---|" }
            );
            for [x, y] in &g.compare {
                let by_pair = |value: &str| {
                    of(value)
                        .into_iter()
                        .map(|r| (r.task.vars[pair].as_str(), 100.0 * r.summary.sr))
                        .collect::<BTreeMap<&str, f64>>()
                };
                let (bx, by) = (by_pair(x), by_pair(y));
                let diffs: Vec<f64> = bx
                    .iter()
                    .filter_map(|(k, a)| by.get(k).map(|b| a - b))
                    .collect();
                let d = stats::paired(&diffs);
                let interval = if d.lo.is_nan() {
                    String::new()
                } else {
                    format!(" [{:+.2}, {:+.2}]", d.lo, d.hi)
                };
                let paper = match (g.paper.get(x), g.paper.get(y)) {
                    (Some(a), Some(b)) => format!(" {:+.1} |", a - b),
                    _ if g.paper.is_empty() => String::new(),
                    _ => " |".into(),
                };
                md += &format!(
                    "| {x} − {y} | {} | {:+.2}{interval} |{paper}\n",
                    d.n, d.mean
                );
            }
        }
    }
    (md, csv)
}
