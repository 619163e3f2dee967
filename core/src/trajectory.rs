//! The trajectory file of SPEC.md and episode rollouts; a team's ([`team`]) records every
//! member too.

use serde::{Deserialize, Serialize};

use crate::config::EnvConfig;
use crate::geometry::Vec2;
use crate::policy::Policy;
use crate::scenario::Scenario;
use crate::world::{World, WorldError};

mod team;

pub use team::{
    MemberOutcome, MemberRecord, evaluate_team, run_team_with, simulate_team, team_name,
};

/// A flown mission: the scenario, the policy's name, every step and the outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// The scenario flown.
    pub scenario: Scenario,
    /// The policy's name.
    pub policy: String,
    /// `steps[0]` is the state before the first action; each later record the state after a
    /// step.
    pub steps: Vec<StepRecord>,
    /// How it ended.
    pub outcome: Outcome,
    /// With a team (K > 1): how each member's flight ended, the typical UAV's first. Absent
    /// for one UAV.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub members: Vec<MemberOutcome>,
}

/// The state after one step (or the initial state).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRecord {
    /// Time in s.
    pub t: f64,
    /// The typical UAV's position.
    pub position: Vec2,
    /// Its heading in radians.
    pub heading: f64,
    /// Its velocity over the step.
    pub velocity: Vec2,
    /// The action taken (null for the initial state).
    pub action: Option<usize>,
    /// The node scheduled during the step (the one that delivered the most), if any.
    pub scheduled: Option<usize>,
    /// Mean delivered rate over the step.
    pub rate: f64,
    /// Data left at each node.
    pub remaining: Vec<f64>,
    /// The other UAVs.
    pub others: Vec<OtherRecord>,
    /// With more than one ORCA sub-step per Δt: the positions at each intermediate sub-step
    /// instant of this step (not its start or end), so that every sub-step's closest approach
    /// can be re-derived from the file. Absent otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sub: Vec<SubStepRecord>,
    /// With a team (K > 1): every member's record, the typical UAV's first (the fields above
    /// repeat it). Absent for one UAV.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub uavs: Vec<MemberRecord>,
}

/// The UAVs' positions at one intermediate ORCA sub-step instant of a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubStepRecord {
    /// Time in s.
    pub t: f64,
    /// The typical UAV's position.
    pub position: Vec2,
    /// The other UAVs' positions, in the order of `others`.
    pub others: Vec<Vec2>,
    /// With a team (K > 1): every member's position (a landed member's where it landed), the
    /// typical UAV's first. Absent for one UAV.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub uavs: Vec<Vec2>,
}

/// Another UAV in a step record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OtherRecord {
    /// Position.
    pub position: Vec2,
    /// Velocity.
    pub velocity: Vec2,
    /// Radius.
    pub radius: f64,
}

/// How an episode ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outcome {
    /// Arrived in time with no UAV collision and no zone entry (a team: every member).
    pub success: bool,
    /// Reached the destination (a team: every member landed).
    pub arrived: bool,
    /// Touched another UAV (a team: any member).
    pub collided_uav: bool,
    /// A team's members touched each other. Absent when false (always, for one UAV).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub collided_mate: bool,
    /// Entered a no-fly zone or left the area.
    pub collided_zone: bool,
    /// Ran out of time.
    pub timed_out: bool,
    /// Arrival time (a team's: the last landing), or the deadline.
    pub mission_time_s: f64,
    /// Data collected.
    pub collected: f64,
    /// Data there was to collect.
    pub total: f64,
}

impl Outcome {
    /// The outcome of `world` as it stands.
    pub fn of(world: &World) -> Self {
        let st = world.status();
        Self {
            success: st.success(),
            arrived: st.arrived,
            collided_uav: st.collided_uav,
            collided_mate: st.collided_mate,
            collided_zone: st.collided_zone,
            timed_out: st.timed_out,
            mission_time_s: st.mission_time_s.unwrap_or(world.time_s()),
            collected: world.collected(),
            total: world.total_data(),
        }
    }

    /// Collected / total (1 when there was nothing to collect).
    pub fn data_ratio(&self) -> f64 {
        if self.total > 0.0 {
            (self.collected / self.total).min(1.0)
        } else {
            1.0
        }
    }
}

impl StepRecord {
    /// The record of `world`'s current state.
    pub fn of(world: &World) -> Self {
        let last = world.last_team_step().first();
        let uav = &world.team()[0].uav;
        let team = world.team().len() > 1;
        Self {
            t: world.time_s(),
            position: uav.position,
            heading: uav.heading,
            velocity: uav.velocity,
            action: last.and_then(|s| s.action),
            scheduled: last.and_then(|s| s.scheduled),
            rate: last.map_or(0.0, |s| s.mean_rate),
            remaining: world.nodes().iter().map(|n| n.remaining).collect(),
            others: world
                .others()
                .iter()
                .map(|o| OtherRecord {
                    position: o.position,
                    velocity: o.velocity,
                    radius: o.radius,
                })
                .collect(),
            sub: if last.is_some() {
                world
                    .team_substeps()
                    .map(|(t, members, others)| SubStepRecord {
                        t,
                        position: members[0],
                        others: others.to_vec(),
                        uavs: if team { members.to_vec() } else { Vec::new() },
                    })
                    .collect()
            } else {
                Vec::new()
            },
            uavs: if team {
                MemberRecord::all_of(world)
            } else {
                Vec::new()
            },
        }
    }
}

/// Runs `policy` in `world` until the episode ends, calling `on_step` after every step.
pub fn run_with(
    world: &mut World,
    policy: &mut dyn Policy,
    mut on_step: impl FnMut(&World),
) -> Outcome {
    policy.reset(world);
    while !world.is_done() {
        let a = policy.act(world);
        world.step(a);
        on_step(world);
    }
    Outcome::of(world)
}

/// Flies `scenario` with `policy` and returns only the outcome.
pub fn evaluate(
    cfg: &EnvConfig,
    scenario: &Scenario,
    policy: &mut dyn Policy,
) -> Result<Outcome, WorldError> {
    let mut world = World::new(cfg, scenario)?;
    Ok(run_with(&mut world, policy, |_| {}))
}

/// Flies `scenario` with `policy` and records the whole trajectory.
pub fn simulate(
    cfg: &EnvConfig,
    scenario: &Scenario,
    policy: &mut dyn Policy,
) -> Result<Trajectory, WorldError> {
    let mut world = World::new(cfg, scenario)?;
    let mut steps = vec![StepRecord::of(&world)];
    let outcome = run_with(&mut world, policy, |w| steps.push(StepRecord::of(w)));
    Ok(Trajectory {
        scenario: scenario.clone(),
        policy: policy.name().to_string(),
        steps,
        outcome,
        members: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::GeneratorConfig;
    use crate::policy::Waypoints;

    #[test]
    fn trajectory_round_trips_and_matches_the_outcome() {
        let s =
            crate::scenario::generate(&GeneratorConfig::default(), &mut crate::rng::stream(1, 0))
                .unwrap();
        let cfg = EnvConfig::default();
        let traj = simulate(&cfg, &s, &mut Waypoints::default()).unwrap();
        assert_eq!(traj.policy, "waypoints");
        assert_eq!(traj.steps[0].t, 0.0);
        assert_eq!(traj.steps[0].action, None);
        assert_eq!(traj.steps[0].position, s.uav.start);
        assert!(traj.steps[1..].iter().all(|r| r.action.is_some()));
        let last = traj.steps.last().unwrap();
        let remaining: f64 = last.remaining.iter().sum();
        assert!((traj.outcome.total - traj.outcome.collected - remaining).abs() < 1e-9);
        let json = serde_json::to_string(&traj).unwrap();
        let back: Trajectory = serde_json::from_str(&json).unwrap();
        assert!(back == traj, "the trajectory changed in a JSON round trip");
        // Same outcome without recording.
        assert_eq!(
            evaluate(&cfg, &s, &mut Waypoints::default()).unwrap(),
            traj.outcome
        );
    }
}
