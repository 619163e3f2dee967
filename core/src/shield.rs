//! A safety shield over a learned policy (beyond the paper; off unless asked for).
//!
//! Before each decision the shield drops the actions whose straight-line motion over the next
//! step would bring the typical UAV within `margin` of a UAV it senses (within the sensing
//! radius, extrapolated at its current velocity) or end inside a no-fly zone or outside the
//! area; the policy's best remaining action is taken. When every action is unsafe it takes the
//! one with the largest clearance. It uses only what the typical UAV senses, never the other
//! UAVs' intentions, and it never breaks the kinematic limits because it only chooses among the
//! action set.

use serde::{Deserialize, Serialize};

use crate::actions::ActionIndex;
use crate::geometry::{Vec2, closest_approach_stopping, first_time_within, unit};
use crate::policy::Policy;
use crate::qnet::QPolicy;
use crate::world::World;

/// The shield's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShieldConfig {
    /// Smallest allowed gap between the discs of the typical UAV and a sensed UAV over the
    /// next step. Default 2 (chosen on the validation seed: 1, 2, 3, 4, 5 tried).
    pub margin: f64,
}

impl Default for ShieldConfig {
    fn default() -> Self {
        Self { margin: 2.0 }
    }
}

/// Why a [`ShieldConfig`] is refused.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ShieldConfigError {
    /// The margin is negative or not finite.
    #[error("margin: must be a finite number >= 0, got {0}")]
    Margin(f64),
}

impl ShieldConfig {
    /// Checks the settings, naming the field that is wrong.
    pub fn validate(&self) -> Result<(), ShieldConfigError> {
        if self.margin.is_finite() && self.margin >= 0.0 {
            Ok(())
        } else {
            Err(ShieldConfigError::Margin(self.margin))
        }
    }
}

/// How safe one action is over the next step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionSafety {
    /// Smallest gap between the typical UAV's disc and a sensed UAV's disc during the step,
    /// the sensed UAV extrapolated at its current velocity and the typical UAV hovering from
    /// its arrival on, as the world moves it (infinite when no UAV is sensed; negative means
    /// contact).
    pub clearance: f64,
    /// Whether the step's midpoint or end point lies in a no-fly zone or outside the area
    /// ([`step_enters_zone`]).
    pub enters_zone: bool,
}

impl ActionSafety {
    /// Whether the shield allows the action.
    pub fn allowed(&self, cfg: &ShieldConfig) -> bool {
        !self.enters_zone && self.clearance > cfg.margin
    }
}

/// The safety of every action of the world's action set, in action order.
pub fn assess(world: &World, out: &mut Vec<ActionSafety>) {
    out.clear();
    let uav = world.uav();
    let w = &world.config().world;
    let dt = w.dt;
    let radius = world.config().sensing.radius;
    for a in world.actions().actions() {
        let v = a.velocity(uav.heading);
        // A step that arrives stops where the world stops it: the UAV hovers from then on.
        let arrive_at = step_arrival(world, v);
        let move_time = arrive_at.unwrap_or(dt);
        let mut clearance = f64::INFINITY;
        for o in world.others() {
            let rel = o.position - uav.position;
            if rel.length() > radius {
                continue;
            }
            let d = closest_approach_stopping(rel, o.velocity, v, move_time, dt);
            clearance = clearance.min(d - uav.radius - o.radius);
        }
        out.push(ActionSafety {
            clearance,
            enters_zone: enters_zone_arriving(world, v, arrive_at),
        });
    }
}

/// Whether flying at velocity `v` from the typical UAV's position for one step puts the step's
/// midpoint or end point in a no-fly zone or outside the area: the shield's zone test (the
/// planner scores its actions with it, and the `flagged` and `guarded` observations carry it).
/// A step whose path arrives (passes within the goal tolerance of p^D) ends where the world
/// ends it: at p^D, the UAV hovering there from its arrival on, not past the landing area.
pub fn step_enters_zone(world: &World, v: Vec2) -> bool {
    enters_zone_arriving(world, v, step_arrival(world, v))
}

/// When, within the next step at velocity `v`, the typical UAV's path comes within the goal
/// tolerance of p^D (where the world stops it), if it does: the world's own arrival test.
fn step_arrival(world: &World, v: Vec2) -> Option<f64> {
    let uav = world.uav();
    let w = &world.config().world;
    first_time_within(uav.position, v, uav.destination, w.goal_tolerance, w.dt)
}

/// [`step_enters_zone`] for a step whose arrival time, [`step_arrival`], is known.
fn enters_zone_arriving(world: &World, v: Vec2, arrival: Option<f64>) -> bool {
    let p = world.uav().position;
    let dt = world.config().world.dt;
    match arrival {
        Some(arrive_at) => {
            world.in_zone(world.uav().destination)
                || world.in_zone(p + v * (0.5 * dt).min(arrive_at))
        }
        None => world.in_zone(p + v * dt) || world.in_zone(p + v * (0.5 * dt)),
    }
}

/// The shield's choice given the policy's scores (higher is better) and the actions' safety:
/// the best-scored allowed action, else the action with the largest clearance that stays out
/// of zones, else the one with the largest clearance. Ties go to the lower index.
pub fn choose(scores: &[f32], safety: &[ActionSafety], cfg: &ShieldConfig) -> ActionIndex {
    let mut best: Option<(f32, usize)> = None;
    for (i, (s, a)) in scores.iter().zip(safety).enumerate() {
        if a.allowed(cfg) && best.is_none_or(|(b, _)| *s > b) {
            best = Some((*s, i));
        }
    }
    match best {
        Some((_, i)) => i,
        None => fallback(safety),
    }
}

/// The action the shield takes when it allows none: the one with the largest clearance that
/// stays out of zones, else the one with the largest clearance (ties: the lower index).
pub fn fallback(safety: &[ActionSafety]) -> ActionIndex {
    let mut fallback = (true, f64::NEG_INFINITY, 0usize);
    for (i, a) in safety.iter().enumerate() {
        let key = (a.enters_zone, a.clearance);
        let better = (!key.0 && fallback.0) || (key.0 == fallback.0 && key.1 > fallback.1);
        if better {
            fallback = (key.0, key.1, i);
        }
    }
    fallback.2
}

/// Every action (a mask with all bits set).
pub const ALL_ACTIONS: u64 = u64::MAX;

/// The actions the shield could take in `world`, as a bit mask (bit i: action i): the allowed
/// ones, or, when it allows none, its fallback alone. Training behind the shield bootstraps and
/// explores over this set (`trainer-cli train --shield-mask`). Action sets have at most 64
/// actions (checked when a config is validated).
pub fn action_mask(world: &World, cfg: &ShieldConfig, safety: &mut Vec<ActionSafety>) -> u64 {
    assess(world, safety);
    let allowed = safety
        .iter()
        .enumerate()
        .filter(|(_, a)| a.allowed(cfg))
        .fold(0u64, |m, (i, _)| m | 1 << i);
    if allowed == 0 {
        1 << fallback(safety)
    } else {
        allowed
    }
}

/// Whether action `i` is in `mask` (actions from 64 on are in every mask).
pub fn in_mask(mask: u64, i: ActionIndex) -> bool {
    i >= 64 || mask & (1 << i) != 0
}

/// The index of the largest value among the actions in `mask` (the first on ties; NaN never
/// wins); with [`ALL_ACTIONS`] the same as [`crate::qnet::argmax`]. An empty mask gives 0.
pub fn argmax_masked(q: &[f32], mask: u64) -> ActionIndex {
    let mut best: Option<usize> = None;
    for (i, &v) in q.iter().enumerate() {
        if !in_mask(mask, i) {
            continue;
        }
        match best {
            None => best = Some(i),
            Some(b) if v > q[b] || q[b].is_nan() => best = Some(i),
            _ => {}
        }
    }
    best.unwrap_or(0)
}

/// A policy that scores every action of the action set (higher is better); the shield takes
/// the best-scored allowed one.
pub trait Scored {
    /// Short name (the shielded policy is called `NAME+shield`).
    fn name(&self) -> &str;
    /// Called once after the world is reset.
    fn reset(&mut self, _world: &World) {}
    /// One score per action, in action order.
    fn scores(&mut self, world: &World) -> &[f32];
    /// After `scores`: where a planner is heading and its planned path.
    fn plan(&self, _world: &World) -> Option<(Vec2, Vec<Vec2>)> {
        None
    }
    /// The Q-network policy whose values are the scores, if they are one's (for
    /// [`Policy::q_decision`]); `None` by default.
    fn as_q_policy(&mut self) -> Option<&mut QPolicy> {
        None
    }
}

impl Scored for QPolicy {
    fn name(&self) -> &str {
        Policy::name(self)
    }
    fn reset(&mut self, world: &World) {
        Policy::reset(self, world);
    }
    fn scores(&mut self, world: &World) -> &[f32] {
        self.evaluate(world)
    }
    fn as_q_policy(&mut self) -> Option<&mut QPolicy> {
        Some(self)
    }
}

/// The straight-line baseline as scores: minus the distance from each action's end point to
/// the destination. Behind the shield it is a non-learning collision-avoiding baseline that
/// shows what the shield alone achieves (it collects only the data on its way).
#[derive(Clone, Debug, Default)]
pub struct GoalScores {
    scores: Vec<f32>,
}

impl Scored for GoalScores {
    fn name(&self) -> &str {
        "straight"
    }
    fn scores(&mut self, world: &World) -> &[f32] {
        let uav = world.uav();
        let dt = world.config().world.dt;
        self.scores.clear();
        for a in world.actions().actions() {
            let end = uav.position + a.speed * dt * unit(uav.heading + a.rotation);
            self.scores.push(-((uav.destination - end).length() as f32));
        }
        &self.scores
    }
}

/// A scored policy behind the shield (by default a learned one).
#[derive(Clone, Debug)]
pub struct Shielded<P: Scored = QPolicy> {
    inner: P,
    cfg: ShieldConfig,
    name: String,
    safety: Vec<ActionSafety>,
    overrides: u64,
}

impl<P: Scored> Shielded<P> {
    /// `inner` behind a shield with `cfg`.
    pub fn new(inner: P, cfg: ShieldConfig) -> Self {
        let name = format!("{}+shield", inner.name());
        Self {
            inner,
            cfg,
            name,
            safety: Vec::new(),
            overrides: 0,
        }
    }

    /// How many decisions differed from the unshielded policy's since construction.
    pub fn overrides(&self) -> u64 {
        self.overrides
    }
}

/// The shield's choice given a policy's `scores` for `world` (`safety` is scratch space);
/// counts in `overrides` a choice that differs from the scores' argmax.
fn veto(
    world: &World,
    scores: &[f32],
    safety: &mut Vec<ActionSafety>,
    cfg: &ShieldConfig,
    overrides: &mut u64,
) -> ActionIndex {
    assess(world, safety);
    let chosen = choose(scores, safety, cfg);
    if chosen != crate::qnet::argmax(scores) {
        *overrides += 1;
    }
    chosen
}

impl<P: Scored + Clone> Policy for Shielded<P> {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, world: &World) {
        self.inner.reset(world);
    }

    fn act(&mut self, world: &World) -> ActionIndex {
        let scores = self.inner.scores(world);
        veto(
            world,
            scores,
            &mut self.safety,
            &self.cfg,
            &mut self.overrides,
        )
    }

    fn q_decision(&mut self) -> Option<&mut QPolicy> {
        self.inner.as_q_policy()
    }

    fn act_on_q(&mut self, world: &World, q: &[f32]) -> ActionIndex {
        let Some(inner) = self.inner.as_q_policy() else {
            return self.act(world);
        };
        // As `act`: the scores are the Q values of the observation just made.
        let scores = inner.keep_q(q);
        veto(
            world,
            scores,
            &mut self.safety,
            &self.cfg,
            &mut self.overrides,
        )
    }

    fn explain(&self, world: &World) -> Option<crate::policy::Explanation> {
        let mut inner = self.inner.clone();
        let scores = inner.scores(world).to_vec();
        let mut safety = Vec::new();
        assess(world, &mut safety);
        let (target, path) = inner.plan(world).unzip();
        Some(crate::policy::Explanation {
            chosen: choose(&scores, &safety, &self.cfg),
            vetoed: safety.iter().map(|a| !a.allowed(&self.cfg)).collect(),
            scores,
            target,
            path: path.unwrap_or_default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn safe(clearance: f64) -> ActionSafety {
        ActionSafety {
            clearance,
            enters_zone: false,
        }
    }

    #[test]
    fn a_margin_must_be_finite_and_not_negative() {
        assert_eq!(ShieldConfig::default().validate(), Ok(()));
        assert_eq!(ShieldConfig { margin: 0.0 }.validate(), Ok(()));
        for margin in [-0.5, f64::INFINITY] {
            assert_eq!(
                ShieldConfig { margin }.validate(),
                Err(ShieldConfigError::Margin(margin))
            );
        }
        let e = ShieldConfig { margin: f64::NAN }.validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "margin: must be a finite number >= 0, got NaN"
        );
    }

    #[test]
    fn the_best_allowed_action_wins() {
        let cfg = ShieldConfig::default();
        let scores = [5.0, 3.0, 4.0];
        // The top-scored action would come within 0.5 of a UAV: the next best allowed one.
        assert_eq!(
            choose(&scores, &[safe(0.5), safe(2.0), safe(f64::INFINITY)], &cfg),
            2
        );
        // Everything clear: plain argmax.
        assert_eq!(choose(&scores, &[safe(9.0), safe(9.0), safe(9.0)], &cfg), 0);
    }

    #[test]
    fn zones_are_avoided_and_the_fallback_keeps_the_most_room() {
        let cfg = ShieldConfig::default();
        let zone = ActionSafety {
            clearance: 5.0,
            enters_zone: true,
        };
        assert_eq!(choose(&[9.0, 1.0], &[zone, safe(3.0)], &cfg), 1);
        // Nothing allowed: the largest clearance outside zones, even if another scores higher.
        assert_eq!(
            choose(&[9.0, 1.0, 2.0], &[safe(0.2), safe(0.1), zone], &cfg),
            0
        );
        // Everything in zones: the largest clearance.
        let z = |c| ActionSafety {
            clearance: c,
            enters_zone: true,
        };
        assert_eq!(choose(&[1.0, 2.0], &[z(4.0), z(1.0)], &cfg), 0);
    }

    #[test]
    fn the_mask_holds_what_the_shield_could_take() {
        // On real worlds, the best masked action is the shield's choice, and an all-ones mask
        // is plain argmax.
        use crate::config::{EnvConfig, GeneratorConfig, Range};
        use rand::RngExt;
        let cfg = ShieldConfig::default();
        let g = GeneratorConfig {
            others: Range::new(20, 20),
            ..GeneratorConfig::default()
        };
        let mut rng = crate::rng::stream(8, 1);
        let mut safety = Vec::new();
        let mut narrowed = 0;
        for i in 0..20 {
            let s = crate::scenario::generate(&g, &mut crate::rng::stream(8, i)).unwrap();
            let mut w = World::new(&EnvConfig::default(), &s).unwrap();
            while !w.is_done() {
                let mask = action_mask(&w, &cfg, &mut safety);
                assert_ne!(mask, 0);
                narrowed += usize::from(mask.count_ones() < 35);
                let q: Vec<f32> = (0..35).map(|_| rng.random_range(-1.0..1.0)).collect();
                let chosen = choose(&q, &safety, &cfg);
                assert_eq!(argmax_masked(&q, mask), chosen);
                assert_eq!(argmax_masked(&q, ALL_ACTIONS), crate::qnet::argmax(&q));
                w.step(chosen);
            }
        }
        assert!(narrowed > 100, "the shield narrowed only {narrowed} masks");
    }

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
