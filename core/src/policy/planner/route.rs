//! The data-aware planner's route: which nodes to fly towards, in what order, and where to aim
//! for each, chosen by simulating the mission.
//!
//! A route is a list of [`Stop`]s: a node and a waypoint within reach of its radio. Flown as the
//! planner flies it, a stop is over as soon as its node is empty (on the approach, usually),
//! and the UAV hovers at the waypoint only while the node still has data. A node with no stop
//! of its own is *released*: the route is expected to collect its data on the way (in range of
//! it while flying elsewhere). [`RouteSim::time`] flies a route at full speed along the
//! roadmap's legs with the world's own radio (TDMA to the nearest node with data, the same
//! sub-steps) and returns its mission time, plus [`LEFTOVER_PENALTY_S`] for every data unit it
//! would land with. [`optimise`] improves a route by coordinate descent on that time: each
//! stop's waypoint moved to the best free point on rings around its node, or the stop removed,
//! and 2-opt on the order; [`RouteSim::leftover`] tells the planner, every step, which released
//! node the rest of the route would miss (the flight never matches the simulation exactly:
//! other UAVs, the shield, turn limits), so that it gets a stop again.

use crate::geometry::{Vec2, first_time_within, unit};
use crate::radio::Radio;
use crate::roadmap::{PlanScratch, Roadmap};

/// A node to fly towards and where to aim for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// The node's index.
    pub node: usize,
    /// The waypoint (a free point within reach of the node's radio).
    pub waypoint: Vec2,
}

/// Seconds added per data unit the simulated flight lands with (more than any mission lasts,
/// so a route that collects everything always beats one that does not).
pub const LEFTOVER_PENALTY_S: f64 = 1000.0;

/// A simulated flight ends after this many steps (a route that cannot finish: a waypoint out
/// of radio range of a node with data).
const MAX_STEPS: usize = 2000;

/// The radii of the rings of candidate waypoints around a node (its coverage radius is 30.15 at
/// the paper's -5 dB; the last ring stays inside it so that a stop can always be finished).
const RING_FRACTIONS: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 0.93];

/// Directions per ring.
const RING_DIRECTIONS: usize = 16;

/// Rounds of descent at most.
const MAX_ROUNDS: usize = 6;

/// What the simulation needs of the mission: the radio, the nodes, the roadmap and the UAV's
/// motion.
#[derive(Clone, Copy, Debug)]
pub struct RouteSim<'a> {
    /// The world's radio.
    pub radio: &'a Radio,
    /// The nodes' positions.
    pub nodes: &'a [Vec2],
    /// The zone-aware roadmap of the planner.
    pub roadmap: &'a Roadmap,
    /// Where the UAV lands.
    pub destination: Vec2,
    /// Arrival counts within this distance of the destination.
    pub goal_tolerance: f64,
    /// Full speed.
    pub speed: f64,
    /// The step.
    pub dt: f64,
    /// A waypoint counts as reached (the UAV hovers) within this distance.
    pub reach: f64,
}

/// The buffers of a simulated flight.
#[derive(Clone, Debug, Default)]
pub struct SimScratch {
    remaining: Vec<f64>,
    collected: Vec<f64>,
    path: Vec<Vec2>,
    plan: PlanScratch,
}

impl RouteSim<'_> {
    /// The mission time of flying `stops` from `start` with the nodes holding `remaining`, then
    /// landing, plus [`LEFTOVER_PENALTY_S`] per data unit left. `first_clearance` is what the
    /// first leg must keep from the zones (the UAV may be closer to one than the roadmap's
    /// clearance).
    pub fn time(
        &self,
        start: Vec2,
        remaining: &[f64],
        stops: &[Stop],
        first_clearance: f64,
        scratch: &mut SimScratch,
    ) -> f64 {
        let (t, left) = self.fly(start, remaining, stops, first_clearance, scratch);
        t + LEFTOVER_PENALTY_S * left
    }

    /// The first node the flight of `stops` would land without emptying (see [`Self::time`]).
    pub fn leftover(
        &self,
        start: Vec2,
        remaining: &[f64],
        stops: &[Stop],
        first_clearance: f64,
        scratch: &mut SimScratch,
    ) -> Option<usize> {
        self.fly(start, remaining, stops, first_clearance, scratch);
        scratch.remaining.iter().position(|&r| r > 0.0)
    }

    /// Flies the route; returns the time and the data left, and leaves each node's remaining
    /// data in `scratch.remaining`.
    fn fly(
        &self,
        start: Vec2,
        remaining: &[f64],
        stops: &[Stop],
        first_clearance: f64,
        scratch: &mut SimScratch,
    ) -> (f64, f64) {
        scratch.remaining.clear();
        scratch.remaining.extend_from_slice(remaining);
        scratch.collected.resize(remaining.len(), 0.0);
        let mut at = start;
        let mut t = 0.0;
        let mut steps = 0;
        let mut clearance = first_clearance;
        for stop in stops {
            if scratch.remaining[stop.node] <= 0.0 {
                continue;
            }
            self.roadmap.plan_into(
                at,
                stop.waypoint,
                clearance,
                &mut scratch.plan,
                &mut scratch.path,
            );
            clearance = self.roadmap.path_clearance();
            let mut leg = 0;
            while scratch.remaining[stop.node] > 0.0 {
                steps += 1;
                if steps > MAX_STEPS {
                    return (t, scratch.remaining.iter().sum());
                }
                let to = if (stop.waypoint - at).length() <= self.reach {
                    at
                } else {
                    advance(at, &scratch.path, &mut leg, self.speed * self.dt)
                };
                // A step that passes the destination lands (the world ends the mission there).
                if let Some(land) = first_time_within(
                    at,
                    (to - at) / self.dt,
                    self.destination,
                    self.goal_tolerance,
                    self.dt,
                ) {
                    let end = at + (to - at) * (land / self.dt);
                    self.collect_for(at, end, land, scratch);
                    return (t + land, scratch.remaining.iter().sum());
                }
                self.collect(at, to, scratch);
                at = to;
                t += self.dt;
            }
        }
        // The last leg: to the destination, landing within the goal tolerance.
        self.roadmap.plan_into(
            at,
            self.destination,
            clearance,
            &mut scratch.plan,
            &mut scratch.path,
        );
        let mut leg = 0;
        loop {
            let left = remaining_length(at, &scratch.path[leg..]) - self.goal_tolerance;
            let step = self.speed * self.dt;
            if left <= step || steps >= MAX_STEPS {
                let to = advance(at, &scratch.path, &mut leg, left.max(0.0));
                let fraction = (left.max(0.0) / step).min(1.0);
                self.collect_for(at, to, fraction * self.dt, scratch);
                t += fraction * self.dt;
                break;
            }
            steps += 1;
            let to = advance(at, &scratch.path, &mut leg, step);
            self.collect(at, to, scratch);
            at = to;
            t += self.dt;
        }
        (t, scratch.remaining.iter().sum())
    }

    fn collect(&self, from: Vec2, to: Vec2, scratch: &mut SimScratch) {
        self.collect_for(from, to, self.dt, scratch);
    }

    fn collect_for(&self, from: Vec2, to: Vec2, duration: f64, scratch: &mut SimScratch) {
        if duration <= 0.0 {
            return;
        }
        self.radio.collect(
            |s| from + (to - from) * s,
            duration,
            self.nodes,
            &mut scratch.remaining,
            &mut scratch.collected,
        );
    }
}

/// The point `distance` further along the polyline from `at` through `path[*leg..]`, advancing
/// `leg` past the points reached.
fn advance(mut at: Vec2, path: &[Vec2], leg: &mut usize, mut distance: f64) -> Vec2 {
    while *leg < path.len() {
        let to = path[*leg] - at;
        let l = to.length();
        if l > distance {
            return at + to * (distance / l);
        }
        distance -= l;
        at = path[*leg];
        if *leg + 1 == path.len() {
            return at;
        }
        *leg += 1;
    }
    at
}

/// Length of the polyline from `at` through `path`.
fn remaining_length(at: Vec2, path: &[Vec2]) -> f64 {
    crate::roadmap::path_length(at, path)
}

/// The candidate waypoints of a node at `q` with coverage radius `radius`: `q` and rings
/// around it, those that `is_free` accepts.
fn candidates(q: Vec2, radius: f64, is_free: &impl Fn(Vec2) -> bool) -> Vec<Vec2> {
    let mut out = Vec::new();
    for f in RING_FRACTIONS {
        let r = f * radius;
        let directions = if r == 0.0 { 1 } else { RING_DIRECTIONS };
        for k in 0..directions {
            let p = q + r * unit(k as f64 * std::f64::consts::TAU / RING_DIRECTIONS as f64);
            if is_free(p) {
                out.push(p);
            }
        }
    }
    out
}

/// Improves `stops` (flown from `start` with the nodes holding `remaining`) by coordinate
/// descent on [`RouteSim::time`]: each stop's waypoint moved to the best of its node's
/// [`candidates`] or the stop removed, then 2-opt on the order, until a round changes nothing.
/// Returns the route and its simulated time.
pub fn optimise(
    sim: &RouteSim<'_>,
    start: Vec2,
    remaining: &[f64],
    mut stops: Vec<Stop>,
    first_clearance: f64,
    is_free: &impl Fn(Vec2) -> bool,
) -> (Vec<Stop>, f64) {
    let mut scratch = SimScratch::default();
    let radius = sim.radio.coverage_radius();
    let mut time =
        |stops: &[Stop]| sim.time(start, remaining, stops, first_clearance, &mut scratch);
    let mut best = time(&stops);
    let cands: Vec<Vec<Vec2>> = sim
        .nodes
        .iter()
        .map(|&q| candidates(q, radius, is_free))
        .collect();
    for _ in 0..MAX_ROUNDS {
        let before = best;
        let mut k = 0;
        while k < stops.len() {
            // Without this stop.
            let mut trial: Vec<Stop> = stops.clone();
            trial.remove(k);
            let t = time(&trial);
            if t < best - 1e-9 {
                stops = trial;
                best = t;
                continue;
            }
            let own = stops[k].waypoint;
            let mut chosen = own;
            for &c in &cands[stops[k].node] {
                stops[k].waypoint = c;
                let t = time(&stops);
                if t < best - 1e-9 {
                    best = t;
                    chosen = c;
                }
            }
            stops[k].waypoint = chosen;
            k += 1;
        }
        // 2-opt on the order.
        for i in 0..stops.len() {
            for j in (i + 1)..stops.len() {
                stops[i..=j].reverse();
                let t = time(&stops);
                if t < best - 1e-9 {
                    best = t;
                } else {
                    stops[i..=j].reverse();
                }
            }
        }
        // Each stop moved elsewhere in the order.
        for i in 0..stops.len() {
            for j in 0..stops.len() {
                if i == j {
                    continue;
                }
                let s = stops.remove(i);
                stops.insert(j, s);
                let t = time(&stops);
                if t < best - 1e-9 {
                    best = t;
                } else {
                    let s = stops.remove(j);
                    stops.insert(i, s);
                }
            }
        }
        if best >= before - 1e-9 {
            break;
        }
    }
    (stops, best)
}

/// [`optimise`] from each of `starts` (orders of the nodes, every waypoint at its node's
/// collection point `centres`); the best route found.
pub fn optimise_from(
    sim: &RouteSim<'_>,
    start: Vec2,
    remaining: &[f64],
    starts: &[Vec<usize>],
    centres: &[Vec2],
    first_clearance: f64,
    is_free: impl Fn(Vec2) -> bool,
) -> (Vec<Stop>, f64) {
    let mut best: Option<(Vec<Stop>, f64)> = None;
    for order in starts {
        let stops = order
            .iter()
            .map(|&i| Stop {
                node: i,
                waypoint: centres[i],
            })
            .collect();
        let (stops, t) = optimise(sim, start, remaining, stops, first_clearance, &is_free);
        if best.as_ref().is_none_or(|b| t < b.1 - 1e-9) {
            best = Some((stops, t));
        }
    }
    best.unwrap_or((Vec::new(), f64::INFINITY))
}

/// `stops` with a stop for `node` where, and aimed where, it costs least: every position in
/// the order, every one of the node's [`candidates`] (`fallback` when none is free).
#[allow(clippy::too_many_arguments)]
pub fn insert(
    sim: &RouteSim<'_>,
    start: Vec2,
    remaining: &[f64],
    stops: &mut Vec<Stop>,
    node: usize,
    fallback: Vec2,
    first_clearance: f64,
    is_free: &impl Fn(Vec2) -> bool,
) {
    let mut scratch = SimScratch::default();
    let mut cands = candidates(sim.nodes[node], sim.radio.coverage_radius(), is_free);
    if cands.is_empty() {
        cands.push(fallback);
    }
    let mut best = (f64::INFINITY, 0, fallback);
    for k in 0..=stops.len() {
        for &waypoint in &cands {
            stops.insert(k, Stop { node, waypoint });
            let t = sim.time(start, remaining, stops, first_clearance, &mut scratch);
            stops.remove(k);
            if t < best.0 {
                best = (t, k, waypoint);
            }
        }
    }
    stops.insert(
        best.1,
        Stop {
            node,
            waypoint: best.2,
        },
    );
}

/// The data a plan provides for: each node's `remaining` data times [`PLAN_MARGIN`], so that a
/// route that would empty a released node only just before landing is not chosen (the flight
/// never matches the simulation exactly).
pub fn with_margin(remaining: &[f64]) -> Vec<f64> {
    remaining.iter().map(|&r| r * PLAN_MARGIN).collect()
}

/// See [`with_margin`].
pub const PLAN_MARGIN: f64 = 1.05;
