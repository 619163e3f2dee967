//! The data-aware planner's side of [`Planner`]: the route's simulation in the world, its
//! optimisation at reset and its repair every step ([`super::route`]).

use super::route::{self, RouteSim, SimScratch, Stop};
use super::{FIRST_LEG_CLEARANCE, Planner};
use crate::world::World;

impl Planner {
    /// The simulation of the route in `world`.
    fn route_sim<'a>(&'a self, world: &'a World) -> RouteSim<'a> {
        RouteSim {
            radio: &self.radio,
            nodes: world.node_positions(),
            roadmap: &self.roadmap,
            destination: world.uav().destination,
            goal_tolerance: world.config().world.goal_tolerance,
            speed: world.uav().max_speed,
            dt: world.config().world.dt,
            reach: self.cfg.reach,
        }
    }

    /// Each node's remaining data, 0 for the nodes given up.
    fn remaining(&self, world: &World) -> Vec<f64> {
        world
            .nodes()
            .iter()
            .zip(&self.skipped)
            .map(|(n, &s)| if s { 0.0 } else { n.remaining })
            .collect()
    }

    /// The route from the UAV's position: the stops of the order still to be made.
    fn stops(&self, world: &World) -> Vec<Stop> {
        self.order
            .iter()
            .filter(|&&i| !self.skipped[i] && world.nodes()[i].is_active())
            .map(|&i| Stop {
                node: i,
                waypoint: self.points[i],
            })
            .collect()
    }

    /// Simulates the rest of the route from the UAV's position; a node it would land without
    /// emptying gets a stop at its collection point where that costs least (repeated, since the
    /// new stop changes what the others collect).
    pub(super) fn repair_route(&mut self, world: &World) {
        let p = world.uav().position;
        let remaining = self.remaining(world);
        let mut stops = self.stops(world);
        let first = FIRST_LEG_CLEARANCE.min(0.9 * self.roadmap.distance_to_zones(p));
        let mut changed = false;
        {
            let sim = self.route_sim(world);
            let mut scratch = SimScratch::default();
            for _ in 0..remaining.len() {
                let Some(j) = sim.leftover(p, &remaining, &stops, first, &mut scratch) else {
                    break;
                };
                if stops.iter().any(|s| s.node == j) {
                    break;
                }
                let plan = route::with_margin(&remaining);
                let free = |q| self.is_free(world, q);
                route::insert(&sim, p, &plan, &mut stops, j, self.centres[j], first, &free);
                changed = true;
            }
        }
        if changed {
            for s in &stops {
                self.points[s.node] = s.waypoint;
            }
            self.order = stops.iter().map(|s| s.node).collect();
        }
    }

    /// The data-aware route from the start: [`route::optimise_from`] the tour through the
    /// collection points and from the nodes in the order of their projection on the line from
    /// the start to the destination.
    pub(super) fn optimise_route(&mut self, world: &World) {
        let start = world.uav().position;
        let axis = world.uav().destination - start;
        let remaining = route::with_margin(&self.remaining(world));
        let mut sweep: Vec<usize> = (0..self.centres.len())
            .filter(|&i| !self.skipped[i])
            .collect();
        sweep.sort_by(|&a, &b| {
            let pa = (self.centres[a] - start).dot(axis);
            let pb = (self.centres[b] - start).dot(axis);
            pa.total_cmp(&pb).then(a.cmp(&b))
        });
        let starts = [self.order.clone(), sweep];
        let first = FIRST_LEG_CLEARANCE.min(0.9 * self.roadmap.distance_to_zones(start));
        let (stops, planned) = route::optimise_from(
            &self.route_sim(world),
            start,
            &remaining,
            &starts,
            &self.centres,
            first,
            |q| self.is_free(world, q),
        );
        for s in &stops {
            self.points[s.node] = s.waypoint;
        }
        self.order = stops.iter().map(|s| s.node).collect();
        self.planned_s = Some(planned);
    }

    /// The data-aware route's simulated mission time when it was planned (after `reset`;
    /// `None` for the hovering planner).
    pub fn planned_time_s(&self) -> Option<f64> {
        self.planned_s
    }
}
