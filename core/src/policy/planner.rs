//! A classical planner for the typical UAV (beyond the paper): what a careful engineer would
//! deploy without learning, and the opponent every learned policy is measured against. It sees
//! everything: the nodes, their data, the radio.
//!
//! At reset it orders the nodes by nearest neighbour, then 2-opt, on zone-aware distances
//! (shortest paths along a visibility roadmap around the no-fly zones, the kind the other UAVs
//! use, with the planner's own clearance), from the start to the destination. Each node gets a
//! collection point: the node itself (directly above it the link is best) or, for a node inside
//! or close to a zone, the nearest point outside that keeps the clearance. In the
//! [`PlannerStyle::Hover`] style each node's waypoint is its collection point. In the
//! [`PlannerStyle::DataAware`] style (the default) the route is then chosen by simulating the
//! mission ([`route`]): each node's waypoint moves to where, within its radio's reach, the
//! mission is shortest, nodes whose data the route collects on the way lose their stop, and the
//! order is improved on the simulated time. Then, every step:
//!
//! 1. When the time left no longer covers the flight to the destination (its roadmap length at
//!    full speed, times a reserve factor, plus a reserve), it flies home.
//! 2. (Data-aware.) It simulates the rest of the route; a node the flight would land without
//!    emptying gets a stop back.
//! 3. Otherwise it targets the first node of the order that still has data and can be emptied
//!    with time left for the flight home (fly to the waypoint, collect the rest at the rate
//!    there, fly home, with the same reserve); a node that cannot be is skipped for good.
//! 4. It flies the roadmap path to the target on held headings (no turn while the bearing is
//!    within half a rotation step), passing the roadmap's corners at full speed, and hovers at
//!    the waypoint until the node is empty, turning towards the next leg meanwhile.
//!
//! Data flows whenever a node is in range, so most nodes are emptied on the approach and are
//! then passed by. The planner scores every action (higher is better: the held heading first,
//! then the end point nearest the path's next point; an action whose step would enter a zone
//! or leave the area scores below all others), so it flies behind the safety shield
//! ([`crate::shield`]), as [`crate::policy::PolicyKind::Planner`] always does; it knows nothing
//! of the other UAVs itself. Flown alone (`planner-unshielded`) it keeps out of zones all the
//! same and only the other UAVs are left to chance.

use serde::{Deserialize, Serialize};

use crate::actions::ActionIndex;
use crate::geometry::{Vec2, angle_of, unit, wrap_angle};
use crate::lookahead::step_enters_zone;
use crate::policy::{Policy, Scored, hold_tolerance};
use crate::qnet::argmax;
use crate::radio::Radio;
use crate::roadmap::{Roadmap, path_length};
use crate::world::World;

mod data_aware;
mod route;
pub mod team;
mod tour;

/// The planner's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Clearance of the planner's legs and collection points from the no-fly zones. Default 3.
    pub zone_clearance: f64,
    /// Clearance of collection points from the area's edges. Default 1.
    pub edge_clearance: f64,
    /// Every time estimate is multiplied by this factor. Default 1.1.
    pub reserve_factor: f64,
    /// And this many seconds are added to it. Default 4.
    pub reserve_s: f64,
    /// The collection point counts as reached (the UAV hovers) within this distance. Default 1.
    pub reach: f64,
    /// Improve the nearest-neighbour order by 2-opt. Default true.
    pub two_opt: bool,
    /// How the route is chosen and the data collected. Default [`PlannerStyle::DataAware`].
    pub style: PlannerStyle,
    /// Flying a team (SPEC.md, "Teams"): split the nodes among the members before take-off
    /// ([`team`]: every member computes the same split) and visit only this member's share.
    /// Default false: every member plans for every node, as if alone. The id `planner-team`.
    pub split: bool,
}

/// How the planner routes and collects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerStyle {
    /// The route is chosen by simulating the mission ([`route`]): each node's waypoint is the
    /// point within its radio's reach that makes the mission shortest, nodes whose data the
    /// route collects on the way get no stop of their own, the order is improved by 2-opt on
    /// the simulated time; every step the rest of the route is simulated again and a node it
    /// would miss gets a stop back. The id `planner`.
    #[default]
    DataAware,
    /// Every node's collection point is the node itself (or the nearest free point), in the
    /// order of the shortest tour through them, hovering there until the node is empty. The id
    /// `planner-hover`.
    Hover,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            zone_clearance: 3.0,
            edge_clearance: 1.0,
            reserve_factor: 1.1,
            reserve_s: 4.0,
            reach: 1.0,
            two_opt: true,
            style: PlannerStyle::DataAware,
            split: false,
        }
    }
}

impl PlannerConfig {
    /// The defaults with [`PlannerStyle::Hover`].
    pub fn hover() -> Self {
        Self {
            style: PlannerStyle::Hover,
            ..Self::default()
        }
    }

    /// The defaults with [`PlannerConfig::split`]: the team planner (`planner-team`).
    pub fn team() -> Self {
        Self {
            split: true,
            ..Self::default()
        }
    }
}

/// What the planner is flying to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// Node `i` (its collection point).
    Node(usize),
    /// The destination.
    Destination,
}

/// The planner (see the module documentation).
#[derive(Clone, Debug)]
pub struct Planner {
    cfg: PlannerConfig,
    roadmap: Roadmap,
    /// Each node's collection point (the node, or the nearest free point).
    centres: Vec<Vec2>,
    /// The world's radio with [`SIM_SUBSTEPS`] sub-steps: what the route's simulation uses.
    radio: Radio,
    /// Each node's waypoint: its collection point, or (data-aware) its stop's waypoint.
    points: Vec<Vec2>,
    order: Vec<usize>,
    skipped: Vec<bool>,
    target: Target,
    path: Vec<Vec2>,
    scores: Vec<f32>,
    /// The heading at the last decision, and the last non-zero turn on the current leg (read
    /// off the heading, so a turn the shield chose counts too).
    prev_heading: Option<f64>,
    last_turn: f64,
    /// The data-aware route's simulated mission time at reset.
    planned_s: Option<f64>,
}

impl Default for Planner {
    fn default() -> Self {
        Self::new(PlannerConfig::default())
    }
}

/// First-leg clearance when planning from the UAV's position (it may have come closer to a
/// zone than the roadmap's clearance, e.g. after a shield veto).
const FIRST_LEG_CLEARANCE: f64 = 0.25;

/// How much lower the data-aware planner scores a step that would land while a stop is left
/// (below every other action that keeps out of the zones).
const LANDING_PENALTY: f32 = 1.0e4;

/// Sub-steps of the radio in the route's simulation (the world's are 10: the rate changes
/// little over a step, and the simulation runs thousands of times a plan).
const SIM_SUBSTEPS: u32 = 4;

/// How much lower an action that enters a zone scores than it would (the scores of the
/// actions that stay out span less than 1200: minus a time to go, plus 100 for holding the
/// heading, or 1000 minus the arrival time).
const ZONE_PENALTY: f32 = 1.0e5;

impl Planner {
    /// A planner with `cfg`.
    pub fn new(cfg: PlannerConfig) -> Self {
        Self {
            cfg,
            roadmap: Roadmap::default(),
            centres: Vec::new(),
            radio: Radio::new(&crate::config::RadioConfig::default(), 50.0, -5.0),
            points: Vec::new(),
            order: Vec::new(),
            skipped: Vec::new(),
            target: Target::Destination,
            path: Vec::new(),
            scores: Vec::new(),
            prev_heading: None,
            last_turn: 0.0,
            planned_s: None,
        }
    }

    /// The roadmap of `world`'s zones and its nodes' collection points: what a plan (and a
    /// team's split) is made on.
    fn prepare_map(&mut self, world: &World) {
        self.roadmap = Roadmap::new(world.zones(), world.area(), self.cfg.zone_clearance);
        self.centres = world
            .nodes()
            .iter()
            .map(|n| self.collection_point(world, n.position))
            .collect();
    }

    /// The name written into trajectory files: `planner`, or `planner-team` when it splits a
    /// team's nodes.
    fn id(&self) -> &'static str {
        if self.cfg.split {
            "planner-team"
        } else {
            "planner"
        }
    }

    /// The nodes in visiting order (after `reset`; data-aware, the nodes with a stop of their
    /// own, the rest being collected on the way).
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Each node's collection point (after `reset`): the node, or the nearest free point.
    pub fn collection_points(&self) -> &[Vec2] {
        &self.centres
    }

    /// Each node's waypoint (after `reset`): its collection point, or (data-aware) where the
    /// route aims for it.
    pub fn waypoints(&self) -> &[Vec2] {
        &self.points
    }

    /// The current target (after a decision).
    pub fn target(&self) -> Target {
        self.target
    }

    /// The planned path to the current target, from the UAV's position (after a decision).
    pub fn path(&self) -> &[Vec2] {
        &self.path
    }

    /// Whether node `i` was given up for lack of time.
    pub fn skipped(&self, i: usize) -> bool {
        self.skipped.get(i).copied().unwrap_or(false)
    }

    /// Zone-aware distance between two free points.
    fn distance(&self, a: Vec2, b: Vec2) -> f64 {
        path_length(a, &self.roadmap.plan(a, b))
    }

    /// The roadmap path from the UAV's position: its first leg keeps [`FIRST_LEG_CLEARANCE`]
    /// from the zones, or less when the UAV is closer than that to one (it must not cross it).
    fn path_from(&self, p: Vec2, b: Vec2) -> Vec<Vec2> {
        let clearance = FIRST_LEG_CLEARANCE.min(0.9 * self.roadmap.distance_to_zones(p));
        self.roadmap.plan_with(p, b, clearance)
    }

    /// Zone-aware distance from the UAV's position.
    fn distance_from(&self, p: Vec2, b: Vec2) -> f64 {
        path_length(p, &self.path_from(p, b))
    }

    fn is_free(&self, world: &World, p: Vec2) -> bool {
        let area = world.area();
        let e = self.cfg.edge_clearance;
        p.x >= area.min.x + e
            && p.x <= area.max.x - e
            && p.y >= area.min.y + e
            && p.y <= area.max.y - e
            && !world.in_zone(p)
            && self.roadmap.is_visible_with(p, p, self.cfg.zone_clearance)
    }

    /// Where to collect node `q`'s data: `q` itself when free, else the nearest free point on
    /// rings of growing radius around it (32 directions per ring).
    fn collection_point(&self, world: &World, q: Vec2) -> Vec2 {
        if self.is_free(world, q) {
            return q;
        }
        for ring in 1..=120 {
            let r = 0.5 * ring as f64;
            for k in 0..32 {
                let p = q + r * unit(k as f64 * std::f64::consts::TAU / 32.0);
                if self.is_free(world, p) {
                    return p;
                }
            }
        }
        q
    }

    /// Time estimate with the reserve.
    fn with_reserve(&self, seconds: f64) -> f64 {
        seconds * self.cfg.reserve_factor + self.cfg.reserve_s
    }

    /// Picks the target for this step (skipping nodes for good when time is short).
    fn choose_target(&mut self, world: &World) -> Target {
        let p = world.uav().position;
        let v = world.uav().max_speed;
        let dest = world.uav().destination;
        let time_left = world.time_left_s();
        if time_left <= self.with_reserve(self.distance_from(p, dest) / v) {
            return Target::Destination;
        }
        if self.cfg.style == PlannerStyle::DataAware {
            self.repair_route(world);
        }
        for k in 0..self.order.len() {
            let i = self.order[k];
            let node = &world.nodes()[i];
            if self.skipped[i] || !node.is_active() {
                continue;
            }
            let c = self.points[i];
            let rate = world.radio().rate((c - node.position).length_squared());
            let collect = if rate > 0.0 {
                node.remaining / rate
            } else {
                f64::INFINITY
            };
            let need = self
                .with_reserve(self.distance_from(p, c) / v + collect + self.distance(c, dest) / v);
            if need <= time_left {
                return Target::Node(i);
            }
            self.skipped[i] = true;
        }
        Target::Destination
    }

    /// The first node after `after` in the order that is still to be visited.
    fn next_after(&self, world: &World, after: usize) -> Option<usize> {
        let k = self.order.iter().position(|&i| i == after)?;
        self.order[k + 1..]
            .iter()
            .copied()
            .find(|&i| !self.skipped[i] && world.nodes()[i].is_active())
    }

    fn target_point(&self, world: &World, t: Target) -> Vec2 {
        match t {
            Target::Node(i) => self.points[i],
            Target::Destination => world.uav().destination,
        }
    }

    /// Scores for this step; fills `self.scores`.
    fn decide(&mut self, world: &World) {
        self.score_actions(world);
        self.keep_out_of_zones(world);
    }

    /// Every action whose step would take the UAV into a no-fly zone or off the area (its
    /// midpoint or end point, the shield's test) scores [`ZONE_PENALTY`] lower, below every
    /// action that stays out, so that the planner flown alone keeps out of zones too (corners
    /// of the roadmap are passed at full speed and headings are held within a tolerance: both
    /// can cut into a zone by a few units). Behind the shield, which never allows such an
    /// action, the choice is the same with or without it.
    fn keep_out_of_zones(&mut self, world: &World) {
        let heading = world.uav().heading;
        for (score, a) in self.scores.iter_mut().zip(world.actions().actions()) {
            if step_enters_zone(world, a.velocity(heading)) {
                *score -= ZONE_PENALTY;
            }
        }
    }

    /// The planner's score of each action (higher is better), zones aside.
    fn score_actions(&mut self, world: &World) {
        let uav = *world.uav();
        let p = uav.position;
        let dt = world.config().world.dt;
        let target = self.choose_target(world);
        if let Some(h) = self.prev_heading {
            let turn = wrap_angle(uav.heading - h);
            if turn.abs() > 1e-9 {
                self.last_turn = turn;
            }
        }
        if target != self.target {
            self.last_turn = 0.0;
        }
        self.prev_heading = Some(uav.heading);
        self.target = target;
        let goal = self.target_point(world, self.target);
        self.path = self.path_from(p, goal);
        let actions = world.actions().actions();
        self.scores.clear();

        let hovering =
            matches!(self.target, Target::Node(_)) && (goal - p).length() <= self.cfg.reach;
        if hovering {
            // Collect directly above the node; turn towards the next leg meanwhile.
            let Target::Node(i) = self.target else {
                unreachable!()
            };
            let next = self
                .next_after(world, i)
                .map_or(Target::Destination, Target::Node);
            let next_point = self.target_point(world, next);
            let first = self.path_from(p, next_point)[0];
            let bearing = if (first - p).length() > 1e-9 {
                angle_of(first - p)
            } else {
                uav.heading
            };
            for a in actions {
                let score = if a.speed == 0.0 {
                    10.0 - wrap_angle(bearing - (uav.heading + a.rotation)).abs()
                } else {
                    -(goal - (p + a.speed * dt * unit(uav.heading + a.rotation))).length()
                };
                self.scores.push(score as f32);
            }
            return;
        }

        // The path's next point; a corner of the roadmap is passed at full speed.
        let mut carrot_k = 0;
        while carrot_k + 1 < self.path.len()
            && (self.path[carrot_k] - p).length() <= uav.max_speed * dt
        {
            carrot_k += 1;
        }
        let carrot = self.path[carrot_k];
        let to = carrot - p;
        // Hold the heading while the bearing is within half a rotation step (within a whole one
        // when the last turn on this leg went the other way: hysteresis against swinging).
        let hold = hold_tolerance(world).is_some_and(|tol| {
            let error = wrap_angle(angle_of(to) - uav.heading);
            let limit = if error * self.last_turn < 0.0 {
                2.0 * tol
            } else {
                tol
            };
            to.length() > 1e-9 && error.abs() <= limit
        });
        // Score = minus the time to go after the action: the distance left beyond the reach of
        // the target at full speed, plus the turn still needed at the full rotation rate (so a
        // target behind the UAV is turned to, not waited for). Reaching the destination in this
        // step beats everything, sooner better.
        let turn_rate = world.config().motion.max_rotation;
        let last = carrot_k + 1 == self.path.len();
        let reach = match self.target {
            _ if !last => 0.0,
            Target::Node(_) => self.cfg.reach,
            Target::Destination => world.config().world.goal_tolerance,
        };
        for a in actions {
            let heading = uav.heading + a.rotation;
            let v = a.speed * unit(heading);
            let end = p + v * dt;
            let rest = carrot - end;
            let beyond = (rest.length() - reach).max(0.0);
            let turn = if beyond > 0.0 {
                wrap_angle(angle_of(rest) - heading).abs()
            } else {
                0.0
            };
            let mut score = -(beyond / uav.max_speed + turn / turn_rate)
                - 1e-2 * rest.length()
                - 1e-3 * a.rotation.abs();
            if last
                && self.target == Target::Destination
                && let Some(t) = crate::geometry::first_time_within(p, v, carrot, reach, dt)
            {
                score = 1000.0 - t;
            }
            // Data-aware, a stop's waypoint may lie beyond the destination: a step that would
            // land there with data left comes last but for entering a zone.
            if self.cfg.style == PlannerStyle::DataAware
                && self.target != Target::Destination
                && crate::geometry::first_time_within(
                    p,
                    v,
                    uav.destination,
                    world.config().world.goal_tolerance,
                    dt,
                )
                .is_some()
            {
                score -= f64::from(LANDING_PENALTY);
            }
            self.scores.push(score as f32);
        }
        // Hold the heading: the best action that keeps it comes first (only that one, so that
        // when the shield vetoes it the others keep their order).
        if hold
            && let Some(k) = (0..actions.len())
                .filter(|&k| actions[k].rotation == 0.0 && actions[k].speed > 0.0)
                .max_by(|&a, &b| self.scores[a].total_cmp(&self.scores[b]))
        {
            self.scores[k] += 100.0;
        }
    }
}

impl Scored for Planner {
    fn name(&self) -> &str {
        self.id()
    }

    fn reset(&mut self, world: &World) {
        self.prepare_map(world);
        self.points = self.centres.clone();
        self.radio = world.radio().clone();
        self.radio.substeps = self.radio.substeps.min(SIM_SUBSTEPS);
        self.planned_s = None;
        self.skipped = vec![false; self.points.len()];
        if team::splits(&self.cfg, world) {
            // The mates' shares are theirs: never this member's targets.
            let me = world.viewer();
            let owners = self.team_split(world);
            for (s, owner) in self.skipped.iter_mut().zip(owners) {
                *s = owner != me;
            }
        }
        self.plan_order(world.uav().position, world.uav().destination);
        if self.cfg.style == PlannerStyle::DataAware {
            self.optimise_route(world);
        }
        self.target = Target::Destination;
        self.path.clear();
        self.prev_heading = None;
        self.last_turn = 0.0;
    }

    fn scores(&mut self, world: &World) -> &[f32] {
        self.decide(world);
        &self.scores
    }

    fn plan(&self, world: &World) -> Option<(Vec2, Vec<Vec2>)> {
        let target = match self.target {
            Target::Node(i) => self.points.get(i).copied()?,
            Target::Destination => world.uav().destination,
        };
        Some((target, self.path.clone()))
    }
}

impl Policy for Planner {
    fn name(&self) -> &str {
        self.id()
    }

    fn reset(&mut self, world: &World) {
        Scored::reset(self, world);
    }

    fn act(&mut self, world: &World) -> ActionIndex {
        self.decide(world);
        argmax(&self.scores)
    }

    fn explain(&self, world: &World) -> Option<crate::policy::Explanation> {
        let mut probe = self.clone();
        probe.decide(world);
        let (target, path) = Scored::plan(&probe, world).unzip();
        Some(crate::policy::Explanation {
            chosen: argmax(&probe.scores),
            scores: probe.scores.clone(),
            target,
            path: path.unwrap_or_default(),
            ..Default::default()
        })
    }
}

#[cfg(test)]
mod tests;
