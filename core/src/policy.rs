//! Policies: anything that picks an action index from the world. The baselines that need no
//! learning live here; the learned D3QN policy (in [`crate::qnet`]) implements the same trait.

use crate::actions::ActionIndex;
use crate::geometry::{Vec2, angle_of, unit, wrap_angle};
use crate::world::World;

/// A decision rule for the typical UAV.
pub trait Policy {
    /// Short name, written into trajectory files (`straight`, `waypoints`, `d3qn`, ...).
    fn name(&self) -> &str;
    /// Called once after the world is reset, before the first decision.
    fn reset(&mut self, _world: &World) {}
    /// The action for the world's current state.
    fn act(&mut self, world: &World) -> ActionIndex;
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
        let error = if dist > 1e-9 { wrap_angle(bearing - heading).abs() } else { 0.0 };
        let better = dist < best.0 - 1e-9 || ((dist - best.0).abs() <= 1e-9 && error < best.1 - 1e-12);
        if better {
            best = (dist, error, i);
        }
    }
    best.2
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
/// hovered over until it is empty), then fly to the destination. It ignores other UAVs and
/// no-fly zones, as the paper's benchmark does.
#[derive(Clone, Debug)]
pub struct Waypoints {
    order: Vec<usize>,
    next: usize,
    /// Distance at which a node counts as reached. Default 1 (the goal tolerance).
    pub reach: f64,
    /// Skip nodes whose data is already collected instead of visiting them (beyond the paper).
    /// Default false.
    pub skip_drained: bool,
}

impl Default for Waypoints {
    fn default() -> Self {
        Self { order: Vec::new(), next: 0, reach: 1.0, skip_drained: false }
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
            .fold((0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best });
        let i = left.remove(k);
        order.push(i);
        at = points[i];
    }
    order
}

impl Policy for Waypoints {
    fn name(&self) -> &str {
        "waypoints"
    }

    fn reset(&mut self, world: &World) {
        let points: Vec<Vec2> = world.nodes().iter().map(|n| n.position).collect();
        self.order = nearest_neighbour_order(world.uav().position, &points);
        self.next = 0;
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
            return steer_towards(world, node.position);
        }
        steer_towards(world, world.uav().destination)
    }
}

/// The policies that need no learning, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baseline {
    /// [`Straight`].
    Straight,
    /// [`Waypoints`].
    Waypoints,
}

impl Baseline {
    /// A fresh policy.
    pub fn build(self) -> Box<dyn Policy + Send> {
        match self {
            Baseline::Straight => Box::new(Straight),
            Baseline::Waypoints => Box::new(Waypoints::default()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::EnvConfig;
    use crate::geometry::Rect;
    use crate::scenario::{NodeSpec, Scenario, UavSpec, VERSION};

    fn scenario(nodes: &[(f64, f64, f64)]) -> Scenario {
        Scenario {
            version: VERSION,
            seed: 3,
            area: Rect::new(Vec2::ZERO, Vec2::splat(100.0)),
            altitude: 50.0,
            deadline_s: 400.0,
            snr_threshold_db: -5.0,
            no_fly_zones: vec![],
            uav: UavSpec { start: Vec2::new(5.0, 5.0), heading: Some(0.0), destination: Vec2::new(95.0, 95.0), radius: 1.0 },
            nodes: nodes.iter().map(|&(x, y, d)| NodeSpec { position: Vec2::new(x, y), data: d }).collect(),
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
        let pts = [Vec2::new(50.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(20.0, 0.0)];
        assert_eq!(nearest_neighbour_order(Vec2::ZERO, &pts), vec![1, 2, 0]);
    }

    #[test]
    fn waypoints_visit_every_node_and_collect_everything() {
        let s = scenario(&[(80.0, 10.0, 3.0), (20.0, 60.0, 3.0), (50.0, 50.0, 3.0)]);
        let mut wp = Waypoints::default();
        let (w, path) = run(&mut wp, &s);
        assert!(w.status().success(), "{:?}", w.status());
        assert!((w.collected() - 9.0).abs() < 1e-9, "collected {}", w.collected());
        for n in &s.nodes {
            let closest = path.iter().map(|p| (*p - n.position).length()).fold(f64::INFINITY, f64::min);
            assert!(closest <= 1.0 + 1e-9, "node at {} missed by {closest}", n.position);
        }
        // Order from (5, 5): (50, 50) is 63.6 away, (80, 10) 75.2, (20, 60) 57.0 → (20, 60) first.
        assert_eq!(wp.order(), &[1, 2, 0]);
    }

    #[test]
    fn skip_drained_takes_the_short_way() {
        let s = scenario(&[(80.0, 10.0, 0.5), (20.0, 60.0, 0.5), (50.0, 50.0, 0.5)]);
        let (visit, _) = run(&mut Waypoints::default(), &s);
        let (skip, _) = run(&mut Waypoints { skip_drained: true, ..Waypoints::default() }, &s);
        assert!(skip.status().success() && visit.status().success());
        assert!(skip.status().mission_time_s.unwrap() < visit.status().mission_time_s.unwrap());
        assert!((skip.collected() - 1.5).abs() < 1e-9);
    }
}
