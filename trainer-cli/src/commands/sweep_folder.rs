//! A planned sweep's folder: `tasks.json` (the sweep, its tasks, the project folder and the
//! trainer), `done/NAME.json` (a finished task's network) and `status/NAME`; shared by
//! `commands::sweep` (plan, run) and `commands::sweep_gather`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use crate::sweep::{Sweep, Task};

/// `tasks.json`: a planned sweep.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(super) struct Planned {
    /// The sweep file, parsed.
    pub(super) sweep: Sweep,
    /// The project folder the tasks run in (their relative paths start there).
    pub(super) root: PathBuf,
    /// The trainer that planned the sweep (the array script runs it).
    pub(super) bin: PathBuf,
    /// The tasks.
    pub(super) tasks: Vec<Task>,
}

pub(super) fn absolute(p: &Path) -> Result<PathBuf> {
    std::path::absolute(p).with_context(|| format!("cannot resolve {}", p.display()))
}

pub(super) fn read_planned(dir: &Path) -> Result<Planned> {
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

pub(super) fn done_path(dir: &Path, t: &Task) -> PathBuf {
    dir.join("done").join(format!("{}.json", t.name))
}

pub(super) fn status_path(dir: &Path, t: &Task) -> PathBuf {
    dir.join("status").join(&t.name)
}
