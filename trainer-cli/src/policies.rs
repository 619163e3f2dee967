//! Turning a policy name into a policy.

use uav_core::policy::{Baseline, Policy};

use crate::cli::PolicyName;

/// A fresh policy for one episode (policies hold per-episode state).
pub fn build(name: PolicyName) -> Box<dyn Policy + Send> {
    match name {
        PolicyName::Straight => Baseline::Straight.build(),
        PolicyName::Waypoints => Baseline::Waypoints.build(),
    }
}
