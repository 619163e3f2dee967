//! The world: reset from a scenario, then `step(action)` one Δt at a time.
//!
//! A step (SPEC.md): the typical UAV turns by the action's rotation and flies at its speed;
//! the other UAVs move by ORCA (seeing the typical UAV's position and current velocity unless
//! configured blind); data is collected over sub-steps of the motion under TDMA; the closest
//! approach to every other UAV is computed analytically; the reward and the outcome flags
//! follow. Collisions and zone entries are marked, not terminal (unless configured); the
//! episode ends on arrival or at the deadline.

use rand::RngExt;

use crate::actions::{Action, ActionIndex, ActionSet, ActionSetError};
use crate::config::{EnvConfig, SensedVelocity};
use crate::geometry::{Rect, Vec2, Zone, closest_approach, first_time_within, unit, wrap_angle};
use crate::orca::{AgentState, Obstacles, Orca, OrcaParams};
use crate::radio::Radio;
use crate::reward::{RewardTerms, StepFacts};
use crate::rng::{SeedableRng, WorldRng};
use crate::roadmap::Roadmap;
use crate::scenario::{Scenario, ScenarioError, sample_where};

/// The typical UAV.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uav {
    /// Position p_t.
    pub position: Vec2,
    /// Heading φ_t in radians.
    pub heading: f64,
    /// Velocity over the last step.
    pub velocity: Vec2,
    /// Radius r.
    pub radius: f64,
    /// Destination p^D.
    pub destination: Vec2,
    /// Maximum speed v_max.
    pub max_speed: f64,
}

/// Another UAV, moving by ORCA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OtherUav {
    /// Position.
    pub position: Vec2,
    /// Velocity over the last step.
    pub velocity: Vec2,
    /// Radius r_j.
    pub radius: f64,
    /// Preferred speed.
    pub preferred_speed: f64,
    /// Current destination.
    pub destination: Vec2,
}

/// An IoT node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// Ground position.
    pub position: Vec2,
    /// Data at the start, D^L_0.
    pub initial: f64,
    /// Data still to upload, D^L_t.
    pub remaining: f64,
}

impl Node {
    /// Whether the node still has data (active mode).
    pub fn is_active(&self) -> bool {
        self.remaining > 0.0
    }
}

/// The episode's outcome flags so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Status {
    /// Reached the destination.
    pub arrived: bool,
    /// Touched another UAV at least once.
    pub collided_uav: bool,
    /// Ended a step inside a no-fly zone or outside the area at least once.
    pub collided_zone: bool,
    /// Reached the deadline without arriving.
    pub timed_out: bool,
    /// The episode is over.
    pub done: bool,
    /// Arrival time (fractional), or the deadline, or the time of a terminal event.
    pub mission_time_s: Option<f64>,
}

impl Status {
    /// Success: arrived within the deadline with no UAV collision and no zone entry.
    pub fn success(&self) -> bool {
        self.arrived && !self.collided_uav && !self.collided_zone
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// The reward R_t.
    pub reward: f64,
    /// The reward's terms.
    pub terms: RewardTerms,
    /// The episode is over after this step.
    pub done: bool,
    /// Over by a terminal event (arrival, or a terminal collision / zone entry): no bootstrap.
    pub terminal: bool,
    /// Over by the deadline only (a truncation for a learner that does not see time).
    pub truncated: bool,
    /// Arrived during this step.
    pub arrived: bool,
    /// Touched another UAV during this step.
    pub collided_uav: bool,
    /// Ended this step inside a no-fly zone or outside the area.
    pub entered_zone: bool,
    /// Data collected during this step.
    pub collected: f64,
    /// The node that delivered the most data during this step.
    pub scheduled: Option<usize>,
    /// Mean delivered rate over the step (collected / Δt).
    pub mean_rate: f64,
    /// Smallest clearance d_tmin − r − r_j to any other UAV during the step (∞ when alone).
    pub min_clearance: f64,
    /// The action taken.
    pub action: Option<ActionIndex>,
}

/// Why a world could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The action set breaks the kinematic limits.
    #[error(transparent)]
    Actions(#[from] ActionSetError),
    /// A config value is unusable.
    #[error("config.{field}: {message}")]
    Config {
        /// The field.
        field: &'static str,
        /// Why.
        message: String,
    },
}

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
    uav: Uav,
    others: Vec<OtherUav>,
    /// Each other UAV's remaining waypoints (the last one is its destination).
    routes: Vec<Vec<Vec2>>,
    nodes: Vec<Node>,
    time_s: f64,
    steps: u32,
    status: Status,
    collected_total: f64,
    total_data: f64,
    rng: WorldRng,
    last: Option<StepOutcome>,
    // Scratch buffers, reused every step.
    orca: Orca,
    agents_buf: Vec<AgentState>,
    velocities_buf: Vec<Vec2>,
    node_positions: Vec<Vec2>,
    remaining_buf: Vec<f64>,
    collected_buf: Vec<f64>,
    /// The last step's intermediate ORCA sub-step instants: times, and per instant the typical
    /// UAV's position followed by the others' (see [`World::substeps`]).
    sub_times: Vec<f64>,
    sub_positions: Vec<Vec2>,
}

fn check_config(cfg: &EnvConfig) -> Result<(), WorldError> {
    let bad = |field, message: String| Err(WorldError::Config { field, message });
    if !(cfg.world.dt > 0.0 && cfg.world.dt.is_finite()) {
        return bad("world.dt", format!("must be > 0, got {}", cfg.world.dt));
    }
    if cfg.world.goal_tolerance.is_nan() || cfg.world.goal_tolerance < 0.0 {
        return bad(
            "world.goal_tolerance",
            format!("must be >= 0, got {}", cfg.world.goal_tolerance),
        );
    }
    if cfg.motion.max_speed.is_nan() || cfg.motion.max_speed <= 0.0 {
        return bad(
            "motion.max_speed",
            format!("must be > 0, got {}", cfg.motion.max_speed),
        );
    }
    if !(cfg.others.time_horizon > 0.0 && cfg.others.time_horizon_obst > 0.0) {
        return bad(
            "others.time_horizon",
            "time horizons must be > 0".to_string(),
        );
    }
    if cfg.others.orca_substeps == 0 || cfg.radio.substeps == 0 {
        return bad("substeps", "sub-step counts must be >= 1".to_string());
    }
    if cfg.others.orca_substeps > 1000 || cfg.radio.substeps > 1000 {
        return bad("substeps", "sub-step counts must be <= 1000".to_string());
    }
    Ok(())
}

impl World {
    /// Builds the world of `scenario` under `cfg`.
    pub fn new(cfg: &EnvConfig, scenario: &Scenario) -> Result<Self, WorldError> {
        check_config(cfg)?;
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
            uav: Uav {
                position: Vec2::ZERO,
                heading: 0.0,
                velocity: Vec2::ZERO,
                radius: 1.0,
                destination: Vec2::ZERO,
                max_speed: cfg.motion.max_speed,
            },
            others: Vec::new(),
            routes: Vec::new(),
            nodes: Vec::new(),
            time_s: 0.0,
            steps: 0,
            status: Status::default(),
            collected_total: 0.0,
            total_data: 0.0,
            rng: WorldRng::seed_from_u64(scenario.seed),
            last: None,
            orca: Orca::new(),
            agents_buf: Vec::new(),
            velocities_buf: Vec::new(),
            node_positions: Vec::new(),
            remaining_buf: Vec::new(),
            collected_buf: Vec::new(),
            sub_times: Vec::new(),
            sub_positions: Vec::new(),
        };
        world.load(scenario);
        Ok(world)
    }

    /// Restarts with another scenario under the same config, reusing allocations.
    pub fn reset(&mut self, scenario: &Scenario) -> Result<(), WorldError> {
        scenario.validate()?;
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
        let heading = s
            .uav
            .heading
            .unwrap_or_else(|| crate::geometry::angle_of(s.uav.destination - s.uav.start));
        self.uav = Uav {
            position: s.uav.start,
            heading: wrap_angle(heading),
            velocity: Vec2::ZERO,
            radius: s.uav.radius,
            destination: s.uav.destination,
            max_speed: self.cfg.motion.max_speed,
        };
        self.others.clear();
        self.others.extend(s.others.iter().map(|o| OtherUav {
            position: o.start,
            velocity: Vec2::ZERO,
            radius: o.radius,
            preferred_speed: o.preferred_speed.min(self.cfg.others.max_speed),
            destination: o.destination,
        }));
        self.routes.clear();
        for o in &self.others {
            self.routes
                .push(self.roadmap.plan(o.position, o.destination));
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
    /// The typical UAV.
    pub fn uav(&self) -> &Uav {
        &self.uav
    }
    /// The other UAVs.
    pub fn others(&self) -> &[OtherUav] {
        &self.others
    }
    /// The IoT nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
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
    /// The last step's outcome.
    pub fn last_step(&self) -> Option<&StepOutcome> {
        self.last.as_ref()
    }
    /// The last step's intermediate ORCA sub-step instants (none with one sub-step per Δt):
    /// for each, its time, the typical UAV's position and the other UAVs' positions. Between
    /// two consecutive instants of a step (its start, these, its end) every other UAV moves in
    /// a straight line at constant velocity, and the typical UAV flies its step's velocity
    /// until it arrives, then hovers, so closest approaches can be re-derived from them.
    pub fn substeps(&self) -> impl ExactSizeIterator<Item = (f64, Vec2, &[Vec2])> + '_ {
        let per = self.others.len() + 1;
        self.sub_times.iter().enumerate().map(move |(k, &t)| {
            let chunk = &self.sub_positions[k * per..(k + 1) * per];
            (t, chunk[0], &chunk[1..])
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
        self.uav.heading = heading;
        self.uav.velocity = rng.random_range(0.0..=self.cfg.motion.max_speed) * unit(heading);
        for o in &mut self.others {
            let angle = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            o.velocity = rng.random_range(0.0..=self.cfg.others.max_speed) * unit(angle);
        }
        for n in &mut self.nodes {
            n.remaining = rng.random_range(0.0..=n.initial);
        }
        self.time_s = rng.random_range(0.0..self.deadline_s);
    }

    /// Advances one Δt with action `action` (an index into [`World::actions`]). After the
    /// episode has ended, returns a zero outcome with `done` set and changes nothing.
    ///
    /// # Panics
    /// If `action` is out of range: policies are checked against the action set when loaded.
    pub fn step(&mut self, action: ActionIndex) -> StepOutcome {
        let a = self
            .actions
            .get(action)
            .unwrap_or_else(|| panic!("action {action} out of range 0..{}", self.actions.len()));
        let mut out = self.step_action(a);
        out.action = Some(action);
        self.last = Some(out);
        out
    }

    /// Advances one Δt with an explicit action, clamped to the kinematic limits.
    pub fn step_action(&mut self, action: Action) -> StepOutcome {
        if self.status.done {
            return StepOutcome {
                done: true,
                min_clearance: f64::INFINITY,
                ..StepOutcome::default()
            };
        }
        let dt = self.cfg.world.dt;
        let speed = action.speed.clamp(0.0, self.cfg.motion.max_speed);
        let max_rot = self.cfg.motion.max_rotation * dt;
        let rotation = action.rotation.clamp(-max_rot, max_rot);

        let p0 = self.uav.position;
        let dist_before = (self.uav.destination - p0).length();
        let heading = wrap_angle(self.uav.heading + rotation);
        let velocity = speed * unit(heading);
        // Arrival: the step's path passes within the goal tolerance of p^D at time τ.
        let arrive_at = first_time_within(
            p0,
            velocity,
            self.uav.destination,
            self.cfg.world.goal_tolerance,
            dt,
        );
        let move_time = arrive_at.unwrap_or(dt);
        let typical_at = |t: f64| p0 + velocity * t.min(move_time);

        let min_clearance = self.move_others(p0, velocity, move_time, dt);

        // Data over the step's path.
        self.remaining_buf.clear();
        self.remaining_buf
            .extend(self.nodes.iter().map(|n| n.remaining));
        self.collected_buf.resize(self.nodes.len(), 0.0);
        let collected = self.radio.collect(
            |s| typical_at(s * dt),
            dt,
            &self.node_positions,
            &mut self.remaining_buf,
            &mut self.collected_buf,
        );
        for (n, r) in self.nodes.iter_mut().zip(&self.remaining_buf) {
            n.remaining = *r;
        }
        let scheduled = self
            .collected_buf
            .iter()
            .enumerate()
            .filter(|&(_, c)| *c > 0.0)
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i);
        self.collected_total += collected;

        let t_prev = self.time_s;
        self.time_s += dt;
        self.steps += 1;
        let arrived = arrive_at.is_some();
        self.uav.heading = heading;
        if arrived {
            self.uav.position = self.uav.destination;
            self.uav.velocity = Vec2::ZERO;
        } else {
            self.uav.position = p0 + velocity * dt;
            self.uav.velocity = velocity;
        }
        let entered_zone = self.in_zone(self.uav.position);
        let collided_uav = min_clearance <= 0.0;
        let dist_after = (self.uav.destination - self.uav.position).length();

        let terminal_event = (self.cfg.world.terminal_on_collision && collided_uav)
            || (self.cfg.world.terminal_on_zone && entered_zone);
        let timed_out = !arrived && !terminal_event && self.time_s >= self.deadline_s - 1e-9;
        let terms = RewardTerms::compute(
            &self.cfg.reward,
            &StepFacts {
                collected,
                min_clearance,
                in_zone: entered_zone,
                time_left: self.deadline_s - self.time_s,
                dist_before,
                dist_after,
                max_speed: self.cfg.motion.max_speed,
                arrived,
                timed_out,
                turn: rotation.abs(),
            },
        );

        let st = &mut self.status;
        st.collided_uav |= collided_uav;
        st.collided_zone |= entered_zone;
        if arrived {
            st.arrived = true;
            st.mission_time_s = Some(t_prev + move_time);
        } else if terminal_event {
            st.mission_time_s = Some(self.time_s);
        } else if timed_out {
            st.timed_out = true;
            st.mission_time_s = Some(self.deadline_s);
        }
        st.done = arrived || terminal_event || timed_out;

        StepOutcome {
            reward: terms.total(),
            terms,
            done: st.done,
            terminal: arrived || terminal_event,
            truncated: timed_out,
            arrived,
            collided_uav,
            entered_zone,
            collected,
            scheduled,
            mean_rate: collected / dt,
            min_clearance,
            action: None,
        }
    }

    /// Moves the other UAVs by ORCA over one step while the typical UAV flies from `p0` with
    /// `velocity` for `move_time` (then hovers). Returns the smallest clearance to the typical
    /// UAV during the step.
    fn move_others(&mut self, p0: Vec2, velocity: Vec2, move_time: f64, dt: f64) -> f64 {
        let oc = &self.cfg.others;
        let k_sub = oc.orca_substeps;
        let h = dt / k_sub as f64;
        let params = OrcaParams {
            neighbor_dist: oc.neighbor_dist,
            max_neighbors: oc.max_neighbors,
            time_horizon: oc.time_horizon,
            time_horizon_obst: oc.time_horizon_obst,
            time_step: h,
        };
        let r = self.uav.radius;
        let own_margin = if oc.mutual_margin {
            oc.avoidance_margin
        } else {
            0.0
        };
        let mut min_clearance = f64::INFINITY;
        let t_start = self.time_s;
        self.sub_times.clear();
        self.sub_positions.clear();
        for k in 0..k_sub {
            let t0 = k as f64 * h;
            self.agents_buf.clear();
            for (o, route) in self.others.iter().zip(&mut self.routes) {
                // Fly to the route's next point; pass intermediate points at full speed.
                while route.len() > 1
                    && (route[0] - o.position).length()
                        <= (o.preferred_speed * h).max(oc.retarget_distance)
                {
                    route.remove(0);
                }
                let target = route.first().copied().unwrap_or(o.destination);
                let to_goal = target - o.position;
                let dist = to_goal.length();
                let speed = if route.len() > 1 {
                    o.preferred_speed
                } else {
                    o.preferred_speed.min(dist / h)
                };
                let mut pref = if dist > 0.0 {
                    to_goal / dist * speed
                } else {
                    Vec2::ZERO
                };
                if oc.perturbation > 0.0 {
                    let angle = self.rng.random::<f64>() * std::f64::consts::TAU;
                    let mag = self.rng.random::<f64>() * oc.perturbation;
                    pref += mag * unit(angle);
                }
                self.agents_buf.push(AgentState {
                    position: o.position,
                    velocity: o.velocity,
                    radius: o.radius,
                    max_speed: oc.max_speed,
                    pref_velocity: pref,
                    margin: own_margin,
                });
            }
            let moving = self.agents_buf.len();
            if oc.sense_typical {
                // Others sense where the typical UAV is and how it is moving (in the
                // `non-cooperative` preset: its last step's velocity at the first sub-step).
                let current = if t0 < move_time { velocity } else { Vec2::ZERO };
                let sensed_velocity = match oc.sensed_velocity {
                    SensedVelocity::PreviousStep if k == 0 => self.uav.velocity,
                    _ => current,
                };
                self.agents_buf.push(AgentState {
                    position: p0 + velocity * t0.min(move_time),
                    velocity: sensed_velocity,
                    radius: r,
                    max_speed: self.cfg.motion.max_speed,
                    pref_velocity: sensed_velocity,
                    margin: oc.avoidance_margin,
                });
            }
            self.orca.new_velocities(
                &self.agents_buf,
                moving,
                &self.obstacles,
                &params,
                &mut self.velocities_buf,
            );

            let typ0 = p0 + velocity * t0.min(move_time);
            for (o, &v) in self.others.iter_mut().zip(&self.velocities_buf) {
                // Closest approach over [t0, t0 + h], split where the typical UAV stops.
                let rel0 = o.position - typ0;
                let split = (move_time - t0).clamp(0.0, h);
                let (d1, _) = closest_approach(rel0, v - velocity, split);
                let mut d = d1;
                if split < h {
                    let rel_split = rel0 + (v - velocity) * split;
                    let (d2, _) = closest_approach(rel_split, v, h - split);
                    d = d.min(d2);
                }
                min_clearance = min_clearance.min(d - r - o.radius);
                o.velocity = v;
                o.position += v * h;
            }
            // Others that reached their destination draw a new one (traffic stays at J).
            for i in 0..self.others.len() {
                if (self.others[i].destination - self.others[i].position).length()
                    <= oc.retarget_distance
                {
                    let zones = &self.zones;
                    if let Ok(p) =
                        sample_where(&mut self.rng, &self.area, "a new destination", |p| {
                            !zones.iter().any(|z| z.contains(p))
                        })
                    {
                        self.others[i].destination = p;
                        self.routes[i] = self.roadmap.plan(self.others[i].position, p);
                    }
                }
            }
            if k + 1 < k_sub {
                let t1 = t0 + h;
                self.sub_times.push(t_start + t1);
                self.sub_positions.push(p0 + velocity * t1.min(move_time));
                self.sub_positions
                    .extend(self.others.iter().map(|o| o.position));
            }
        }
        min_clearance
    }
}

#[cfg(test)]
mod tests;
