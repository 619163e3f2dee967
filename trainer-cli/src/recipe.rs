//! Recipes: a shipped policy's whole pipeline as one file (`recipes/*.toml`), run end to end by
//! `trainer-cli recipe FILE`.
//!
//! A recipe lists its stages, each one `trainer-cli` command line (`train`, `ensemble` or
//! `distil`, exactly as a person would type it, with `{runs}` for the runs folder), and the file
//! it ships. Running it again picks up where it stopped: a finished stage is skipped, a training
//! run with a checkpoint resumes from it (bit for bit, as `train --resume` does), an unfinished
//! distillation starts again (it is deterministic), and an ensemble is always rebuilt (it takes
//! a second). Stages that two recipes share (the lineup's distilled policies share their
//! teacher's three training runs) run once per runs folder. This module reads recipes;
//! `commands::recipe` runs them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail, ensure};
use clap::{CommandFactory, FromArgMatches};
use serde::Deserialize;

use crate::cli::{Cli, Command, DistilArgs, EnsembleArgs, TrainArgs};

/// A recipe file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// The id of the policy it makes (e.g. `d3qn-s1-distilled`).
    pub policy: String,
    /// One sentence: what the policy is.
    pub about: String,
    /// The stages, in order.
    #[serde(rename = "stage")]
    pub stages: Vec<Stage>,
    /// The file the recipe ships, once every stage is done (`{runs}` for the runs folder).
    pub ship: String,
    /// Why that file (how the network was chosen), recorded in the shipped file's meta.
    pub selected: String,
    /// How `recipe --check` compares the first stage with what it gave when the policy was
    /// shipped (none: the recipe has no check).
    #[serde(default)]
    pub check: Option<Check>,
}

/// The first stage's first episodes, run briefly and compared row for row with a record of
/// what they gave: a change that alters training numerics shows at once.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// How many episodes of the first stage (a `train` stage) are run and compared.
    pub episodes: u64,
    /// What those episodes gave, one record per CPU class (gemm's kernels are chosen by the
    /// CPU's features, so training repeats to the bit only on the class that recorded it).
    #[serde(rename = "record")]
    pub records: Vec<CheckRecord>,
}

/// One record of a check: a `metrics.csv` and the CPU class that wrote it.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckRecord {
    /// The CPU's features as a run's `machine.log` names them (`x86_64 sse4.1 ... avx2`).
    pub cpu: String,
    /// The run's `metrics.csv` (its first `episodes` rows are compared; `elapsed_s` is not).
    pub metrics: PathBuf,
    /// Where the record comes from (the shipped run's own log, or a later brief run).
    #[serde(default)]
    pub about: String,
}

/// One stage of a recipe.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage {
    /// What the stage is for.
    #[serde(default)]
    pub about: String,
    /// Its `trainer-cli` command line: `train ...`, `ensemble ...` or `distil ...` (the
    /// program's name may lead), `{runs}` for the runs folder.
    pub run: String,
}

/// A stage's command, parsed.
#[derive(Debug)]
pub enum Step {
    /// `trainer-cli train`.
    Train(Box<TrainArgs>),
    /// `trainer-cli ensemble`.
    Ensemble(EnsembleArgs),
    /// `trainer-cli distil`.
    Distil(Box<DistilArgs>),
}

/// The longest command a stage may have, in bytes.
pub const MAX_RUN: usize = 4096;

/// The longest recipe file in bytes (the lineup's are under 4 KB): a longer one is refused
/// before it is parsed.
pub const MAX_TEXT: usize = 1 << 20;

impl Recipe {
    /// Reads and checks a recipe file: every stage parses as a `trainer-cli` command.
    pub fn read(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path, MAX_TEXT, "recipe")?;
        Self::parse(&text).with_context(|| format!("{} is not a usable recipe", path.display()))
    }

    /// Parses a recipe's text and checks its stages (with `runs` as the runs folder); the
    /// refusal is clipped ([`uav_core::clip`]: a stage's command or a TOML line is quoted).
    pub fn parse(text: &str) -> Result<Self> {
        Self::parse_unclipped(text)
            .map_err(|e| anyhow::anyhow!(uav_core::clip::clip(&format!("{e:#}"))))
    }

    fn parse_unclipped(text: &str) -> Result<Self> {
        let recipe: Recipe = parse_toml(text, "recipe", MAX_TEXT)?;
        ensure!(
            !recipe.policy.is_empty(),
            "policy: must name the policy the recipe makes"
        );
        ensure!(!recipe.stages.is_empty(), "stage: a recipe needs stages");
        for (i, stage) in recipe.stages.iter().enumerate() {
            // Longer commands than any recipe needs make clap's suggestions slow (fuzzing).
            ensure!(
                stage.run.len() <= MAX_RUN,
                "stage[{i}].run: {} characters, more than the {MAX_RUN} a command may have",
                stage.run.len()
            );
        }
        for i in 0..recipe.stages.len() {
            recipe.step(i, Path::new("runs"))?;
        }
        if let Some(check) = &recipe.check {
            ensure!(check.episodes > 0, "check.episodes: must be at least 1");
            ensure!(
                !check.records.is_empty(),
                "check.record: a check needs at least one record"
            );
            ensure!(
                matches!(recipe.step(0, Path::new("runs"))?, Step::Train(_)),
                "check: the first stage must be a `train` stage to be checked"
            );
        }
        Ok(recipe)
    }

    /// Stage `i`'s command with `{runs}` replaced, parsed; its own runs folder is `runs`.
    pub fn step(&self, i: usize, runs: &Path) -> Result<Step> {
        let stage = &self.stages[i];
        let line = stage.run.replace("{runs}", &runs.to_string_lossy());
        let words = shlex::split(&line)
            .with_context(|| format!("stage[{i}].run: unbalanced quotes in `{}`", stage.run))?;
        let mut argv = vec!["trainer-cli".to_string()];
        argv.extend(words.into_iter().skip_while(|w| w.ends_with("trainer-cli")));
        let cli = parse_cli(&argv).map_err(|e| {
            // clap's message without its usage lines ("error: ..." and what it names).
            let text = e.to_string();
            let said: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more"))
                .collect();
            anyhow::anyhow!(
                "stage[{i}].run: {}",
                said.join(" ").trim_start_matches("error: ")
            )
        })?;
        Ok(match cli.command {
            Command::Train(mut a) => {
                ensure!(
                    !a.resume,
                    "stage[{i}].run: a recipe resumes its runs itself; drop --resume"
                );
                a.runs = runs.to_path_buf();
                Step::Train(a)
            }
            Command::Ensemble(a) => Step::Ensemble(a),
            Command::Distil(mut a) => {
                a.runs = runs.to_path_buf();
                Step::Distil(Box::new(a))
            }
            other => bail!(
                "stage[{i}].run: a recipe's stage is `train`, `ensemble` or `distil`, got `{}`",
                argv.get(1)
                    .map_or_else(|| format!("{other:?}"), Clone::clone)
            ),
        })
    }

    /// The command line stage `i` records as its provenance (as a person would type it).
    pub fn command(&self, i: usize, runs: &Path) -> String {
        let line = self.stages[i]
            .run
            .replace("{runs}", &runs.to_string_lossy());
        if line.trim_start().starts_with("trainer-cli") {
            line
        } else {
            format!("trainer-cli {line}")
        }
    }

    /// The shipped file's path in `runs`.
    pub fn ship_path(&self, runs: &Path) -> PathBuf {
        PathBuf::from(self.ship.replace("{runs}", &runs.to_string_lossy()))
    }
}

/// A TOML file's text (a recipe's, a sweep's) parsed as `T`: refused unread when it is longer
/// than `max` bytes, its refusal clipped ([`uav_core::clip`]: a TOML line is quoted).
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    what: &str,
    max: usize,
) -> Result<T> {
    ensure!(
        text.len() <= max,
        "{what}: is {} bytes long, more than the {max} a {what} may have",
        text.len()
    );
    toml::from_str(text).map_err(|e| anyhow::anyhow!(uav_core::clip::clip(&e.to_string())))
}

/// `argv` parsed as `Cli::try_parse_from` does, by one `clap::Command` per thread built once:
/// building trainer-cli's command (every subcommand's arguments) costs more than parsing a
/// stage, and a recipe has several.
fn parse_cli(argv: &[String]) -> Result<Cli, clap::Error> {
    thread_local! {
        static COMMAND: std::cell::RefCell<clap::Command> = std::cell::RefCell::new(Cli::command());
    }
    COMMAND.with_borrow_mut(|cmd| {
        let mut matches = cmd.try_get_matches_from_mut(argv)?;
        Cli::from_arg_matches_mut(&mut matches).map_err(|e| e.format(cmd))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHORT: &str = r#"
policy = "tiny"
about = "A tiny recipe."
ship = "{runs}/tiny-distilled/round-1.json"
selected = "round 1"

[[stage]]
about = "one training run"
run = "trainer-cli train --name tiny-a --seed 3 --episodes 4"

[[stage]]
run = "ensemble --name tiny-e --out {runs}/tiny-e.json {runs}/tiny-a/policy.json {runs}/tiny-a/policy.json"

[[stage]]
run = "distil {runs}/tiny-e.json --name tiny-distilled --out '{runs}/tiny distilled.json' --rounds 2"
"#;

    #[test]
    fn a_recipe_parses_into_its_commands_with_the_runs_folder_filled_in() {
        let r = Recipe::parse(SHORT).unwrap();
        assert_eq!(r.stages.len(), 3);
        let runs = Path::new("/tmp/r");
        match r.step(0, runs).unwrap() {
            Step::Train(a) => {
                assert_eq!(
                    (a.name.as_str(), a.seed, a.episodes),
                    ("tiny-a", 3, Some(4))
                );
                assert_eq!(a.runs, runs);
            }
            other => panic!("{other:?}"),
        }
        match r.step(1, runs).unwrap() {
            Step::Ensemble(a) => {
                assert_eq!(
                    a.members,
                    [
                        runs.join("tiny-a/policy.json"),
                        runs.join("tiny-a/policy.json")
                    ]
                )
            }
            other => panic!("{other:?}"),
        }
        match r.step(2, runs).unwrap() {
            Step::Distil(a) => {
                assert_eq!(a.out, runs.join("tiny distilled.json"));
                assert_eq!((a.rounds, a.runs.as_path()), (2, runs));
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(r.ship_path(runs), runs.join("tiny-distilled/round-1.json"));
        assert_eq!(
            r.command(1, runs),
            "trainer-cli ensemble --name tiny-e --out /tmp/r/tiny-e.json /tmp/r/tiny-a/policy.json /tmp/r/tiny-a/policy.json"
        );
    }

    #[test]
    fn a_bad_recipe_names_the_field_and_why() {
        let e = |text: &str| format!("{:#}", Recipe::parse(text).unwrap_err());
        let base = "policy = \"p\"\nabout = \"a\"\nship = \"s\"\nselected = \"x\"\n";
        assert!(e(base).contains("stage"), "{}", e(base));
        let unknown = format!("{base}[[stage]]\nrun = \"scenario --random --seed 1\"\n");
        assert!(
            e(&unknown).contains("stage[0].run") && e(&unknown).contains("`scenario`"),
            "{}",
            e(&unknown)
        );
        let flag = format!("{base}[[stage]]\nrun = \"train --name a --no-such-flag\"\n");
        assert!(
            e(&flag).contains("stage[0].run") && e(&flag).contains("--no-such-flag"),
            "{}",
            e(&flag)
        );
        let resume = format!("{base}[[stage]]\nrun = \"train --name a --resume\"\n");
        assert!(e(&resume).contains("drop --resume"), "{}", e(&resume));
        let typo = format!("{base}[[stage]]\nrun = \"train --name a\"\nrn = 1\n");
        assert!(e(&typo).contains("rn"), "{}", e(&typo));
        let quotes = format!("{base}[[stage]]\nrun = \"train --name 'a\"\n");
        assert!(e(&quotes).contains("quotes"), "{}", e(&quotes));
        let stage = format!("{base}[[stage]]\nrun = \"train --name a\"\n");
        let record = "[[check.record]]\ncpu = \"x86_64\"\nmetrics = \"m.csv\"\n";
        let zero = format!("{stage}[check]\nepisodes = 0\n{record}");
        assert!(e(&zero).contains("check.episodes"), "{}", e(&zero));
        let none = format!("{stage}[check]\nepisodes = 3\nrecord = []\n");
        assert!(e(&none).contains("check.record"), "{}", e(&none));
        let ens = format!(
            "{base}[[stage]]\nrun = \"ensemble --name e --out e.json a.json\"\n[check]\nepisodes = 3\n{record}"
        );
        assert!(e(&ens).contains("`train` stage"), "{}", e(&ens));
        let long = format!("{stage}# {}\n", "x".repeat(MAX_TEXT));
        assert!(
            e(&long).starts_with("recipe: is 1048") && e(&long).contains("1048576 a recipe"),
            "{}",
            e(&long)
        );
    }
}
