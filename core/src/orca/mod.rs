//! Optimal reciprocal collision avoidance: a port of RVO2 2.0 (van den Berg, Guy, Lin,
//! Manocha, "Reciprocal n-body collision avoidance", 2011) for the other UAVs.
//!
//! [`Orca::new_velocity`] is RVO2's `Agent::computeNewVelocity` after `computeNeighbors`:
//! obstacle ORCA lines (with legs, cut-off circles and foreign legs), agent ORCA lines
//! (half the avoidance each), the 2-D linear program and, when infeasible, the 3-D one.
//! Neighbours are found by brute force in index order, which returns what RVO2's k-d trees
//! return (ties broken by index); up to 64 agents, those within range are picked out first
//! without a branch (`near`: four at a time with AVX, for every moving agent at once), and only
//! they are offered to RVO2's test. No randomness: callers perturb preferred velocities with
//! their own seeded generator.

mod candidates;
mod lp;
mod near;
mod obstacle_lines;
mod obstacles;

pub use candidates::NeighborCandidates;
pub use lp::{Line, RVO_EPSILON, linear_program2, linear_program3};
pub use obstacles::{ObstacleVertex, Obstacles, left_of};

use std::ops::Range;

use crate::geometry::{Vec2, det};
use crate::scratch::Scratch;

/// Squared distance from `p` to the box `[min, max]` (0 inside).
#[inline]
pub(crate) fn dist_sq_to_box(p: Vec2, min: Vec2, max: Vec2) -> f64 {
    (min - p).max(p - max).max(Vec2::ZERO).length_squared()
}

/// Whether a squared distance `d2` computed to a bounding box is surely at least `limit_sq`
/// for every point inside it, with room for rounding (a relative 1e-9), so that skipping
/// by the box never changes a result.
#[inline]
pub(crate) fn surely_beyond(d2: f64, limit_sq: f64) -> bool {
    d2 > limit_sq * (1.0 + 1e-9) + 1e-12
}

/// Up to this many agents, [`Orca::new_velocities`] picks out the agents within range of each
/// agent without a branch (one bit each of a `u64`) before RVO2's test; beyond it, every agent
/// goes through the test.
pub const PICKED: usize = 64;

/// Whether [`Orca::new_velocities`] finds the neighbours of `agents` agents faster than
/// [`Orca::new_velocities_among`] with candidates listed once a step could: up to [`PICKED`]
/// agents where the pick takes four at a time (AVX). One at a time (wasm), the candidates pay
/// in a world of several ORCA updates a step. Both give the same velocities bit for bit.
pub fn picks_faster(agents: usize) -> bool {
    agents <= PICKED && near::vectorised()
}

/// ORCA parameters shared by all agents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrcaParams {
    /// Neighbour distance (centre to centre).
    pub neighbor_dist: f64,
    /// Maximum number of agent neighbours.
    pub max_neighbors: usize,
    /// Time horizon for agents, in s.
    pub time_horizon: f64,
    /// Time horizon for obstacles, in s.
    pub time_horizon_obst: f64,
    /// Simulation time step, in s (used for the collision case).
    pub time_step: f64,
}

/// The state ORCA needs of one agent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentState {
    /// Position.
    pub position: Vec2,
    /// Current velocity.
    pub velocity: Vec2,
    /// Radius.
    pub radius: f64,
    /// Maximum speed.
    pub max_speed: f64,
    /// Preferred velocity.
    pub pref_velocity: Vec2,
    /// Extra clearance the other agents keep from this one: they avoid a disc of
    /// `radius + margin` (0 in RVO2).
    pub margin: f64,
}

/// Reusable scratch space for ORCA (no allocation per call once warm).
#[derive(Clone, Debug, Default)]
pub struct Orca {
    lines: Scratch<Line>,
    proj_lines: Scratch<Line>,
    agent_neighbors: Scratch<(f64, usize)>,
    obstacle_neighbors: Scratch<(f64, usize)>,
    /// Per moving agent, the agents within the neighbour distance ([`near::within`]).
    picked: Scratch<Option<u64>>,
}

/// Where an agent's neighbours are looked for.
#[derive(Clone, Copy)]
enum Among<'a> {
    /// The candidates listed for the step (which cover the agents).
    Candidates(&'a NeighborCandidates),
    /// The agents of the bits picked by [`near::within`] (`None`: a NaN distance or range).
    Picked(Option<u64>),
    /// Every agent.
    All,
}

impl Orca {
    /// Empty scratch space.
    pub fn new() -> Self {
        Self::default()
    }

    /// The ORCA lines of the last [`Orca::new_velocity`] call (obstacle lines first), for
    /// drawing and debugging.
    pub fn lines(&self) -> &[Line] {
        &self.lines
    }

    /// New velocities for `agents[..moving]`, every agent in `agents` being a potential
    /// neighbour. Writes `out[i]` for `i < moving`.
    pub fn new_velocities(
        &mut self,
        agents: &[AgentState],
        moving: usize,
        obstacles: &Obstacles,
        params: &OrcaParams,
        out: &mut Vec<Vec2>,
    ) {
        self.velocities_among(agents, moving, obstacles, params, None, out);
    }

    /// [`Orca::new_velocities`], looking for neighbours among `candidates` alone where they
    /// cover `agents` (the same velocities bit for bit; a full scan where they do not).
    pub fn new_velocities_among(
        &mut self,
        agents: &[AgentState],
        moving: usize,
        obstacles: &Obstacles,
        params: &OrcaParams,
        candidates: &NeighborCandidates,
        out: &mut Vec<Vec2>,
    ) {
        let candidates =
            (candidates.moving() == moving && candidates.covers(agents)).then_some(candidates);
        self.velocities_among(agents, moving, obstacles, params, candidates, out);
    }

    /// The loop of both: a new velocity for each of `agents[..moving]`.
    fn velocities_among(
        &mut self,
        agents: &[AgentState],
        moving: usize,
        obstacles: &Obstacles,
        params: &OrcaParams,
        candidates: Option<&NeighborCandidates>,
        out: &mut Vec<Vec2>,
    ) {
        out.clear();
        let picked = candidates.is_none() && self.pick(agents, 0..moving, params);
        for i in 0..moving {
            let among = match candidates {
                Some(c) => Among::Candidates(c),
                None if picked => Among::Picked(self.picked[i]),
                None => Among::All,
            };
            let v = self.new_velocity_among(i, agents, obstacles, params, among);
            out.push(v);
        }
    }

    /// RVO2's `computeNeighbors` + `computeNewVelocity` for `agents[me]`.
    pub fn new_velocity(
        &mut self,
        me: usize,
        agents: &[AgentState],
        obstacles: &Obstacles,
        params: &OrcaParams,
    ) -> Vec2 {
        let among = self.among_for(me, agents, params);
        self.new_velocity_among(me, agents, obstacles, params, among)
    }

    /// Where [`Orca::new_velocity`] looks for `agents[me]`'s neighbours: among those
    /// [`near::within`] picks, up to [`PICKED`] agents; among all beyond.
    fn among_for(
        &mut self,
        me: usize,
        agents: &[AgentState],
        params: &OrcaParams,
    ) -> Among<'static> {
        if self.pick(agents, me..me + 1, params) {
            Among::Picked(self.picked[0])
        } else {
            Among::All
        }
    }

    /// Up to [`PICKED`] agents, fills `self.picked` with the agents within the neighbour
    /// distance of each agent of `who` ([`near::within`], in `who`'s order) and returns true;
    /// beyond, false.
    fn pick(&mut self, agents: &[AgentState], who: Range<usize>, params: &OrcaParams) -> bool {
        if agents.len() > PICKED {
            return false;
        }
        let range_sq = params.neighbor_dist * params.neighbor_dist;
        near::within(agents, who, range_sq, &mut self.picked);
        true
    }

    /// [`Orca::new_velocity`] with the neighbours looked for `among` those given.
    fn new_velocity_among(
        &mut self,
        me: usize,
        agents: &[AgentState],
        obstacles: &Obstacles,
        params: &OrcaParams,
        among: Among<'_>,
    ) -> Vec2 {
        let agent = agents[me];
        self.find_neighbors(me, agents, obstacles, params, among);
        self.lines.clear();

        self.add_obstacle_lines(&agent, obstacles, params);
        let num_obst_lines = self.lines.len();
        self.add_agent_lines(&agent, agents, params);

        let mut result = Vec2::ZERO;
        let line_fail = linear_program2(
            &self.lines,
            agent.max_speed,
            agent.pref_velocity,
            false,
            &mut result,
        );
        if line_fail < self.lines.len() {
            linear_program3(
                &self.lines,
                num_obst_lines,
                line_fail,
                agent.max_speed,
                &mut result,
                &mut self.proj_lines,
            );
        }
        result
    }

    fn find_neighbors(
        &mut self,
        me: usize,
        agents: &[AgentState],
        obstacles: &Obstacles,
        params: &OrcaParams,
        among: Among<'_>,
    ) {
        let agent = &agents[me];
        let obst_range = params.time_horizon_obst * agent.max_speed + agent.radius;
        obstacles.neighbors(
            agent.position,
            obst_range * obst_range,
            &mut self.obstacle_neighbors,
        );

        self.agent_neighbors.clear();
        if params.max_neighbors == 0 {
            return;
        }
        let mut range_sq = params.neighbor_dist * params.neighbor_dist;
        let position = agent.position;
        let list = &mut self.agent_neighbors;
        match among {
            Among::Candidates(c) => {
                for j in c.agents_of(me) {
                    let dist_sq = (position - agents[j].position).length_squared();
                    insert_agent_neighbor(list, params.max_neighbors, &mut range_sq, dist_sq, j);
                }
            }
            Among::Picked(Some(mut near)) => {
                // The agents not beyond the range, picked without a branch (RVO2's first test;
                // an agent it turns away changes nothing, and the range only shrinks), alone,
                // in index order: the full scan's list, bit for bit.
                near &= !(1 << me);
                while near != 0 {
                    let j = near.trailing_zeros() as usize;
                    near &= near - 1;
                    let dist_sq = (position - agents[j].position).length_squared();
                    insert_agent_neighbor(list, params.max_neighbors, &mut range_sq, dist_sq, j);
                }
            }
            // A NaN distance or range turns nobody away (and a NaN distance can make the range
            // NaN): every agent goes through RVO2's test then.
            Among::Picked(None) | Among::All => {
                scan_all(me, agents, position, params.max_neighbors, range_sq, list);
            }
        }
    }

    fn add_agent_lines(&mut self, agent: &AgentState, agents: &[AgentState], params: &OrcaParams) {
        let inv_time_horizon = 1.0 / params.time_horizon;
        for &(_, j) in &self.agent_neighbors {
            let other = &agents[j];
            let relative_position = other.position - agent.position;
            let relative_velocity = agent.velocity - other.velocity;
            let dist_sq = relative_position.length_squared();
            let combined_radius = agent.radius + other.radius + other.margin;
            let combined_radius_sq = combined_radius * combined_radius;

            let direction;
            let u;
            if dist_sq > combined_radius_sq {
                // No collision. w: from the cut-off centre to the relative velocity.
                let w = relative_velocity - inv_time_horizon * relative_position;
                let w_length_sq = w.length_squared();
                let dot_product1 = w.dot(relative_position);
                if dot_product1 < 0.0
                    && dot_product1 * dot_product1 > combined_radius_sq * w_length_sq
                {
                    // Project on the cut-off circle.
                    let w_length = w_length_sq.sqrt();
                    let unit_w = w / w_length;
                    direction = Vec2::new(unit_w.y, -unit_w.x);
                    u = (combined_radius * inv_time_horizon - w_length) * unit_w;
                } else {
                    // Project on the legs.
                    let leg = (dist_sq - combined_radius_sq).sqrt();
                    direction = if det(relative_position, w) > 0.0 {
                        // Left leg.
                        left_leg(relative_position, leg, combined_radius, dist_sq)
                    } else {
                        // Right leg.
                        -right_leg(relative_position, leg, combined_radius, dist_sq)
                    };
                    let dot_product2 = relative_velocity.dot(direction);
                    u = dot_product2 * direction - relative_velocity;
                }
            } else {
                // Collision: project on the cut-off circle of time `time_step`.
                let inv_time_step = 1.0 / params.time_step;
                let w = relative_velocity - inv_time_step * relative_position;
                let w_length = w.length();
                // Coincident centres with equal velocities leave w = 0: RVO2 divides by zero
                // here; pick a fixed direction instead so the result stays finite.
                let unit_w = if w_length > 0.0 {
                    w / w_length
                } else {
                    Vec2::X
                };
                direction = Vec2::new(unit_w.y, -unit_w.x);
                u = (combined_radius * inv_time_step - w_length) * unit_w;
            }
            self.lines.push(Line {
                point: agent.velocity + 0.5 * u,
                direction,
            });
        }
    }
}

/// RVO2's neighbour search by brute force: every agent but `me`, in index order.
fn scan_all(
    me: usize,
    agents: &[AgentState],
    position: Vec2,
    max: usize,
    mut range_sq: f64,
    list: &mut Vec<(f64, usize)>,
) {
    for (j, other) in agents.iter().enumerate() {
        if j != me {
            let dist_sq = (position - other.position).length_squared();
            insert_agent_neighbor(list, max, &mut range_sq, dist_sq, j);
        }
    }
}

/// RVO2's `insertAgentNeighbor`: keeps the nearest `max` agents within `range_sq`, sorted by
/// squared distance (ties in the order offered), shrinking the range once the list is full.
#[inline(always)]
fn insert_agent_neighbor(
    list: &mut Vec<(f64, usize)>,
    max: usize,
    range_sq: &mut f64,
    dist_sq: f64,
    j: usize,
) {
    if dist_sq >= *range_sq {
        return;
    }
    if list.len() < max {
        list.push((dist_sq, j));
    }
    let mut i = list.len() - 1;
    while i != 0 && dist_sq < list[i - 1].0 {
        list[i] = list[i - 1];
        i -= 1;
    }
    list[i] = (dist_sq, j);
    if list.len() == max {
        *range_sq = list[list.len() - 1].0;
    }
}

/// Direction of the left leg of a velocity obstacle seen at `rel` with leg length `leg`.
#[inline]
fn left_leg(rel: Vec2, leg: f64, radius: f64, dist_sq: f64) -> Vec2 {
    Vec2::new(rel.x * leg - rel.y * radius, rel.x * radius + rel.y * leg) / dist_sq
}

/// Direction of the right leg of a velocity obstacle seen at `rel` with leg length `leg`.
#[inline]
fn right_leg(rel: Vec2, leg: f64, radius: f64, dist_sq: f64) -> Vec2 {
    Vec2::new(rel.x * leg + rel.y * radius, -rel.x * radius + rel.y * leg) / dist_sq
}

#[cfg(test)]
mod tests;
