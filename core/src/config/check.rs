//! The checks an environment config passes before a world is built with it or a policy file
//! that carries it is loaded: every value a step divides by or loops over is usable, and every
//! count that sizes the observation or a sub-step loop is bounded (a hostile `--config` with
//! `sensing.max_nodes` of 2^64 - 1 is refused, not allocated).

use super::EnvConfig;
use crate::clip::Num;

/// The most range readings of the `mapped` layouts.
pub const MAX_RAYS: usize = 360;

/// The most IoT nodes a mission may have (a scenario's limit too, `scenario::limits::NODES`),
/// and so the most a state may keep.
pub const MAX_NODES: usize = 200;

/// The most other UAVs a mission may have (`scenario::limits::OTHERS`), and so the most
/// neighbours a state or ORCA may keep.
pub const MAX_OTHERS: usize = 500;

/// Why an environment config was refused: the field and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("config.{field}: {message}")]
pub struct ConfigError {
    /// The field, e.g. `sensing.max_nodes`.
    pub field: &'static str,
    /// Why.
    pub message: String,
}

impl EnvConfig {
    /// Checks the values that would make a step fail or an observation unbounded.
    pub fn check(&self) -> Result<(), ConfigError> {
        let cfg = self;
        let bad = |field, message: String| Err(ConfigError { field, message });
        if !(cfg.world.dt > 0.0 && cfg.world.dt.is_finite()) {
            return bad(
                "world.dt",
                format!("must be > 0, got {}", Num(cfg.world.dt)),
            );
        }
        if cfg.world.goal_tolerance.is_nan() || cfg.world.goal_tolerance < 0.0 {
            return bad(
                "world.goal_tolerance",
                format!("must be >= 0, got {}", Num(cfg.world.goal_tolerance)),
            );
        }
        if cfg.motion.max_speed.is_nan() || cfg.motion.max_speed <= 0.0 {
            return bad(
                "motion.max_speed",
                format!("must be > 0, got {}", Num(cfg.motion.max_speed)),
            );
        }
        if !(cfg.others.time_horizon > 0.0 && cfg.others.time_horizon_obst > 0.0) {
            return bad(
                "others.time_horizon",
                "time horizons must be > 0".to_string(),
            );
        }
        if cfg.others.orca_substeps == 0 || cfg.radio.substeps == 0 {
            return bad("substeps", "sub-step counts must be >= 1".to_string());
        }
        if cfg.others.orca_substeps > 1000 || cfg.radio.substeps > 1000 {
            return bad("substeps", "sub-step counts must be <= 1000".to_string());
        }
        let counts = [
            (
                "sensing.max_neighbors",
                cfg.sensing.max_neighbors,
                MAX_OTHERS,
            ),
            ("sensing.max_nodes", cfg.sensing.max_nodes, MAX_NODES),
            ("sensing.rays", cfg.sensing.rays, MAX_RAYS),
            ("others.max_neighbors", cfg.others.max_neighbors, MAX_OTHERS),
        ];
        for (field, n, most) in counts {
            if n > most {
                return bad(field, format!("must be <= {most}, got {n}"));
            }
        }
        Ok(())
    }
}
