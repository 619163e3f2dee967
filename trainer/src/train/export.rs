//! A run's network as a policy file, and its greedy validation.

use std::sync::Arc;

use anyhow::Result;
use uav_core::actions::ActionSet;
use uav_core::policy::choice::PolicyChoice;
use uav_core::qnet::{FORMAT, FORMAT_VERSION, PolicyFile, QNet, Standardizer};

use crate::evaluate::{ChunkedRun, Source};

use super::config::TrainConfig;

/// Validation episodes use a fixed seed of their own, never the test seed (2).
pub const VALIDATION_SEED: u64 = 0x5eed_0a11d;

/// A policy file of `net` for `cfg`.
pub fn export(
    cfg: &TrainConfig,
    std_: &Standardizer,
    net: &QNet,
    meta: std::collections::BTreeMap<String, String>,
) -> PolicyFile {
    let actions = ActionSet::new(&cfg.env.motion, cfg.env.world.dt).expect("validated");
    PolicyFile {
        format: FORMAT.into(),
        version: FORMAT_VERSION,
        name: cfg.name.clone(),
        algo: cfg.algo,
        setting: cfg.setting,
        seed: cfg.seed,
        env: cfg.env.clone(),
        trained_zones: cfg.generator.no_fly_zones.clone(),
        actions: actions.actions().to_vec(),
        standardizer: std_.clone(),
        layers: net.to_layer_files(),
        meta,
    }
}

/// The policy a run's validation flies: `file`, behind the shield when the run trained behind
/// it.
pub fn validation_choice(cfg: &TrainConfig, file: &PolicyFile) -> Result<PolicyChoice> {
    let choice = PolicyChoice::learned(cfg.name.clone(), Arc::new(file.clone()))?;
    Ok(match cfg.shield_mask {
        Some(shield) => choice.shielded(shield)?,
        None => choice,
    })
}

/// A run's validation missions: `eval_episodes` of the validation seed.
pub fn validation_source(cfg: &TrainConfig) -> Source<'_> {
    Source::Random {
        generator: &cfg.generator,
        seed: VALIDATION_SEED,
        episodes: cfg.eval_episodes,
    }
}

/// Greedy validation of a policy on the run's own validation episodes, flown in lockstep
/// ([`crate::evaluate::LOCKSTEP`] at a time; the outcomes of episodes flown alone), a chunk
/// after another on the calling thread.
pub fn validate(cfg: &TrainConfig, file: &PolicyFile) -> Result<uav_core::metrics::Summary> {
    let source = validation_source(cfg);
    let mut run = ChunkedRun::new(validation_choice(cfg, file)?, &source);
    run.fly(&source, &cfg.env.for_evaluation(), u64::MAX)?;
    Ok(run.summary())
}
