//! `trainer-cli sweep gather`: every task's network (or, with `--kept`, the one the project
//! keeps) flown on the same missions, and the table: a row per task, the mean and range per
//! group value, the paired comparisons.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use anyhow::{Context, Result, bail, ensure};

use super::sweep_folder::{Planned, absolute, done_path, read_planned, status_path};
use crate::cli::{Cli, SweepGatherArgs};
use crate::sweep::{Task, stats};

/// One task's figures on the gather missions.
struct Row<'a> {
    task: &'a Task,
    /// The network flown: the task's own (`done/NAME.json`) or, with `--kept`, the project's.
    network: String,
    summary: uav_core::metrics::Summary,
}

pub(super) fn gather(a: &SweepGatherArgs) -> Result<()> {
    let dir = absolute(&a.dir)?;
    let planned = read_planned(&dir)?;
    // Every task must be finished (or, with --kept, kept by the project): an average over
    // what is there would hide the failures.
    let mut missing = Vec::new();
    let mut networks = Vec::new();
    for t in &planned.tasks {
        let done = done_path(&dir, t);
        if done.exists() {
            networks.push(done);
            continue;
        }
        if a.kept
            && let Some(kept) = t.kept_network(&planned.root)
        {
            networks.push(kept);
            continue;
        }
        let status = std::fs::read_to_string(status_path(&dir, t))
            .map(|s| s.trim().to_string())
            .unwrap_or_else(|_| "never run".into());
        let kept = match (a.kept, t.kept.is_empty()) {
            (true, false) => format!("; not kept in {}", t.kept.join(" or ")),
            (false, false) => "; --kept would fly the project's network if it has one".into(),
            _ => String::new(),
        };
        missing.push(format!(
            "task {} ({}): {status} (log {}){kept}",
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
    for (t, network) in planned.tasks.iter().zip(networks) {
        bar.set_message(format!("task {} ({})", t.index, t.name));
        bar.set_position(0);
        args.policy.weights = Some(network.clone());
        let e = super::eval::evaluate(&args, &bar)
            .with_context(|| format!("gather: task {} ({})", t.index, t.name))?;
        // From the project folder where it lies there, else in full.
        let shown = network.strip_prefix(&planned.root).unwrap_or(&network);
        rows.push(Row {
            task: t,
            network: shown.display().to_string(),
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
        "| task | {} | SR | DR | CR | DSR | mission time (s) | network |\n",
        names.join(" | ")
    );
    md += &format!(
        "|---|{}---|---|---|---|---|---|\n",
        "---|".repeat(names.len())
    );
    let mut csv = format!(
        "task,{},episodes,sr,sr_lo,sr_hi,dr,cr,dsr,mission_time_s,network\n",
        names.join(",")
    );
    for r in rows {
        let s = &r.summary;
        let vars: Vec<&str> = names.iter().map(|n| r.task.vars[*n].as_str()).collect();
        md += &format!(
            "| {} | {} | {} [{}, {}] | {} | {} | {} | {} | `{}` |\n",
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
            },
            r.network
        );
        let _ = writeln!(
            csv,
            "{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.3},{}",
            r.task.name,
            vars.join(","),
            s.episodes,
            s.sr,
            s.sr_ci.0,
            s.sr_ci.1,
            s.dr,
            s.cr,
            s.dsr,
            s.mission_time_s,
            r.network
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
