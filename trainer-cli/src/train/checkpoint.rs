//! Checkpoints: everything needed to continue a run exactly where it stopped.
//!
//! `runs/NAME/checkpoint/` holds the learner's network and Adam state (burnpack files), the
//! replay memory (`replay.bin`, the whole buffer), and the actor's state (`actor.json`: the
//! next episode, the number of updates, the minibatch generator's position, the networks the
//! actor holds and the updates in flight). Nothing is rebuilt on resume except the μ/σ cache,
//! which is recomputed (deterministically) if it was deleted. A checkpoint is written to
//! `checkpoint.new/` and swapped in by renames, so a crash never leaves a half-written one.

use std::fs;
use std::io::{BufReader, BufWriter};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Deserialize;

use super::replay::Replay;
pub use skyharvest_trainer::train::state::{ActorState, RngState, Version};

/// The paths of a run's files.
#[derive(Clone, Debug)]
pub struct RunDir {
    /// `runs/NAME`.
    pub root: PathBuf,
}

impl RunDir {
    /// The run `name` under `runs`.
    pub fn new(runs: &Path, name: &str) -> Self {
        Self {
            root: runs.join(name),
        }
    }
    /// `config.json`.
    pub fn config(&self) -> PathBuf {
        self.root.join("config.json")
    }
    /// `metrics.csv`.
    pub fn metrics(&self) -> PathBuf {
        self.root.join("metrics.csv")
    }
    /// `eval.csv`.
    pub fn eval(&self) -> PathBuf {
        self.root.join("eval.csv")
    }
    /// The latest exported policy.
    pub fn policy(&self) -> PathBuf {
        self.root.join("policy.json")
    }
    /// The best policy by validation.
    pub fn best_policy(&self) -> PathBuf {
        self.root.join("policy-best.json")
    }
    /// `networks/`: every validated network, one file per validation point.
    pub fn networks(&self) -> PathBuf {
        self.root.join("networks")
    }
    /// `networks/ep-NNNNNN.json`: the network validated after `episode` episodes.
    pub fn network_at(&self, episode: u64) -> PathBuf {
        self.networks().join(format!("ep-{episode:06}.json"))
    }
    /// The checkpoint folder.
    pub fn checkpoint(&self) -> PathBuf {
        self.root.join("checkpoint")
    }
    /// Whether a checkpoint exists (also a half-swapped one).
    pub fn has_checkpoint(&self) -> bool {
        self.checkpoint().join("actor.json").exists()
            || self.root.join("checkpoint.old").join("actor.json").exists()
    }
}

/// Writes the actor state and the replay into `dir` (the learner writes its files there too).
pub fn write_actor(dir: &Path, actor: &ActorState, replay: &Replay) -> Result<()> {
    fs::write(dir.join("actor.json"), serde_json::to_string(actor)?)
        .context("cannot write actor.json")?;
    let mut w = BufWriter::new(
        fs::File::create(dir.join("replay.bin")).context("cannot create replay.bin")?,
    );
    replay
        .write_to(&mut w)
        .context("cannot write the replay memory")?;
    std::io::Write::flush(&mut w)?;
    Ok(())
}

/// Swaps a fully written `checkpoint.new` in.
pub fn commit(run: &RunDir) -> Result<()> {
    let new = run.root.join("checkpoint.new");
    let old = run.root.join("checkpoint.old");
    let cur = run.checkpoint();
    if old.exists() {
        fs::remove_dir_all(&old)?;
    }
    if cur.exists() {
        fs::rename(&cur, &old)?;
    }
    fs::rename(&new, &cur)?;
    if old.exists() {
        fs::remove_dir_all(&old)?;
    }
    Ok(())
}

/// The folder to resume from: `checkpoint/`, or `checkpoint.old/` after a crash mid-swap.
pub fn resume_dir(run: &RunDir) -> Result<PathBuf> {
    let cur = run.checkpoint();
    if cur.join("actor.json").exists() {
        return Ok(cur);
    }
    let old = run.root.join("checkpoint.old");
    if old.join("actor.json").exists() {
        return Ok(old);
    }
    anyhow::bail!("{} has no checkpoint to resume from", run.root.display())
}

/// Reads the actor state and the replay memory; a file that is missing, truncated or corrupt is
/// named in the refusal.
pub fn read_actor(dir: &Path) -> Result<(ActorState, Replay)> {
    let path = dir.join("actor.json");
    let text =
        fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let actor: ActorState = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{} is truncated or corrupt ({}): the checkpoint cannot be resumed",
            path.display(),
            uav_core::clip::clip(&e.to_string())
        )
    })?;
    let path = dir.join("replay.bin");
    let mut r = BufReader::new(
        fs::File::open(&path).with_context(|| format!("cannot open {}", path.display()))?,
    );
    let replay = Replay::read_from(&mut r).map_err(|e| {
        anyhow::anyhow!(
            "{} is truncated or corrupt ({e}): the checkpoint cannot be resumed",
            path.display()
        )
    })?;
    Ok((actor, replay))
}

/// The episodes the checkpoint in `dir` was written after, if it holds one that reads.
pub fn episodes_of(dir: &Path) -> Option<u64> {
    #[derive(Deserialize)]
    struct Head {
        next_episode: u64,
    }
    let text = fs::read_to_string(dir.join("actor.json")).ok()?;
    serde_json::from_str::<Head>(&text)
        .ok()
        .map(|h| h.next_episode)
}

/// Writes `text` to `path` through a temporary file beside it and a rename, so that a failed
/// write (a full disk) leaves the previous file whole; the temporary file is removed then.
pub fn write_atomically(path: &Path, text: &str) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let written = fs::write(&tmp, text).and_then(|()| fs::rename(&tmp, path));
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("cannot write {}", path.display()));
    }
    Ok(())
}
