//! Sweeps: many runs as one file (`sweeps/*.toml`), planned into tasks that run one by one
//! under Slurm (an array job, one task per run) or all on one machine.
//!
//! A sweep names its stages once, with placeholders, and the values to vary: every
//! combination of the `[[vary]]` lists is one task (less those `exclude` names), whose stages
//! are a recipe's (`train`, `ensemble` or `distil` command lines, run and resumed as
//! `trainer-cli recipe` runs them) or a recipe file's. A value may be a table that binds several
//! placeholders at once (`{ seed = 1, suffix = "" }`); a task may name where the project keeps
//! its network once made (`kept`), which `gather --kept` evaluates for a task not run.
//! `sweep plan` writes the tasks (`tasks.json`) and the array script; `sweep run --task I` runs
//! one, checkpointing on SIGTERM so that a requeued task resumes to the same weights; `sweep
//! gather` flies every task's network on the same missions and writes the table. This module
//! reads sweep files and expands them; `commands::sweep` runs them.

pub mod slurm;
pub mod stats;

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail, ensure};
use serde::{Deserialize, Serialize};

use crate::recipe::{Recipe, Stage};

/// The longest sweep file in bytes; a longer one is refused before it is parsed.
pub const MAX_TEXT: usize = 1 << 20;

/// The most tasks a sweep may have (Slurm's default MaxArraySize is 1001).
pub const MAX_TASKS: usize = 1000;

/// A sweep file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// The sweep's name (the Slurm job's name).
    pub name: String,
    /// One sentence: what the sweep answers.
    #[serde(default)]
    pub about: String,
    /// The values to vary, in order: the tasks are every combination, the first list varying
    /// slowest.
    #[serde(rename = "vary")]
    pub vary: Vec<Vary>,
    /// Combinations left out: a task whose values match every key of one entry is not planned
    /// (e.g. `{ algo = "dqn", seed = 10 }`). None by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub exclude: Vec<BTreeMap<String, toml::Value>>,
    /// Each task's stages and network.
    pub task: TaskTemplate,
    /// What each Slurm task asks for.
    #[serde(default)]
    pub slurm: SlurmConfig,
    /// How `sweep gather` evaluates and tabulates.
    pub gather: GatherConfig,
}

/// One varied value: its name (`{name}` in the templates) and its values.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// The placeholder's name (letters, digits, `_`).
    pub name: String,
    /// Its values: strings or integers, or tables (each with the key `name` and the same other
    /// keys, every one a placeholder of its own bound with it).
    pub values: Vec<toml::Value>,
}

/// A task's templates: `{runs}` is the sweep's runs folder, `{task}` the task's name, `{NAME}`
/// each varied value.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TaskTemplate {
    /// The task's name (a plain folder name once expanded, unique in the sweep).
    pub name: String,
    /// Its stages: `trainer-cli` command lines, as a recipe's. Either these or `recipe`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<String>,
    /// A recipe file (e.g. `recipes/{policy}.toml`, from the project folder) whose stages the
    /// task runs, in a runs folder of its own (`{runs}/{task}`), and whose `ship` is the task's
    /// network. Either this or `stages`; none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recipe: Option<String>,
    /// The network the task makes, which `gather` evaluates (e.g. `{runs}/{task}/policy-best.json`).
    /// With `recipe`, the recipe's `ship` unless given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<String>,
    /// Where the project keeps the task's network once made (paths from the project folder,
    /// the first that exists wins; no `{runs}`): `sweep gather --kept` evaluates it for a task
    /// that this sweep has not run. None by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub kept: Vec<String>,
}

/// What each task of the array job asks Slurm for.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlurmConfig {
    /// CPUs per task (`--cpus-per-task`). Default 2: a training run's actor and learner.
    #[serde(default = "default_cpus")]
    pub cpus: u32,
    /// Time limit per task (`--time`, e.g. `02:00:00`). Default `04:00:00`.
    #[serde(default = "default_time")]
    pub time: String,
    /// Memory per task (`--mem`, e.g. `8G`). Default `8G`.
    #[serde(default = "default_mem")]
    pub mem: String,
    /// Partition (`--partition`); none by default (the cluster's default partition).
    #[serde(default)]
    pub partition: Option<String>,
    /// Account (`--account`); none by default.
    #[serde(default)]
    pub account: Option<String>,
    /// Most tasks running at once (`--array=0-N%K`); none by default (no limit).
    #[serde(default)]
    pub max_running: Option<u32>,
    /// More `#SBATCH` options, each as written after `#SBATCH ` (e.g. `--qos=normal`). None by
    /// default.
    #[serde(default)]
    pub extra: Vec<String>,
}

fn default_cpus() -> u32 {
    2
}

fn default_time() -> String {
    "04:00:00".into()
}

fn default_mem() -> String {
    "8G".into()
}

impl Default for SlurmConfig {
    fn default() -> Self {
        Self {
            cpus: default_cpus(),
            time: default_time(),
            mem: default_mem(),
            partition: None,
            account: None,
            max_running: None,
            extra: Vec::new(),
        }
    }
}

/// How `sweep gather` evaluates the tasks' networks and tabulates them.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GatherConfig {
    /// `trainer-cli eval`'s options for every network (e.g. `--random 5000 --seed 2`): the
    /// same missions for all.
    pub eval: String,
    /// The varied value whose values are the table's rows (mean and range over the others).
    pub group: String,
    /// The varied value that pairs two groups' tasks (e.g. `seed`: the same seed's runs).
    #[serde(default)]
    pub pair: Option<String>,
    /// Pairs of `group` values whose SR is compared, paired by `pair`: the mean difference with
    /// a 95 % t interval over the pairs.
    #[serde(default)]
    pub compare: Vec<[String; 2]>,
    /// The paper's SR (%) per `group` value, printed beside ours. None by default.
    #[serde(default)]
    pub paper: BTreeMap<String, f64>,
}

/// One task of a planned sweep.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Its index (Slurm's array index).
    pub index: usize,
    /// Its name.
    pub name: String,
    /// Its varied values (and the placeholders that tables bind with them).
    pub vars: BTreeMap<String, String>,
    /// Its stages, `{runs}` left for its runs folder.
    pub stages: Vec<String>,
    /// Its network, `{runs}` left for its runs folder.
    pub network: String,
    /// Its runs folder is `runs/NAME` in the sweep's folder (a recipe's task), not `runs`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub own_runs: bool,
    /// Where the project keeps its network (the first that exists wins).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub kept: Vec<String>,
}

impl Task {
    /// The task's runs folder, given the sweep's (`DIR/runs`).
    pub fn runs_folder(&self, sweep_runs: &Path) -> std::path::PathBuf {
        if self.own_runs {
            sweep_runs.join(&self.name)
        } else {
            sweep_runs.to_path_buf()
        }
    }

    /// The first of its kept networks that exists, from the project folder `root`.
    pub fn kept_network(&self, root: &Path) -> Option<std::path::PathBuf> {
        self.kept.iter().map(|k| root.join(k)).find(|p| p.is_file())
    }

    /// The task as a recipe (its stages; it ships its network), for `commands::recipe`.
    pub fn recipe(&self) -> Recipe {
        Recipe {
            policy: self.name.clone(),
            about: format!("sweep task {}", self.index),
            stages: self
                .stages
                .iter()
                .map(|run| Stage {
                    about: String::new(),
                    run: run.clone(),
                })
                .collect(),
            ship: self.network.clone(),
            selected: format!("sweep task {} ({})", self.index, self.name),
            check: None,
        }
    }
}

impl Sweep {
    /// Reads a sweep file and checks it (every task's stages parse).
    pub fn read(path: &Path) -> Result<(Self, String)> {
        let text = crate::io::read_text(path, MAX_TEXT, "sweep file")?;
        let sweep = Self::parse(&text)
            .with_context(|| format!("{} is not a usable sweep", path.display()))?;
        Ok((sweep, text))
    }

    /// Parses a sweep's text, expands its tasks and checks them; the refusal names the field
    /// and is clipped ([`uav_core::clip`]).
    pub fn parse(text: &str) -> Result<Self> {
        Self::parse_unclipped(text)
            .map_err(|e| anyhow::anyhow!(uav_core::clip::clip(&format!("{e:#}"))))
    }

    fn parse_unclipped(text: &str) -> Result<Self> {
        let sweep: Sweep = crate::recipe::parse_toml(text, "sweep", MAX_TEXT)?;
        ensure!(
            is_plain(&sweep.name),
            "name: must be a plain name (letters, digits, `-`, `_`, `.`), got `{}`",
            sweep.name
        );
        ensure!(
            !sweep.vary.is_empty(),
            "vary: a sweep needs at least one varied value"
        );
        ensure!(
            sweep.task.stages.is_empty() != sweep.task.recipe.is_none(),
            "task: give either `stages` or `recipe`"
        );
        ensure!(
            sweep.task.network.is_some() || sweep.task.recipe.is_some(),
            "task.network: needed with `stages` (the network a task makes)"
        );
        let mut bound: Vec<String> = Vec::new();
        for (i, v) in sweep.vary.iter().enumerate() {
            ensure!(
                is_placeholder(&v.name),
                "vary[{i}].name: letters, digits and `_` only, got `{}`",
                v.name
            );
            ensure!(
                !v.values.is_empty(),
                "vary[{i}].values: needs at least one value"
            );
            let bindings = v
                .values
                .iter()
                .enumerate()
                .map(|(j, x)| binding(&v.name, x).with_context(|| format!("vary[{i}].values[{j}]")))
                .collect::<Result<Vec<_>>>()?;
            let keys: Vec<&String> = bindings[0].keys().collect();
            for key in &keys {
                ensure!(
                    is_placeholder(key),
                    "vary[{i}].values[0]: `{key}`: letters, digits and `_` only"
                );
                ensure!(
                    !["runs", "task"].contains(&key.as_str()),
                    "vary[{i}]: `{key}` is taken ({{runs}} and {{task}} are the sweep's own)"
                );
                ensure!(!bound.contains(key), "vary[{i}]: `{key}` is varied twice");
            }
            for (j, b) in bindings.iter().enumerate().skip(1) {
                ensure!(
                    b.keys().eq(keys.iter().copied()),
                    "vary[{i}].values[{j}]: binds {}, but values[0] binds {}",
                    b.keys().map(String::as_str).collect::<Vec<_>>().join(", "),
                    keys.iter()
                        .map(|k| k.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            bound.extend(keys.into_iter().cloned());
        }
        for (i, x) in sweep.exclude.iter().enumerate() {
            ensure!(
                !x.is_empty(),
                "exclude[{i}]: an empty entry would exclude every task"
            );
            for (k, v) in x {
                ensure!(
                    bound.contains(k),
                    "exclude[{i}]: `{k}` is not a varied value (the varied values: {})",
                    bound.join(", ")
                );
                value_text(v).with_context(|| format!("exclude[{i}].{k}"))?;
            }
        }
        let g = &sweep.gather;
        let varied = |n: &str| sweep.vary.iter().any(|v| v.name == n);
        ensure!(
            varied(&g.group),
            "gather.group: `{}` is not a varied value",
            g.group
        );
        if let Some(p) = &g.pair {
            ensure!(varied(p), "gather.pair: `{p}` is not a varied value");
            ensure!(*p != g.group, "gather.pair: must differ from gather.group");
        }
        ensure!(
            g.compare.is_empty() || g.pair.is_some(),
            "gather.compare: needs gather.pair (what pairs two groups' tasks)"
        );
        let groups = sweep.values_of(&g.group)?;
        for (i, pair) in g.compare.iter().enumerate() {
            for x in pair {
                ensure!(
                    groups.contains(x),
                    "gather.compare[{i}]: `{x}` is not a value of `{}`",
                    g.group
                );
            }
        }
        for k in g.paper.keys() {
            ensure!(
                groups.contains(k),
                "gather.paper: `{k}` is not a value of `{}`",
                g.group
            );
        }
        let (tasks, unmatched) = sweep.expand_tasks()?;
        if let Some(i) = unmatched {
            bail!("exclude[{i}]: matches no combination of the varied values (a typo?)");
        }
        for t in &tasks {
            let recipe = t.recipe();
            for i in 0..recipe.stages.len() {
                recipe
                    .step(i, Path::new("runs"))
                    .with_context(|| format!("task {} ({})", t.index, t.name))?;
            }
        }
        Ok(sweep)
    }

    /// The values of a varied value, as text.
    pub fn values_of(&self, name: &str) -> Result<Vec<String>> {
        let v = self
            .vary
            .iter()
            .find(|v| v.name == name)
            .with_context(|| format!("`{name}` is not a varied value"))?;
        v.values
            .iter()
            .map(|x| Ok(binding(name, x)?.remove(name).unwrap_or_default()))
            .collect()
    }

    /// Every task: one per combination of the varied values, the first varying slowest, less
    /// the excluded ones.
    pub fn tasks(&self) -> Result<Vec<Task>> {
        Ok(self.expand_tasks()?.0)
    }

    /// The tasks, and the first `exclude` entry that matched no combination (if any).
    fn expand_tasks(&self) -> Result<(Vec<Task>, Option<usize>)> {
        let total = self
            .vary
            .iter()
            .try_fold(1usize, |n, v| n.checked_mul(v.values.len()))
            .filter(|&n| n <= MAX_TASKS)
            .with_context(|| format!("vary: more than {MAX_TASKS} combinations"))?;
        let exclude: Vec<BTreeMap<&str, String>> = self
            .exclude
            .iter()
            .map(|x| {
                x.iter()
                    .map(|(k, v)| Ok((k.as_str(), value_text(v)?)))
                    .collect::<Result<_>>()
            })
            .collect::<Result<_>>()?;
        let mut matched = vec![false; exclude.len()];
        let mut tasks: Vec<Task> = Vec::with_capacity(total);
        for combination in 0..total {
            let mut vars = BTreeMap::new();
            let mut rest = combination;
            for v in self.vary.iter().rev() {
                vars.extend(binding(&v.name, &v.values[rest % v.values.len()])?);
                rest /= v.values.len();
            }
            let mut excluded = false;
            for (i, x) in exclude.iter().enumerate() {
                if x.iter().all(|(k, v)| vars.get(*k) == Some(v)) {
                    matched[i] = true;
                    excluded = true;
                }
            }
            if excluded {
                continue;
            }
            let index = tasks.len();
            let name = expand(&self.task.name, &vars, None).context("task.name")?;
            ensure!(
                is_plain(&name),
                "task.name: `{name}` (task {index}) is not a plain folder name"
            );
            ensure!(
                tasks.iter().all(|t| t.name != name),
                "task.name: `{name}` names two tasks (add a varied value to the name)"
            );
            let fill = |field: &str, template: &str| {
                expand(template, &vars, Some(&name)).with_context(|| field.to_string())
            };
            let (stages, ship) = match &self.task.recipe {
                None => (
                    self.task
                        .stages
                        .iter()
                        .enumerate()
                        .map(|(i, s)| fill(&format!("task.stages[{i}]"), s))
                        .collect::<Result<Vec<_>>>()?,
                    None,
                ),
                Some(template) => {
                    let path = fill("task.recipe", template)?;
                    let recipe = Recipe::read(Path::new(&path))
                        .with_context(|| format!("task.recipe (task {index}, {name})"))?;
                    (
                        recipe.stages.into_iter().map(|s| s.run).collect(),
                        Some(recipe.ship),
                    )
                }
            };
            let network = match (&self.task.network, ship) {
                (Some(n), _) => fill("task.network", n)?,
                (None, Some(ship)) => ship,
                (None, None) => bail!("task.network: needed with `stages`"),
            };
            let kept = self
                .task
                .kept
                .iter()
                .enumerate()
                .map(|(i, k)| {
                    let path = fill(&format!("task.kept[{i}]"), k)?;
                    ensure!(
                        !path.contains("{runs}"),
                        "task.kept[{i}]: a kept network lies in the project, not in {{runs}}"
                    );
                    Ok(path)
                })
                .collect::<Result<Vec<_>>>()?;
            tasks.push(Task {
                index,
                name,
                vars,
                stages,
                network,
                own_runs: self.task.recipe.is_some(),
                kept,
            });
        }
        ensure!(!tasks.is_empty(), "exclude: leaves no task");
        Ok((tasks, matched.iter().position(|m| !m)))
    }
}

/// A placeholder's name: letters, digits and `_`.
fn is_placeholder(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// What a value of the varied value `name` binds: `name` to it, or, for a table, each key to
/// its value (the table must give `name`).
fn binding(name: &str, value: &toml::Value) -> Result<BTreeMap<String, String>> {
    match value {
        toml::Value::Table(t) => {
            ensure!(
                t.contains_key(name),
                "a table must give `{name}` (the varied value's own)"
            );
            t.iter()
                .map(|(k, v)| Ok((k.clone(), value_text(v).with_context(|| format!("`{k}`"))?)))
                .collect()
        }
        other => Ok(BTreeMap::from([(name.to_string(), value_text(other)?)])),
    }
}

/// A value of a varied list as text: a string or an integer.
fn value_text(v: &toml::Value) -> Result<String> {
    match v {
        toml::Value::String(s) => Ok(s.clone()),
        toml::Value::Integer(i) => Ok(i.to_string()),
        other => bail!("a string or an integer, got {}", other.type_str()),
    }
}

/// A plain folder name: letters, digits, `-`, `_`, `.`, not `.` or `..`.
fn is_plain(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// `template` with `{NAME}` replaced by the varied values, `{task}` by `task` (where given)
/// and `{runs}` kept for the runs folder; any other `{...}` is refused by name.
fn expand(template: &str, vars: &BTreeMap<String, String>, task: Option<&str>) -> Result<String> {
    let mut out = String::with_capacity(template.len());
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        let close = after
            .find('}')
            .with_context(|| format!("an unclosed `{{` in `{template}`"))?;
        let key = &after[..close];
        match (key, task) {
            ("runs", _) => out.push_str("{runs}"),
            ("task", Some(t)) => out.push_str(t),
            ("task", None) => bail!("{{task}} cannot be used in the task's own name"),
            _ => match vars.get(key) {
                Some(v) => out.push_str(v),
                None => bail!(
                    "`{{{key}}}` is not a placeholder (the varied values: {}; and {{runs}}, {{task}})",
                    vars.keys()
                        .map(String::as_str)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            },
        }
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests;
