//! `trainer-cli recipe FILE --check`: the recipe's first stage, run for a few episodes, against
//! the record of what those episodes gave when the policy was shipped.
//!
//! A training run's `metrics.csv` holds, per episode, what the network did (steps, reward,
//! outcome, data) and how it learned (the mean loss to six decimals, the gradient steps): a
//! change anywhere in the world, the observation, the reward, the replay or the learner moves
//! some column within a few episodes. On the CPU class that wrote the record every column but
//! `elapsed_s` must repeat to the last digit. On another class (gemm picks other kernels, which
//! round differently) only the episodes before the first gradient step are CPU-independent:
//! those are compared, and the check says what it could not compare.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result, bail, ensure};

use crate::recipe::{Check, CheckRecord, Recipe, Step};
use crate::train::machine::cpu_features;

/// A metrics.csv, read: its header and rows, each a list of cells.
struct Metrics {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Metrics {
    fn read(path: &Path) -> Result<Self> {
        let (header, rows) = crate::train::metrics::read_cells(path)?;
        Ok(Self { header, rows })
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// What a check found.
#[derive(Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every compared episode equals the record of this CPU class.
    BitExact { episodes: u64, record: PathBuf },
    /// No record for this CPU class: the episodes before the first gradient step (this many)
    /// equal a record of another class; the rest cannot be compared here.
    BeforeLearning {
        episodes: usize,
        record: PathBuf,
        cpu: String,
        /// The CPU classes the recipe has records of.
        recorded: Vec<String>,
    },
}

impl Verdict {
    /// What the check found, in a sentence.
    pub fn describe(&self) -> String {
        match self {
            Verdict::BitExact { episodes, record } => format!(
                "the first {episodes} episodes of stage 1 repeat {} bit for bit",
                record.display()
            ),
            Verdict::BeforeLearning {
                episodes,
                record,
                cpu,
                recorded,
            } => {
                let compared = if *episodes == 0 {
                    "nothing before its first gradient step could be compared (it pretrains \
                     first)"
                        .to_string()
                } else {
                    format!(
                        "the {episodes} episodes before the first gradient step repeat {}",
                        record.display()
                    )
                };
                format!(
                    "no record for this CPU ({cpu}): {compared}; the rest repeats only on the \
                     recorded CPUs ({}). Add a record with --record FILE",
                    recorded.join("; ")
                )
            }
        }
    }
}

/// Runs the check of `recipe` (read from `file`); with `record`, also writes the brief run's
/// metrics.csv there.
pub fn run(recipe: &Recipe, file: &Path, record: Option<&Path>) -> Result<Verdict> {
    let check = recipe
        .check
        .as_ref()
        .with_context(|| format!("{}: has no [check] table to run", file.display()))?;
    let tmp = std::env::temp_dir().join(format!(
        "skyharvest-check-{}-{}",
        recipe.policy,
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&tmp);
    let result = brief_run(recipe, check, &tmp).and_then(|metrics_path| {
        if let Some(out) = record {
            std::fs::copy(&metrics_path, out)
                .with_context(|| format!("cannot write {}", out.display()))?;
        }
        let got = Metrics::read(&metrics_path)?;
        compare(check, &got, &cpu_features())
    });
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

/// Trains the first stage for `check.episodes` episodes in `runs`, without validation; returns
/// its metrics.csv. Its config is the stage's own but for the episode count and validation
/// (neither changes what an episode does: the schedules of ε and the demonstrations' share
/// are fixed by their own fields).
fn brief_run(recipe: &Recipe, check: &Check, runs: &Path) -> Result<PathBuf> {
    let Step::Train(args) = recipe.step(0, runs)? else {
        bail!("check: the first stage must be a `train` stage to be checked");
    };
    let mut cfg = super::train::config_from_args(&args)?;
    cfg.episodes = check.episodes;
    cfg.eval_every = 0;
    let never = Arc::new(AtomicBool::new(false));
    let command = format!(
        "{} (check: {} episodes)",
        recipe.command(0, runs),
        check.episodes
    );
    crate::train::train(&cfg, runs, false, never, false, &command)?;
    Ok(runs.join(&cfg.name).join("metrics.csv"))
}

fn compare(check: &Check, got: &Metrics, cpu: &str) -> Result<Verdict> {
    let n = check.episodes as usize;
    ensure!(
        got.rows.len() == n,
        "the brief run wrote {} episodes, not {n}",
        got.rows.len()
    );
    if let Some(rec) = check.records.iter().find(|r| r.cpu == cpu) {
        let want = Metrics::read(&rec.metrics)?;
        same_rows(got, &want, n, rec)?;
        return Ok(Verdict::BitExact {
            episodes: check.episodes,
            record: rec.metrics.clone(),
        });
    }
    let rec = &check.records[0];
    let want = Metrics::read(&rec.metrics)?;
    let updates = got
        .column("updates")
        .context("the brief run's metrics.csv has no updates column")?;
    let before = got
        .rows
        .iter()
        .take_while(|r| r.get(updates).map(String::as_str) == Some("0"))
        .count();
    same_rows(got, &want, before, rec)?;
    Ok(Verdict::BeforeLearning {
        episodes: before,
        record: rec.metrics.clone(),
        cpu: cpu.to_string(),
        recorded: check.records.iter().map(|r| r.cpu.clone()).collect(),
    })
}

/// The first `n` rows of `got` and `want` agree in every column but `elapsed_s`.
fn same_rows(got: &Metrics, want: &Metrics, n: usize, rec: &CheckRecord) -> Result<()> {
    ensure!(
        got.header == want.header,
        "{}: its columns ({}) are not the brief run's ({})",
        rec.metrics.display(),
        want.header.join(","),
        got.header.join(",")
    );
    ensure!(
        want.rows.len() >= n,
        "{}: records {} episodes, the check compares {n}",
        rec.metrics.display(),
        want.rows.len()
    );
    let elapsed = got.column("elapsed_s");
    for (e, (g, w)) in got.rows.iter().zip(&want.rows).take(n).enumerate() {
        for (c, name) in got.header.iter().enumerate() {
            if Some(c) == elapsed || g.get(c) == w.get(c) {
                continue;
            }
            bail!(
                "training numerics changed: episode {e}, {name} = {} where {} (recorded on {}) has {}. \
                 Re-ship the policy from its recipe, or undo the change",
                g.get(c).map_or("nothing", String::as_str),
                rec.metrics.display(),
                rec.cpu,
                w.get(c).map_or("nothing", String::as_str),
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics(rows: &[&str]) -> Metrics {
        Metrics {
            header: "episode,reward,loss,updates,elapsed_s"
                .split(',')
                .map(str::to_string)
                .collect(),
            rows: rows
                .iter()
                .map(|r| r.split(',').map(str::to_string).collect())
                .collect(),
        }
    }

    fn check(dir: &Path, cpu: &str, rows: &[&str]) -> Check {
        let path = dir.join(format!("{}.csv", cpu.replace(' ', "-")));
        let text = format!(
            "episode,reward,loss,updates,elapsed_s\n{}\n",
            rows.join("\n")
        );
        std::fs::write(&path, text).unwrap();
        Check {
            episodes: 3,
            records: vec![CheckRecord {
                cpu: cpu.into(),
                metrics: path,
                about: String::new(),
            }],
        }
    }

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "skyharvest-check-test-{name}-{}",
            std::process::id()
        ));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    const RECORDED: [&str; 3] = ["0,-1.5,NaN,0,0.1", "1,2.5,NaN,0,0.2", "2,3.0,4.25,10,0.3"];

    #[test]
    fn on_the_recording_cpu_every_column_but_elapsed_must_repeat() {
        let d = dir("same");
        let c = check(&d, "x86_64 avx2", &RECORDED);
        let got = metrics(&["0,-1.5,NaN,0,9", "1,2.5,NaN,0,9", "2,3.0,4.25,10,9"]);
        assert!(matches!(
            compare(&c, &got, "x86_64 avx2").unwrap(),
            Verdict::BitExact { episodes: 3, .. }
        ));
        let moved = metrics(&["0,-1.5,NaN,0,9", "1,2.5,NaN,0,9", "2,3.0,4.250001,10,9"]);
        let e = compare(&c, &moved, "x86_64 avx2").unwrap_err().to_string();
        assert!(
            e.contains("episode 2, loss = 4.250001") && e.contains("has 4.25"),
            "{e}"
        );
    }

    #[test]
    fn on_another_cpu_only_the_episodes_before_learning_are_compared() {
        let d = dir("other");
        let c = check(&d, "x86_64 avx2", &RECORDED);
        let got = metrics(&["0,-1.5,NaN,0,9", "1,2.5,NaN,0,9", "2,3.0,4.250001,10,9"]);
        assert_eq!(
            compare(&c, &got, "x86_64 avx512f").unwrap(),
            Verdict::BeforeLearning {
                episodes: 2,
                record: c.records[0].metrics.clone(),
                cpu: "x86_64 avx512f".into(),
                recorded: vec!["x86_64 avx2".into()],
            }
        );
        let world_moved = metrics(&["0,-1.5,NaN,0,9", "1,2.75,NaN,0,9", "2,3.0,4.25,10,9"]);
        let e = compare(&c, &world_moved, "x86_64 avx512f")
            .unwrap_err()
            .to_string();
        assert!(e.contains("episode 1, reward"), "{e}");
    }

    #[test]
    fn a_record_shorter_than_the_check_is_refused() {
        let d = dir("short");
        let c = check(&d, "x86_64 avx2", &RECORDED[..2]);
        let got = metrics(&RECORDED);
        let e = compare(&c, &got, "x86_64 avx2").unwrap_err().to_string();
        assert!(e.contains("records 2 episodes"), "{e}");
    }
}
