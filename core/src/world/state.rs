//! What the world holds and reports: the UAVs, the nodes, the outcome flags, one step's
//! outcome, and why a world could not be built.

use crate::actions::{ActionIndex, ActionSetError};
use crate::geometry::Vec2;
use crate::reward::RewardTerms;
use crate::scenario::ScenarioError;

/// The typical UAV.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uav {
    /// Position p_t.
    pub position: Vec2,
    /// Heading φ_t in radians.
    pub heading: f64,
    /// Velocity over the last step.
    pub velocity: Vec2,
    /// Radius r.
    pub radius: f64,
    /// Destination p^D.
    pub destination: Vec2,
    /// Maximum speed v_max.
    pub max_speed: f64,
}

/// A member of the harvesting team: its UAV, its outcome flags and the data it collected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Member {
    /// The UAV.
    pub uav: Uav,
    /// Its own outcome flags (`arrived`: it has landed and left the airspace).
    pub status: Status,
    /// The data it collected.
    pub collected: f64,
}

/// Another UAV, moving by ORCA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OtherUav {
    /// Position.
    pub position: Vec2,
    /// Velocity over the last step.
    pub velocity: Vec2,
    /// Radius r_j.
    pub radius: f64,
    /// Preferred speed.
    pub preferred_speed: f64,
    /// Current destination.
    pub destination: Vec2,
}

/// An IoT node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// Ground position.
    pub position: Vec2,
    /// Data at the start, D^L_0.
    pub initial: f64,
    /// Data still to upload, D^L_t.
    pub remaining: f64,
}

impl Node {
    /// Whether the node still has data (active mode).
    pub fn is_active(&self) -> bool {
        self.remaining > 0.0
    }
}

/// The episode's outcome flags so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Status {
    /// Reached the destination.
    pub arrived: bool,
    /// Touched another UAV at least once.
    pub collided_uav: bool,
    /// Touched a team mate at least once (never with one harvesting UAV).
    pub collided_mate: bool,
    /// Ended a step inside a no-fly zone or outside the area at least once.
    pub collided_zone: bool,
    /// Reached the deadline without arriving.
    pub timed_out: bool,
    /// The episode is over.
    pub done: bool,
    /// Arrival time (fractional), or the deadline, or the time of a terminal event.
    pub mission_time_s: Option<f64>,
}

impl Status {
    /// Success: arrived within the deadline with no UAV collision (with another UAV or a
    /// team mate) and no zone entry.
    pub fn success(&self) -> bool {
        self.arrived && !self.collided_uav && !self.collided_mate && !self.collided_zone
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// The reward R_t.
    pub reward: f64,
    /// The reward's terms.
    pub terms: RewardTerms,
    /// The episode is over after this step.
    pub done: bool,
    /// Over by a terminal event (arrival, or a terminal collision / zone entry): no bootstrap.
    pub terminal: bool,
    /// Over by the deadline only (a truncation for a learner that does not see time).
    pub truncated: bool,
    /// Arrived during this step.
    pub arrived: bool,
    /// Touched another UAV during this step.
    pub collided_uav: bool,
    /// Touched a team mate during this step.
    pub collided_mate: bool,
    /// Ended this step inside a no-fly zone or outside the area.
    pub entered_zone: bool,
    /// Data collected during this step.
    pub collected: f64,
    /// The node that delivered the most data during this step.
    pub scheduled: Option<usize>,
    /// Mean delivered rate over the step (collected / Δt).
    pub mean_rate: f64,
    /// Smallest clearance d_tmin − r − r_j to any other UAV during the step (∞ when alone).
    pub min_clearance: f64,
    /// The action taken.
    pub action: Option<ActionIndex>,
}

/// Why a world could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The action set breaks the kinematic limits.
    #[error(transparent)]
    Actions(#[from] ActionSetError),
    /// A config value is unusable.
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    /// A team's scenario (`uavs`) given to a front end that flies one UAV.
    #[error(
        "uavs: a team of {0} harvesting UAVs cannot be flown here: this flies one UAV (give `uav`)"
    )]
    Team(usize),
}
