//! Policies: anything that picks an action index from the world. The baselines that need no
//! learning live here, with the classical planner ([`planner`], beyond the paper), the policies
//! that score every action ([`scored`]), the learned D3QN policy's implementation of the trait
//! (its network and file are [`crate::qnet`]'s), the safety shield over a scored policy
//! ([`shield`], also at [`crate::shield`]) and the one type that names every policy a front end
//! can fly ([`choice`]). Within the module each layer uses only those before it: the trait,
//! [`explain`] and [`scored`]; the planner and the learned policy; the shield; the choice.

pub mod choice;
pub mod explain;
mod learned;
pub mod planner;
pub mod scored;
pub mod shield;

pub use choice::{ChoiceError, PolicyChoice, PolicyKind};
pub use explain::Explanation;
pub use planner::{Planner, PlannerConfig, PlannerStyle};
pub use scored::{GoalScores, Scored};

use crate::actions::ActionIndex;
use crate::geometry::{Vec2, angle_of, unit, wrap_angle};
use crate::qnet::QPolicy;
use crate::world::World;

/// A decision rule for the typical UAV.
pub trait Policy {
    /// Short name, written into trajectory files (`straight`, `waypoints`, `d3qn`, ...).
    fn name(&self) -> &str;
    /// Called once after the world is reset, before the first decision.
    fn reset(&mut self, _world: &World) {}
    /// The action for the world's current state.
    fn act(&mut self, world: &World) -> ActionIndex;
    /// Why it would take its next action in `world` (`None` for the rule-based baselines),
    /// without changing its own state.
    fn explain(&self, _world: &World) -> Option<Explanation> {
        None
    }
    /// The Q-network policy whose values this policy's decision rests on ([`QPolicy`], alone
    /// or behind the shield), so that a caller flying several missions in lockstep can observe
    /// with it and run one batched forward pass for all of them ([`crate::lockstep`]), then
    /// finish each decision with [`Policy::act_on_q`]. `None`, the default, for every other
    /// policy.
    fn q_decision(&mut self) -> Option<&mut QPolicy> {
        None
    }
    /// The action for `world` given the Q values `q` of the observation just made through
    /// [`Policy::q_decision`]: what [`Policy::act`] would have returned. Only called on a
    /// policy whose `q_decision` is `Some`; the default falls back to [`Policy::act`].
    fn act_on_q(&mut self, world: &World, _q: &[f32]) -> ActionIndex {
        self.act(world)
    }
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn reset(&mut self, world: &World) {
        (**self).reset(world)
    }
    fn act(&mut self, world: &World) -> ActionIndex {
        (**self).act(world)
    }
    fn explain(&self, world: &World) -> Option<Explanation> {
        (**self).explain(world)
    }
    fn q_decision(&mut self) -> Option<&mut QPolicy> {
        (**self).q_decision()
    }
    fn act_on_q(&mut self, world: &World, q: &[f32]) -> ActionIndex {
        (**self).act_on_q(world, q)
    }
}

/// The action whose end point comes closest to `target`; ties go to the heading that points
/// most directly at it, then to the lower index. Never breaks the kinematic limits because
/// it only chooses among the action set.
pub fn steer_towards(world: &World, target: Vec2) -> ActionIndex {
    let uav = world.uav();
    let dt = world.config().world.dt;
    let mut best = (f64::INFINITY, f64::INFINITY, 0usize);
    for (i, a) in world.actions().actions().iter().enumerate() {
        let heading = uav.heading + a.rotation;
        let end = uav.position + a.speed * dt * unit(heading);
        let dist = (target - end).length();
        let bearing = angle_of(target - end);
        let error = if dist > 1e-9 {
            wrap_angle(bearing - heading).abs()
        } else {
            0.0
        };
        let better =
            dist < best.0 - 1e-9 || ((dist - best.0).abs() <= 1e-9 && error < best.1 - 1e-12);
        if better {
            best = (dist, error, i);
        }
    }
    best.2
}

/// Half the smallest non-zero rotation of the action set: the bearing error within which no
/// turn brings the heading closer to the target (`None` when the set cannot fly straight on).
pub fn hold_tolerance(world: &World) -> Option<f64> {
    let actions = world.actions().actions();
    if !actions.iter().any(|a| a.rotation == 0.0) {
        return None;
    }
    actions
        .iter()
        .map(|a| a.rotation.abs())
        .filter(|r| *r > 0.0)
        .reduce(f64::min)
        .map(|r| 0.5 * r)
}

/// Like [`steer_towards`], but keeps the heading while the bearing error to `target` is within
/// [`hold_tolerance`], so that a straight leg is flown on one heading instead of alternating
/// between the two headings either side of the bearing. `last_turn` is the last non-zero
/// rotation on this leg (0 if none): a turn back the other way needs an error beyond twice the
/// tolerance (hysteresis), so a bearing that falls between two headings does not make the UAV
/// swing from one to the other. Among the actions that keep the heading it takes the speed
/// whose end point comes closest to `target`.
pub fn steer_holding(world: &World, target: Vec2, last_turn: f64) -> ActionIndex {
    let uav = world.uav();
    let to = target - uav.position;
    if let Some(tol) = hold_tolerance(world)
        && to.length() > 1e-9
    {
        let error = wrap_angle(angle_of(to) - uav.heading);
        let limit = if error * last_turn < 0.0 {
            2.0 * tol
        } else {
            tol
        };
        if error.abs() <= limit
            && let Some(i) = best_straight_on(world, target)
        {
            return i;
        }
    }
    steer_towards(world, target)
}

/// The action that keeps the heading whose end point comes closest to `target`.
fn best_straight_on(world: &World, target: Vec2) -> Option<ActionIndex> {
    let uav = world.uav();
    let dt = world.config().world.dt;
    let mut best = (f64::INFINITY, None);
    for (i, a) in world.actions().actions().iter().enumerate() {
        if a.rotation != 0.0 {
            continue;
        }
        let d = (target - (uav.position + a.speed * dt * unit(uav.heading))).length();
        if d < best.0 - 1e-9 {
            best = (d, Some(i));
        }
    }
    best.1
}

/// Flies straight to the destination within the kinematic limits, ignoring everything else.
#[derive(Clone, Debug, Default)]
pub struct Straight;

impl Policy for Straight {
    fn name(&self) -> &str {
        "straight"
    }
    fn act(&mut self, world: &World) -> ActionIndex {
        steer_towards(world, world.uav().destination)
    }
}

/// The paper's nodes-as-waypoints baseline: visit the nodes in nearest-neighbour order from
/// the start (each counts as reached within `reach` of it; a node reached with data left is
/// hovered over, at speed 0, until it is empty), then fly to the destination. Each leg is
/// flown on a held heading ([`steer_holding`]). It ignores other UAVs and no-fly zones, as the
/// paper's benchmark does.
#[derive(Clone, Debug)]
pub struct Waypoints {
    order: Vec<usize>,
    next: usize,
    /// The last non-zero rotation on the current leg, and that leg's target.
    last_turn: f64,
    leg: Option<usize>,
    /// Distance at which a node counts as reached. Default 1 (the goal tolerance).
    pub reach: f64,
    /// Skip nodes whose data is already collected instead of visiting them (beyond the paper).
    /// Default false.
    pub skip_drained: bool,
}

impl Default for Waypoints {
    fn default() -> Self {
        Self {
            order: Vec::new(),
            next: 0,
            last_turn: 0.0,
            leg: None,
            reach: 1.0,
            skip_drained: false,
        }
    }
}

impl Waypoints {
    /// The nodes in visiting order (valid after `reset`).
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// The node currently flown to, if any.
    pub fn current(&self) -> Option<usize> {
        self.order.get(self.next).copied()
    }
}

/// Nearest-neighbour tour over `points` starting from `start`.
pub fn nearest_neighbour_order(start: Vec2, points: &[Vec2]) -> Vec<usize> {
    let mut left: Vec<usize> = (0..points.len()).collect();
    let mut order = Vec::with_capacity(points.len());
    let mut at = start;
    while !left.is_empty() {
        let (k, _) = left
            .iter()
            .enumerate()
            .map(|(k, &i)| (k, (points[i] - at).length_squared()))
            .fold(
                (0, f64::INFINITY),
                |best, c| if c.1 < best.1 { c } else { best },
            );
        let i = left.remove(k);
        order.push(i);
        at = points[i];
    }
    order
}

impl Waypoints {
    /// One step of the leg to `target` (node `leg`, or the destination), on a held heading.
    fn fly_leg(&mut self, world: &World, leg: Option<usize>, target: Vec2) -> ActionIndex {
        if self.leg != leg {
            self.leg = leg;
            self.last_turn = 0.0;
        }
        let a = steer_holding(world, target, self.last_turn);
        let rotation = world.actions().get(a).map_or(0.0, |a| a.rotation);
        if rotation != 0.0 {
            self.last_turn = rotation;
        }
        a
    }
}

impl Policy for Waypoints {
    fn name(&self) -> &str {
        "waypoints"
    }

    fn reset(&mut self, world: &World) {
        let points: Vec<Vec2> = world.nodes().iter().map(|n| n.position).collect();
        self.order = nearest_neighbour_order(world.uav().position, &points);
        self.next = 0;
        self.last_turn = 0.0;
        self.leg = None;
    }

    fn act(&mut self, world: &World) -> ActionIndex {
        let p = world.uav().position;
        while let Some(i) = self.current() {
            let node = &world.nodes()[i];
            let reached = (node.position - p).length() <= self.reach;
            if (reached || self.skip_drained) && !node.is_active() {
                self.next += 1;
                continue;
            }
            if reached {
                // Hover over the node until its data is in.
                return steer_towards(world, p);
            }
            return self.fly_leg(world, Some(i), node.position);
        }
        self.fly_leg(world, None, world.uav().destination)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::config::EnvConfig;
    use crate::geometry::Rect;
    use crate::scenario::{NodeSpec, Scenario, UavSpec, VERSION};

    fn scenario(nodes: &[(f64, f64, f64)]) -> Scenario {
        scenario_with(nodes, vec![], 400.0)
    }

    /// A 100 × 100 mission from (5, 5) heading east to (95, 95), with `nodes` as (x, y, data),
    /// `zones` and the deadline; no other UAVs. The planner's tests use it too.
    pub(super) fn scenario_with(
        nodes: &[(f64, f64, f64)],
        zones: Vec<crate::geometry::Zone>,
        deadline: f64,
    ) -> Scenario {
        Scenario {
            version: VERSION,
            seed: 3,
            area: Rect::new(Vec2::ZERO, Vec2::splat(100.0)),
            altitude: 50.0,
            deadline_s: deadline,
            snr_threshold_db: -5.0,
            no_fly_zones: zones,
            uav: UavSpec {
                start: Vec2::new(5.0, 5.0),
                heading: Some(0.0),
                destination: Vec2::new(95.0, 95.0),
                radius: 1.0,
            },
            mates: Vec::new(),
            nodes: nodes
                .iter()
                .map(|&(x, y, d)| NodeSpec {
                    position: Vec2::new(x, y),
                    data: d,
                })
                .collect(),
            others: vec![],
        }
    }

    fn run(policy: &mut dyn Policy, s: &Scenario) -> (World, Vec<Vec2>) {
        let mut w = World::new(&EnvConfig::default(), s).unwrap();
        policy.reset(&w);
        let mut path = vec![w.uav().position];
        while !w.is_done() {
            let a = policy.act(&w);
            w.step(a);
            path.push(w.uav().position);
        }
        (w, path)
    }

    #[test]
    fn straight_arrives_close_to_the_shortest_time() {
        let (w, _) = run(&mut Straight, &scenario(&[]));
        assert!(w.status().success());
        // 127.3 units at 5/s is 25.5 s; the first turn of π/4 costs about one step.
        let t = w.status().mission_time_s.unwrap();
        assert!(t > 25.0 && t < 28.0, "{t}");
    }

    #[test]
    fn nearest_neighbour_order_is_greedy() {
        let pts = [
            Vec2::new(50.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(20.0, 0.0),
        ];
        assert_eq!(nearest_neighbour_order(Vec2::ZERO, &pts), vec![1, 2, 0]);
    }

    #[test]
    fn waypoints_visit_every_node_and_collect_everything() {
        let s = scenario(&[(80.0, 10.0, 3.0), (20.0, 60.0, 3.0), (50.0, 50.0, 3.0)]);
        let mut wp = Waypoints::default();
        let (w, path) = run(&mut wp, &s);
        assert!(w.status().success(), "{:?}", w.status());
        assert!(
            (w.collected() - 9.0).abs() < 1e-9,
            "collected {}",
            w.collected()
        );
        for n in &s.nodes {
            let closest = path
                .iter()
                .map(|p| (*p - n.position).length())
                .fold(f64::INFINITY, f64::min);
            assert!(
                closest <= 1.0 + 1e-9,
                "node at {} missed by {closest}",
                n.position
            );
        }
        // Order from (5, 5): (50, 50) is 63.6 away, (80, 10) 75.2, (20, 60) 57.0 → (20, 60) first.
        assert_eq!(wp.order(), &[1, 2, 0]);
    }

    #[test]
    fn waypoint_legs_hold_their_heading() {
        // Long legs in several directions: on each, once the UAV has turned onto the leg and
        // until the final approach (the last 10 units, where it must home in within 1 of the
        // node), the heading never alternates (no turn right after a turn the other way) and
        // it turns at most three times (without the hysteresis the first leg swings ±20° every step).
        let s = scenario(&[(80.0, 20.0, 0.5), (70.0, 90.0, 0.5), (10.0, 60.0, 0.5)]);
        let mut w = World::new(&EnvConfig::default(), &s).unwrap();
        let mut wp = Waypoints::default();
        wp.reset(&w);
        let mut legs: Vec<Vec<f64>> = vec![Vec::new()];
        let mut target = wp.current();
        while !w.is_done() {
            let a = wp.act(&w);
            if wp.current() != target {
                target = wp.current();
                legs.push(Vec::new());
            }
            let goal = wp
                .current()
                .map_or(s.uav.destination, |i| s.nodes[i].position);
            let rotation = w.actions().get(a).unwrap().rotation;
            let approaching = (goal - w.uav().position).length() <= 10.0;
            w.step(a);
            if !approaching {
                legs.last_mut().unwrap().push(rotation);
            }
        }
        assert!(w.status().success());
        assert!(legs.len() >= 4, "{} legs", legs.len());
        for (k, leg) in legs.iter().enumerate() {
            // Skip the initial turn onto the leg (consecutive turns the same way).
            let first_straight = leg.iter().position(|r| *r == 0.0).unwrap_or(leg.len());
            let rest = &leg[first_straight..];
            let turns = rest.iter().filter(|r| **r != 0.0).count();
            assert!(
                turns <= 3,
                "leg {k} turns {turns} times after settling: {leg:?}"
            );
            for pair in rest.windows(2) {
                assert!(
                    pair[0] * pair[1] >= 0.0,
                    "leg {k} alternates its heading: {leg:?}"
                );
            }
        }
    }

    #[test]
    fn skip_drained_takes_the_short_way() {
        let s = scenario(&[(80.0, 10.0, 0.5), (20.0, 60.0, 0.5), (50.0, 50.0, 0.5)]);
        let (visit, _) = run(&mut Waypoints::default(), &s);
        let (skip, _) = run(
            &mut Waypoints {
                skip_drained: true,
                ..Waypoints::default()
            },
            &s,
        );
        assert!(skip.status().success() && visit.status().success());
        assert!(skip.status().mission_time_s.unwrap() < visit.status().mission_time_s.unwrap());
        assert!((skip.collected() - 1.5).abs() < 1e-9);
    }
}
