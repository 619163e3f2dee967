//! What one step of each action would lead to, from what the typical UAV senses: whether the
//! step ends in a no-fly zone or off the area, and how close it comes to the sensed UAVs.
//!
//! These per-action one-step tests are pure functions of the world; the safety shield
//! ([`crate::shield`]) allows or vetoes actions by them, the planner scores its actions with
//! the zone test, and the `flagged`, `guarded` and `guarded-all` observations carry them
//! ([`crate::observation`]).

use crate::geometry::{Vec2, closest_approach_stopping, first_time_within, unit};
use crate::world::{Uav, World};

/// How safe one action is over the next step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionSafety {
    /// Smallest gap between the typical UAV's disc and a sensed UAV's disc during the step,
    /// the sensed UAV extrapolated at its current velocity and the typical UAV hovering from
    /// its arrival on, as the world moves it (infinite when no UAV is sensed; negative means
    /// contact).
    pub clearance: f64,
    /// [`ActionSafety::clearance`] leaving out each team mate the action does not close in on
    /// (the closest approach to it is where it is now: the action keeps or opens the gap). The
    /// shield tests this one, so that members that start closer than its margin (SPEC.md:
    /// 3 r apart) may fly apart. With no mates (one harvesting UAV) it is the clearance.
    pub closing_clearance: f64,
    /// Whether the step's midpoint or end point lies in a no-fly zone or outside the area
    /// ([`step_enters_zone`]).
    pub enters_zone: bool,
}

/// The safety of every action of the world's action set, in action order, for the viewed
/// member ([`World::view_as`]; the typical UAV unless another is viewed).
pub fn assess(world: &World, out: &mut Vec<ActionSafety>) {
    assess_member(world, world.viewer(), out);
}

/// [`assess`] for team member `member`: its clearance to every sensed UAV and to its airborne
/// team mates, at any distance since they broadcast where they are (SPEC.md, "Teams"); a mate
/// is taken to fly on at its velocity,
/// to hover, or to fly at full speed on its heading or turned as far as a step allows,
/// whichever comes closest.
pub fn assess_member(world: &World, member: usize, out: &mut Vec<ActionSafety>) {
    out.clear();
    let uav = &world.team()[member].uav;
    let w = &world.config().world;
    let dt = w.dt;
    let radius = world.config().sensing.radius;
    let max_turn = world.config().motion.max_rotation * dt;
    // Each sensed UAV, and whether it is a team mate.
    let mates = world
        .team()
        .iter()
        .enumerate()
        .filter(|&(j, m)| j != member && !m.status.arrived)
        .map(|(_, m)| {
            (
                m.uav.position,
                m.uav.velocity,
                m.uav.radius,
                Some(m.uav.heading),
            )
        });
    let sensed = world
        .others()
        .iter()
        .map(|o| (o.position, o.velocity, o.radius, None))
        .chain(mates);
    for a in world.actions().actions() {
        let v = a.velocity(uav.heading);
        // A step that arrives stops where the world stops it: the UAV hovers from then on.
        let arrive_at = step_arrival(world, uav, v);
        let move_time = arrive_at.unwrap_or(dt);
        let mut clearance = f64::INFINITY;
        let mut closing_clearance = f64::INFINITY;
        for (position, velocity, r, mate) in sensed.clone() {
            let rel = position - uav.position;
            let gap = rel.length();
            // Other UAVs are tested within the sensing radius; team mates broadcast where
            // they are (SPEC.md, "Teams"), so they are tested wherever they are.
            if gap > radius && mate.is_none() {
                continue;
            }
            let mut d = closest_approach_stopping(rel, velocity, v, move_time, dt);
            if let Some(heading) = mate {
                // A team mate decides at the same instant: it may stop (above a node, say) or
                // fly off at full speed, straight on or turning as far as it can.
                d = d.min(closest_approach_stopping(rel, Vec2::ZERO, v, move_time, dt));
                for turn in [-max_turn, 0.0, max_turn] {
                    let full = uav.max_speed * unit(heading + turn);
                    d = d.min(closest_approach_stopping(rel, full, v, move_time, dt));
                }
            }
            clearance = clearance.min(d - uav.radius - r);
            if !(mate.is_some() && d >= gap) {
                closing_clearance = closing_clearance.min(d - uav.radius - r);
            }
        }
        out.push(ActionSafety {
            clearance,
            closing_clearance,
            enters_zone: enters_zone_arriving(world, uav, v, arrive_at),
        });
    }
}

/// Whether flying at velocity `v` from the typical UAV's position for one step puts the step's
/// midpoint or end point in a no-fly zone or outside the area: the shield's zone test (the
/// planner scores its actions with it, and the `flagged` and `guarded` observations carry it).
/// A step whose path arrives (passes within the goal tolerance of p^D) ends where the world
/// ends it: at p^D, the UAV hovering there from its arrival on, not past the landing area.
pub fn step_enters_zone(world: &World, v: Vec2) -> bool {
    step_enters_zone_for(world, world.uav(), v)
}

/// [`step_enters_zone`] for the team member `uav` (one of [`World::team`]'s).
pub fn step_enters_zone_for(world: &World, uav: &Uav, v: Vec2) -> bool {
    enters_zone_arriving(world, uav, v, step_arrival(world, uav, v))
}

/// When, within the next step at velocity `v`, the member's path comes within the goal
/// tolerance of p^D (where the world stops it), if it does: the world's own arrival test.
fn step_arrival(world: &World, uav: &Uav, v: Vec2) -> Option<f64> {
    let w = &world.config().world;
    first_time_within(uav.position, v, uav.destination, w.goal_tolerance, w.dt)
}

/// [`step_enters_zone_for`] for a step whose arrival time, [`step_arrival`], is known.
fn enters_zone_arriving(world: &World, uav: &Uav, v: Vec2, arrival: Option<f64>) -> bool {
    let p = uav.position;
    let dt = world.config().world.dt;
    match arrival {
        Some(arrive_at) => {
            world.in_zone(uav.destination) || world.in_zone(p + v * (0.5 * dt).min(arrive_at))
        }
        None => world.in_zone(p + v * dt) || world.in_zone(p + v * (0.5 * dt)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zone_test_ends_an_arriving_step_where_the_world_does() {
        use crate::config::EnvConfig;
        // Heading +x at 5/s from x = 96 towards p^D at x = 99.5 by the area's edge (x = 100):
        // the straight step would end at x = 101, off the area, but the path is within the
        // goal tolerance (1) at x = 98.5, so the world stops it at p^D, inside.
        let scenario = |start: f64, destination: f64| {
            let mut s = crate::scenario::open_scenario(
                Vec2::new(start, 50.0),
                Vec2::new(destination, 50.0),
            );
            s.uav.heading = Some(0.0);
            s
        };
        let v = Vec2::new(5.0, 0.0);
        for (start, destination, enters) in [
            (96.0, 99.5, false), // arrives at x = 98.5: ends at p^D
            (96.0, 50.0, true),  // p^D behind it: ends at x = 101, off the area
            (98.0, 95.0, true),  // the midpoint, x = 100.5, is already off the area
        ] {
            let mut w = World::new(&EnvConfig::default(), &scenario(start, destination)).unwrap();
            assert_eq!(
                step_enters_zone(&w, v),
                enters,
                "from x = {start} to {destination}"
            );
            let straight_at_full_speed = w.actions().index_of(4, 3);
            let world_says = w.step(straight_at_full_speed).entered_zone;
            assert_eq!(world_says, enters, "the world's step agrees");
        }
    }

    #[test]
    fn the_clearance_of_an_arriving_step_is_the_worlds() {
        use crate::config::{EnvConfig, OthersConfig};
        use crate::scenario::OtherSpec;
        // Heading +x at 5/s from (50, 50) to p^D at (52, 50): within the goal tolerance (1)
        // at x = 51 after 0.2 s, where the world stops the UAV. Another UAV hovers at
        // (53.5, 50) (one ORCA update a step, blind to the typical UAV, no perturbation: it
        // stays put for the step). Hovering at x = 51 the gap is 2.5 − 1 − 1 = 0.5; the
        // straight step through to x = 55 would pass through it.
        let mut s = crate::scenario::open_scenario(Vec2::new(50.0, 50.0), Vec2::new(52.0, 50.0));
        s.uav.heading = Some(0.0);
        s.others.push(OtherSpec {
            start: Vec2::new(53.5, 50.0),
            destination: Vec2::new(53.5, 50.0),
            radius: 1.0,
            preferred_speed: 3.0,
        });
        let cfg = EnvConfig {
            others: OthersConfig {
                orca_substeps: 1,
                sense_typical: false,
                perturbation: 0.0,
                ..OthersConfig::default()
            },
            ..EnvConfig::default()
        };
        let mut w = World::new(&cfg, &s).unwrap();
        let straight_at_full_speed = w.actions().index_of(4, 3);
        let mut safety = Vec::new();
        assess(&w, &mut safety);
        let shield_says = safety[straight_at_full_speed].clearance;
        assert!((shield_says - 0.5).abs() < 1e-9, "shield: {shield_says}");
        let out = w.step(straight_at_full_speed);
        assert!(out.arrived);
        assert!(
            (out.min_clearance - shield_says).abs() < 1e-9,
            "world {} vs shield {shield_says}",
            out.min_clearance
        );
    }
}
