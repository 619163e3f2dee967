//! The world: reset from a scenario, then `step(action)` one Δt at a time.
//!
//! A step (SPEC.md): the typical UAV turns by the action's rotation and flies at its speed;
//! the other UAVs move by ORCA (seeing the typical UAV's position and current velocity unless
//! configured blind); data is collected over sub-steps of the motion under TDMA; the closest
//! approach to every other UAV is computed analytically; the reward and the outcome flags
//! follow. Collisions and zone entries are marked, not terminal (unless configured); the
//! episode ends on arrival or at the deadline.

use rand::RngExt;

use crate::actions::ActionSet;
use crate::config::EnvConfig;
use crate::geometry::{Rect, Vec2, Zone, unit, wrap_angle};
use crate::orca::{AgentState, NeighborCandidates, Obstacles, Orca};
use crate::radio::Radio;
use crate::rng::{SeedableRng, WorldRng};
use crate::roadmap::{PlanScratch, Roadmap};
use crate::scenario::Scenario;
use crate::scratch::Scratch;

mod state;
mod step;

pub use state::{Member, Node, OtherUav, Status, StepOutcome, Uav, WorldError};

/// The simulation.
#[derive(Clone, Debug)]
pub struct World {
    cfg: EnvConfig,
    actions: ActionSet,
    radio: Radio,
    area: Rect,
    zones: Vec<Zone>,
    obstacles: Obstacles,
    roadmap: Roadmap,
    deadline_s: f64,
    /// Built by [`World::new_team`]: `reset` takes a team's scenario.
    flies_teams: bool,
    /// The harvesting team: the typical UAV first, then its mates (one member: the paper's).
    team: Vec<Member>,
    /// The member a policy decides for ([`World::view_as`]): whose UAV [`World::uav`] is.
    viewer: usize,
    others: Vec<OtherUav>,
    /// Each other UAV's remaining waypoints (the last one is its destination).
    routes: Vec<Vec<Vec2>>,
    /// The buffers of the routes' searches.
    plan_scratch: PlanScratch,
    nodes: Vec<Node>,
    time_s: f64,
    steps: u32,
    status: Status,
    collected_total: f64,
    total_data: f64,
    rng: WorldRng,
    last: Option<StepOutcome>,
    /// The last step's outcome of every member (the first is `last`'s).
    last_team: Vec<StepOutcome>,
    // Scratch buffers, reused every step.
    /// Each member's motion over the step.
    motions: Vec<step::Motion>,
    /// Each member's smallest clearance to the other UAVs during the step.
    clearance_buf: Scratch<f64>,
    /// What each member got from each node during the step (member-major), and in all.
    team_collected: Scratch<f64>,
    team_totals: Scratch<f64>,
    orca: Orca,
    /// The ORCA sub-steps' neighbour candidates, listed at a step's first sub-step.
    candidates: NeighborCandidates,
    /// Each ORCA agent's reach within the step (for `candidates`).
    reach_buf: Scratch<f64>,
    agents_buf: Scratch<AgentState>,
    velocities_buf: Scratch<Vec2>,
    node_positions: Vec<Vec2>,
    remaining_buf: Scratch<f64>,
    collected_buf: Scratch<f64>,
    /// The last step's intermediate ORCA sub-step instants: times, and per instant every
    /// member's position followed by the others' (see [`World::substeps`]).
    sub_times: Scratch<f64>,
    /// The other UAVs' perturbation angles and magnitudes of a sub-step, and the angles' unit
    /// vectors (computed four at a time, [`crate::geometry::units`]).
    perturb_angles: Scratch<f64>,
    perturb_mags: Scratch<f64>,
    perturb_units: Scratch<Vec2>,
    sub_positions: Scratch<Vec2>,
}

impl World {
    /// Builds the world of `scenario` under `cfg`, for a front end that flies one UAV: a
    /// team's scenario is refused ([`WorldError::Team`]); [`World::new_team`] takes one.
    pub fn new(cfg: &EnvConfig, scenario: &Scenario) -> Result<Self, WorldError> {
        if scenario.team_size() > 1 {
            return Err(WorldError::Team(scenario.team_size()));
        }
        let mut w = Self::new_team(cfg, scenario)?;
        w.flies_teams = false;
        Ok(w)
    }

    /// Builds the world of `scenario` under `cfg`, a team's or one UAV's; stepped with
    /// [`World::step_team`], and [`World::reset`] takes a team's scenario too.
    pub fn new_team(cfg: &EnvConfig, scenario: &Scenario) -> Result<Self, WorldError> {
        cfg.check()?;
        scenario.validate()?;
        let actions = ActionSet::new(&cfg.motion, cfg.world.dt)?;
        let mut world = World {
            cfg: cfg.clone(),
            actions,
            radio: Radio::new(&cfg.radio, scenario.altitude, scenario.snr_threshold_db),
            area: scenario.area,
            zones: Vec::new(),
            obstacles: Obstacles::new(),
            roadmap: Roadmap::default(),
            deadline_s: scenario.deadline_s,
            flies_teams: true,
            team: Vec::new(),
            viewer: 0,
            others: Vec::new(),
            routes: Vec::new(),
            plan_scratch: PlanScratch::default(),
            nodes: Vec::new(),
            time_s: 0.0,
            steps: 0,
            status: Status::default(),
            collected_total: 0.0,
            total_data: 0.0,
            rng: WorldRng::seed_from_u64(scenario.seed),
            last: None,
            last_team: Vec::new(),
            motions: Vec::new(),
            clearance_buf: Scratch::new(),
            team_collected: Scratch::new(),
            team_totals: Scratch::new(),
            orca: Orca::new(),
            candidates: NeighborCandidates::new(),
            reach_buf: Scratch::new(),
            agents_buf: Scratch::new(),
            velocities_buf: Scratch::new(),
            node_positions: Vec::new(),
            remaining_buf: Scratch::new(),
            collected_buf: Scratch::new(),
            sub_times: Scratch::new(),
            perturb_angles: Scratch::new(),
            perturb_mags: Scratch::new(),
            perturb_units: Scratch::new(),
            sub_positions: Scratch::new(),
        };
        world.load(scenario);
        Ok(world)
    }

    /// Restarts with another scenario under the same config, reusing allocations.
    pub fn reset(&mut self, scenario: &Scenario) -> Result<(), WorldError> {
        scenario.validate()?;
        if !self.flies_teams && scenario.team_size() > 1 {
            return Err(WorldError::Team(scenario.team_size()));
        }
        self.radio = Radio::new(
            &self.cfg.radio,
            scenario.altitude,
            scenario.snr_threshold_db,
        );
        self.load(scenario);
        Ok(())
    }

    fn load(&mut self, s: &Scenario) {
        self.area = s.area;
        self.zones.clone_from(&s.no_fly_zones);
        self.obstacles = Obstacles::new();
        for z in &self.zones {
            self.obstacles.add_polygon(&z.vertices());
        }
        self.roadmap = if self.cfg.others.roadmap {
            Roadmap::new(&self.zones, &self.area, self.cfg.others.roadmap_clearance)
        } else {
            Roadmap::default()
        };
        self.deadline_s = s.deadline_s;
        let max_speed = self.cfg.motion.max_speed;
        self.team.clear();
        self.viewer = 0;
        self.team.extend(s.members().map(|u| {
            let heading = u
                .heading
                .unwrap_or_else(|| crate::geometry::angle_of(u.destination - u.start));
            Member {
                uav: Uav {
                    position: u.start,
                    heading: wrap_angle(heading),
                    velocity: Vec2::ZERO,
                    radius: u.radius,
                    destination: u.destination,
                    max_speed,
                },
                status: Status::default(),
                collected: 0.0,
            }
        }));
        self.others.clear();
        self.others.extend(s.others.iter().map(|o| OtherUav {
            position: o.start,
            velocity: Vec2::ZERO,
            radius: o.radius,
            preferred_speed: o.preferred_speed.min(self.cfg.others.max_speed),
            destination: o.destination,
        }));
        // Each route's allocation is kept for the next mission's.
        self.routes.truncate(self.others.len());
        self.routes.resize_with(self.others.len(), Vec::new);
        let clearance = self.roadmap.path_clearance();
        for (o, route) in self.others.iter().zip(&mut self.routes) {
            let scratch = &mut self.plan_scratch;
            self.roadmap
                .plan_into(o.position, o.destination, clearance, scratch, route);
        }
        self.nodes.clear();
        self.nodes.extend(s.nodes.iter().map(|n| Node {
            position: n.position,
            initial: n.data,
            remaining: n.data,
        }));
        self.node_positions.clear();
        self.node_positions
            .extend(self.nodes.iter().map(|n| n.position));
        self.total_data = s.total_data();
        self.collected_total = 0.0;
        self.time_s = 0.0;
        self.steps = 0;
        self.status = Status::default();
        self.rng = WorldRng::seed_from_u64(s.seed);
        self.last = None;
        self.last_team.clear();
        self.sub_times.clear();
        self.sub_positions.clear();
    }

    /// The config the world runs under.
    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }
    /// The action set.
    pub fn actions(&self) -> &ActionSet {
        &self.actions
    }
    /// The radio model of this scenario.
    pub fn radio(&self) -> &Radio {
        &self.radio
    }
    /// Area C.
    pub fn area(&self) -> &Rect {
        &self.area
    }
    /// No-fly zones.
    pub fn zones(&self) -> &[Zone] {
        &self.zones
    }
    /// Mission deadline T_t in s.
    pub fn deadline_s(&self) -> f64 {
        self.deadline_s
    }
    /// The UAV a policy decides for: the viewed member's ([`World::view_as`]); the typical
    /// UAV, the team's first member, unless another is viewed.
    pub fn uav(&self) -> &Uav {
        &self.team[self.viewer].uav
    }
    /// Makes team member `member` the one a policy decides for: [`World::uav`], the
    /// observation ([`crate::observation::Observer`]), the shield's and the planner's tests
    /// ([`crate::lookahead`]) and [`World::last_step`] are then its, so that every policy flies
    /// any member unchanged. It changes nothing the step does. A reset views member 0.
    ///
    /// # Panics
    /// If `member` is not a member of the team.
    pub fn view_as(&mut self, member: usize) {
        assert!(
            member < self.team.len(),
            "member {member} of a team of {}",
            self.team.len()
        );
        self.viewer = member;
    }
    /// The member a policy decides for (0, the typical UAV, unless [`World::view_as`] chose
    /// another).
    pub fn viewer(&self) -> usize {
        self.viewer
    }
    /// The harvesting team, the typical UAV first (one member: the paper's mission).
    pub fn team(&self) -> &[Member] {
        &self.team
    }
    /// The last step's outcome of every member, the typical UAV's first (empty before the
    /// first step).
    pub fn last_team_step(&self) -> &[StepOutcome] {
        &self.last_team
    }
    /// The other UAVs.
    pub fn others(&self) -> &[OtherUav] {
        &self.others
    }
    /// The IoT nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }
    /// The IoT nodes' positions (in the order of [`World::nodes`]).
    pub fn node_positions(&self) -> &[Vec2] {
        &self.node_positions
    }
    /// Elapsed time in s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Time left before the deadline, s_tt.
    pub fn time_left_s(&self) -> f64 {
        self.deadline_s - self.time_s
    }
    /// Steps taken.
    pub fn steps(&self) -> u32 {
        self.steps
    }
    /// Outcome flags so far.
    pub fn status(&self) -> &Status {
        &self.status
    }
    /// Whether the episode is over.
    pub fn is_done(&self) -> bool {
        self.status.done
    }
    /// Data collected so far.
    pub fn collected(&self) -> f64 {
        self.collected_total
    }
    /// Data held by all nodes at the start.
    pub fn total_data(&self) -> f64 {
        self.total_data
    }
    /// The last step's outcome (the viewed member's, [`World::view_as`]).
    pub fn last_step(&self) -> Option<&StepOutcome> {
        if self.viewer == 0 {
            self.last.as_ref()
        } else {
            self.last_team.get(self.viewer)
        }
    }
    /// The last step's intermediate ORCA sub-step instants (none with one sub-step per Δt):
    /// for each, its time, the typical UAV's position and the other UAVs' positions. Between
    /// two consecutive instants of a step (its start, these, its end) every other UAV moves in
    /// a straight line at constant velocity, and the typical UAV flies its step's velocity
    /// until it arrives, then hovers, so closest approaches can be re-derived from them.
    pub fn substeps(&self) -> impl ExactSizeIterator<Item = (f64, Vec2, &[Vec2])> + '_ {
        self.team_substeps()
            .map(|(t, members, others)| (t, members[0], others))
    }

    /// [`World::substeps`] for a team: each instant's time, every member's position (a landed
    /// member's where it landed) and the other UAVs' positions.
    pub fn team_substeps(&self) -> impl ExactSizeIterator<Item = (f64, &[Vec2], &[Vec2])> + '_ {
        let k = self.team.len();
        let per = self.others.len() + k;
        self.sub_times.iter().enumerate().map(move |(i, &t)| {
            let chunk = &self.sub_positions[i * per..(i + 1) * per];
            (t, &chunk[..k], &chunk[k..])
        })
    }

    /// Whether `p` is inside a no-fly zone or outside the area.
    pub fn in_zone(&self, p: Vec2) -> bool {
        !self.area.contains(p) || self.zones.iter().any(|z| z.contains(p))
    }

    /// Randomises what changes during a flight (Algorithm 1, line 5: μ and σ of the state come
    /// from random generations of the UAVs' locations, velocities and the data): the typical
    /// UAV's heading and velocity (speed up to v_max), the other UAVs' velocities (up to their
    /// max speed), each node's remaining data in [0, D^L_0] and the elapsed time in [0, T_t).
    pub fn randomize_for_statistics(&mut self, rng: &mut WorldRng) {
        let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let uav = &mut self.team[0].uav;
        uav.heading = heading;
        uav.velocity = rng.random_range(0.0..=self.cfg.motion.max_speed) * unit(heading);
        for o in &mut self.others {
            let angle = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            o.velocity = rng.random_range(0.0..=self.cfg.others.max_speed) * unit(angle);
        }
        for n in &mut self.nodes {
            n.remaining = rng.random_range(0.0..=n.initial);
        }
        self.time_s = rng.random_range(0.0..self.deadline_s);
    }
}

#[cfg(test)]
mod tests;
