//! The typical UAV's action set: the permissible (speed, rotation) pairs sampled from the
//! kinematic limits (paper III-B "Action", Algorithm 1 line 4). An action is an index.

use serde::{Deserialize, Serialize};

use crate::clip::Num;
use crate::config::MotionConfig;
use crate::geometry::{Vec2, unit};

/// Index into an [`ActionSet`].
pub type ActionIndex = usize;

/// One permissible velocity change.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// Speed v_s for the coming step.
    pub speed: f64,
    /// Rotation φ_r added to the heading, in radians.
    pub rotation: f64,
}

impl Action {
    /// The velocity of a straight step taken with this action from `heading` (before the
    /// new heading is wrapped): what the shield, the planner's zone test and the `flagged` /
    /// `guarded` observations extrapolate.
    pub fn velocity(&self, heading: f64) -> Vec2 {
        self.speed * unit(heading + self.rotation)
    }
}

/// The most actions an action set may have (the paper's has 35; a network's output layer is one
/// unit per action).
pub const MAX_ACTIONS: usize = 1024;

/// Why a motion config cannot produce a valid action set.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ActionSetError {
    /// No speeds or no rotations.
    #[error("motion: the action set is empty (speeds: {speeds}, rotations: {rotations})")]
    Empty {
        /// Number of speeds.
        speeds: usize,
        /// Number of rotations.
        rotations: usize,
    },
    /// More speeds × rotations than [`MAX_ACTIONS`] (refused before allocating them).
    #[error(
        "motion: {speeds} speeds × {rotations} rotations is more than the {} actions a set may have",
        MAX_ACTIONS
    )]
    TooMany {
        /// Number of speeds.
        speeds: usize,
        /// Number of rotations.
        rotations: usize,
    },
    /// A speed outside [0, v_max].
    #[error(
        "motion.speeds[{index}]: {} is outside [0, max_speed = {}]",
        Num(*value),
        Num(*max)
    )]
    Speed {
        /// Position in the list.
        index: usize,
        /// The speed.
        value: f64,
        /// v_max.
        max: f64,
    },
    /// A rotation beyond the rotation limit.
    #[error(
        "motion.rotations[{index}]: |{}| exceeds max_rotation = {}",
        Num(*value),
        Num(*max)
    )]
    Rotation {
        /// Position in the list.
        index: usize,
        /// The rotation.
        value: f64,
        /// T_r·Δt.
        max: f64,
    },
}

/// The action set A: speeds × rotations, index = speed_index · |rotations| + rotation_index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionSet {
    actions: Vec<Action>,
    rotations: usize,
}

impl ActionSet {
    /// Builds the set from a motion config, rejecting any action that breaks the limits
    /// (`dt` is the decision period: the rotation limit is T_r·Δt).
    pub fn new(motion: &MotionConfig, dt: f64) -> Result<Self, ActionSetError> {
        if motion.speeds.is_empty() || motion.rotations.is_empty() {
            return Err(ActionSetError::Empty {
                speeds: motion.speeds.len(),
                rotations: motion.rotations.len(),
            });
        }
        if motion.speeds.len().saturating_mul(motion.rotations.len()) > MAX_ACTIONS {
            return Err(ActionSetError::TooMany {
                speeds: motion.speeds.len(),
                rotations: motion.rotations.len(),
            });
        }
        let max_rot = motion.max_rotation * dt;
        for (index, &value) in motion.speeds.iter().enumerate() {
            if !(0.0..=motion.max_speed).contains(&value) {
                return Err(ActionSetError::Speed {
                    index,
                    value,
                    max: motion.max_speed,
                });
            }
        }
        for (index, &value) in motion.rotations.iter().enumerate() {
            // A little slack for π/3 computed two ways.
            if !value.is_finite() || value.abs() > max_rot * (1.0 + 1e-12) {
                return Err(ActionSetError::Rotation {
                    index,
                    value,
                    max: max_rot,
                });
            }
        }
        let actions = motion
            .speeds
            .iter()
            .flat_map(|&speed| {
                motion
                    .rotations
                    .iter()
                    .map(move |&rotation| Action { speed, rotation })
            })
            .collect();
        Ok(Self {
            actions,
            rotations: motion.rotations.len(),
        })
    }

    /// Number of actions |A|.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether the set is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// Action `index`, or `None` when out of range.
    pub fn get(&self, index: ActionIndex) -> Option<Action> {
        self.actions.get(index).copied()
    }

    /// All actions in index order.
    pub fn actions(&self) -> &[Action] {
        &self.actions
    }

    /// The index of the action with the given speed and rotation indices.
    pub fn index_of(&self, speed_index: usize, rotation_index: usize) -> ActionIndex {
        speed_index * self.rotations + rotation_index
    }
}

impl Default for ActionSet {
    fn default() -> Self {
        Self::new(&MotionConfig::default(), 1.0).expect("the default action set is valid")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_set_of_a_million_actions_is_refused_before_it_is_built() {
        let motion = MotionConfig {
            speeds: vec![1.0; 1000],
            rotations: vec![0.0; 1000],
            ..MotionConfig::default()
        };
        let e = ActionSet::new(&motion, 1.0).unwrap_err();
        assert!(
            matches!(
                e,
                ActionSetError::TooMany {
                    speeds: 1000,
                    rotations: 1000
                }
            ),
            "{e:?}"
        );
        assert!(
            e.to_string()
                .starts_with("motion: 1000 speeds × 1000 rotations"),
            "{e}"
        );
    }

    #[test]
    fn default_set_has_35_actions_in_speed_major_order() {
        let set = ActionSet::default();
        assert_eq!(set.len(), 35);
        assert_eq!(
            set.get(0),
            Some(Action {
                speed: 0.0,
                rotation: -PI / 3.0
            })
        );
        assert_eq!(
            set.get(34),
            Some(Action {
                speed: 5.0,
                rotation: PI / 3.0
            })
        );
        assert_eq!(
            set.get(set.index_of(4, 3)),
            Some(Action {
                speed: 5.0,
                rotation: 0.0
            })
        );
        assert_eq!(set.get(35), None);
    }

    #[test]
    fn limits_are_enforced() {
        let fast = MotionConfig {
            speeds: vec![0.0, 6.0],
            ..MotionConfig::default()
        };
        assert_eq!(
            ActionSet::new(&fast, 1.0),
            Err(ActionSetError::Speed {
                index: 1,
                value: 6.0,
                max: 5.0
            })
        );
        let sharp = MotionConfig {
            rotations: vec![0.0, 1.2],
            ..MotionConfig::default()
        };
        assert!(matches!(
            ActionSet::new(&sharp, 1.0),
            Err(ActionSetError::Rotation { index: 1, .. })
        ));
        // With Δt = 0.5 the default rotations of ±π/3 break T_r·Δt = π/6.
        assert!(ActionSet::new(&MotionConfig::default(), 0.5).is_err());
        let empty = MotionConfig {
            speeds: vec![],
            ..MotionConfig::default()
        };
        assert!(matches!(
            ActionSet::new(&empty, 1.0),
            Err(ActionSetError::Empty { .. })
        ));
    }
}
