//! A run's network as a policy file, and its greedy validation.

use anyhow::Result;
use uav_core::actions::ActionSet;
use uav_core::metrics::Tally;
use uav_core::qnet::{FORMAT, FORMAT_VERSION, PolicyFile, QNet, QPolicy, Standardizer};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::trajectory::evaluate;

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

/// Greedy validation of a policy on the run's own validation episodes.
pub(super) fn validate(cfg: &TrainConfig, file: &PolicyFile) -> Result<uav_core::metrics::Summary> {
    // A policy trained behind the shield is validated behind it.
    let mut policy: Box<dyn uav_core::policy::Policy> = match cfg.shield_mask {
        Some(shield) => Box::new(uav_core::shield::Shielded::new(
            QPolicy::from_file(file)?,
            shield,
        )),
        None => Box::new(QPolicy::from_file(file)?),
    };
    let mut tally = Tally::default();
    for i in 0..cfg.eval_episodes {
        let s = generate(&cfg.generator, &mut stream(VALIDATION_SEED, i))?;
        tally.add(&evaluate(&cfg.env.for_evaluation(), &s, &mut policy)?);
    }
    Ok(tally.summary())
}
