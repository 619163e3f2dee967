//! A run's network as a policy file, and its greedy validation.

use std::sync::Arc;

use anyhow::Result;
use uav_core::actions::ActionSet;
use uav_core::lockstep::Lockstep;
use uav_core::metrics::Tally;
use uav_core::policy::choice::PolicyChoice;
use uav_core::qnet::{FORMAT, FORMAT_VERSION, PolicyFile, QNet, Standardizer};
use uav_core::rng::stream;
use uav_core::scenario::generate;

use crate::evaluate::LOCKSTEP;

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

/// Greedy validation of a policy on the run's own validation episodes, flown in lockstep
/// ([`LOCKSTEP`] at a time; the outcomes of episodes flown alone).
pub fn validate(cfg: &TrainConfig, file: &PolicyFile) -> Result<uav_core::metrics::Summary> {
    // A policy trained behind the shield is validated behind it.
    let mut choice = PolicyChoice::learned(cfg.name.clone(), Arc::new(file.clone()))?;
    if let Some(shield) = cfg.shield_mask {
        choice = choice.shielded(shield)?;
    }
    let env = cfg.env.for_evaluation();
    let mut lockstep = Lockstep::new();
    let mut tally = Tally::default();
    let episodes: Vec<u64> = (0..cfg.eval_episodes).collect();
    for chunk in episodes.chunks(LOCKSTEP as usize) {
        let scenarios = chunk
            .iter()
            .map(|&i| generate(&cfg.generator, &mut stream(VALIDATION_SEED, i)))
            .collect::<Result<Vec<_>, _>>()?;
        let mut policies: Vec<_> = chunk.iter().map(|_| choice.build()).collect();
        for o in lockstep.evaluate(&env, &scenarios, &mut policies) {
            tally.add(&o?);
        }
    }
    Ok(tally.summary())
}
