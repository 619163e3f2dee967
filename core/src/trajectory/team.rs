//! A team's flights (SPEC.md, "Teams"): one policy per member, each deciding from its own view
//! ([`World::view_as`]), and what the trajectory file adds for a team: every member's record
//! per step and how each member's flight ended.

use serde::{Deserialize, Serialize};

use super::{Outcome, StepRecord, Trajectory};
use crate::config::EnvConfig;
use crate::geometry::Vec2;
use crate::policy::Policy;
use crate::radio::MAX_TEAM;
use crate::scenario::Scenario;
use crate::world::{World, WorldError};

/// One team member in a step record: the single-UAV fields, and whether it has landed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberRecord {
    /// Its position (where it landed, once it has).
    pub position: Vec2,
    /// Its heading in radians.
    pub heading: f64,
    /// Its velocity over the step (zero on the step it lands and after).
    pub velocity: Vec2,
    /// The action it took (null for the initial state and once it had landed).
    pub action: Option<usize>,
    /// The node that delivered the most to it during the step, if any.
    pub scheduled: Option<usize>,
    /// Its mean delivered rate over the step.
    pub rate: f64,
    /// It has landed (it left the airspace).
    pub landed: bool,
}

impl MemberRecord {
    /// Every member's record of `world`'s current state, the typical UAV's first.
    pub fn all_of(world: &World) -> Vec<Self> {
        let last = world.last_team_step();
        world
            .team()
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let out = last.get(i);
                Self {
                    position: m.uav.position,
                    heading: m.uav.heading,
                    velocity: m.uav.velocity,
                    action: out.and_then(|s| s.action),
                    scheduled: out.and_then(|s| s.scheduled),
                    rate: out.map_or(0.0, |s| s.mean_rate),
                    landed: m.status.arrived,
                }
            })
            .collect()
    }
}

/// How one member's flight ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberOutcome {
    /// It landed in time with no collision and no zone entry.
    pub success: bool,
    /// It landed.
    pub arrived: bool,
    /// It touched another UAV.
    pub collided_uav: bool,
    /// It touched a team mate.
    pub collided_mate: bool,
    /// It entered a no-fly zone or left the area.
    pub collided_zone: bool,
    /// Its landing time, or when the mission ended.
    pub mission_time_s: f64,
    /// The data it collected.
    pub collected: f64,
}

impl MemberOutcome {
    /// Every member's outcome in `world` as it stands, the typical UAV's first.
    pub fn all_of(world: &World) -> Vec<Self> {
        world
            .team()
            .iter()
            .map(|m| {
                let st = &m.status;
                Self {
                    success: st.success(),
                    arrived: st.arrived,
                    collided_uav: st.collided_uav,
                    collided_mate: st.collided_mate,
                    collided_zone: st.collided_zone,
                    mission_time_s: st.mission_time_s.unwrap_or(world.time_s()),
                    collected: m.collected,
                }
            })
            .collect()
    }
}

/// Runs one policy per member in `world` until the episode ends, calling `on_step` after every
/// step. Each airborne member's policy decides from that member's view ([`World::view_as`]),
/// in member order; a landed member's policy is not asked. With one member this is
/// [`super::run_with`] exactly.
///
/// # Panics
/// If there is not one policy per member.
pub fn run_team_with<P: Policy>(
    world: &mut World,
    policies: &mut [P],
    mut on_step: impl FnMut(&World),
) -> Outcome {
    let k = world.team().len();
    assert_eq!(policies.len(), k, "one policy per member of the team");
    for (i, p) in policies.iter_mut().enumerate() {
        world.view_as(i);
        p.reset(world);
    }
    let mut actions = [0; MAX_TEAM];
    while !world.is_done() {
        for (i, p) in policies.iter_mut().enumerate() {
            if world.team()[i].status.arrived {
                continue;
            }
            world.view_as(i);
            actions[i] = p.act(world);
        }
        world.view_as(0);
        world.step_team(&actions[..k]);
        on_step(world);
    }
    world.view_as(0);
    Outcome::of(world)
}

/// Flies `scenario` (a team's or one UAV's) with one policy per member and returns the team's
/// outcome and each member's.
pub fn evaluate_team<P: Policy>(
    cfg: &EnvConfig,
    scenario: &Scenario,
    policies: &mut [P],
) -> Result<(Outcome, Vec<MemberOutcome>), WorldError> {
    let mut world = World::new_team(cfg, scenario)?;
    let outcome = run_team_with(&mut world, policies, |_| {});
    Ok((outcome, MemberOutcome::all_of(&world)))
}

/// Flies `scenario` (a team's or one UAV's) with one policy per member and records the whole
/// trajectory; one UAV's is [`super::simulate`]'s, field for field.
pub fn simulate_team<P: Policy>(
    cfg: &EnvConfig,
    scenario: &Scenario,
    policies: &mut [P],
) -> Result<Trajectory, WorldError> {
    let mut world = World::new_team(cfg, scenario)?;
    let mut steps = vec![StepRecord::of(&world)];
    let outcome = run_team_with(&mut world, policies, |w| steps.push(StepRecord::of(w)));
    Ok(Trajectory {
        scenario: scenario.clone(),
        policy: team_name(policies),
        steps,
        outcome,
        members: if world.team().len() > 1 {
            MemberOutcome::all_of(&world)
        } else {
            Vec::new()
        },
    })
}

/// The name a team's trajectory carries: its policies' name when they share one (the usual
/// case, one policy for every member), else their names joined by `, ` in member order.
pub fn team_name<P: Policy>(policies: &[P]) -> String {
    let first = policies.first().map_or("", |p| p.name());
    if policies.iter().all(|p| p.name() == first) {
        first.to_string()
    } else {
        let names: Vec<&str> = policies.iter().map(|p| p.name()).collect();
        names.join(", ")
    }
}

#[cfg(test)]
mod tests;
