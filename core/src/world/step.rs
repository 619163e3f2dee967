//! One Δt of the world: the typical UAV's motion, the other UAVs' ORCA sub-steps, the data
//! collected, the reward and the outcome flags.

use rand::RngExt;

use super::{StepOutcome, World};
use crate::actions::{Action, ActionIndex};
use crate::config::SensedVelocity;
use crate::geometry::{
    Vec2, closest_approach_stopping, first_time_within, unit, units, wrap_angle,
};
use crate::orca::{self, AgentState, OrcaParams};
use crate::reward::{RewardTerms, StepFacts};
use crate::scenario::sample_where;

impl World {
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
                let pref = if dist > 0.0 {
                    to_goal / dist * speed
                } else {
                    Vec2::ZERO
                };
                if oc.perturbation > 0.0 {
                    // Drawn here, in the same order as ever; added below, once every angle's
                    // unit vector is computed (`units`: four at a time, unit's bits).
                    self.perturb_angles
                        .push(self.rng.random::<f64>() * std::f64::consts::TAU);
                    self.perturb_mags
                        .push(self.rng.random::<f64>() * oc.perturbation);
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
            if oc.perturbation > 0.0 {
                self.perturb_units
                    .resize(self.perturb_angles.len(), Vec2::ZERO);
                units(&self.perturb_angles, &mut self.perturb_units);
                let perturbed = self.agents_buf.iter_mut().zip(&self.perturb_mags);
                for ((a, &mag), &u) in perturbed.zip(&self.perturb_units) {
                    a.pref_velocity += mag * u;
                }
                self.perturb_angles.clear();
                self.perturb_mags.clear();
            }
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
            // One ORCA update a step, or few agents on a CPU with AVX: the neighbours picked
            // from all agents at every update; otherwise from candidates listed once a step
            // (the same velocities either way).
            if k_sub == 1 || orca::picks_faster(self.agents_buf.len()) {
                self.orca.new_velocities(
                    &self.agents_buf,
                    moving,
                    &self.obstacles,
                    &params,
                    &mut self.velocities_buf,
                );
            } else {
                if k == 0 {
                    // Within the step an other UAV moves at most its speed bound times dt and
                    // the typical UAV at most its own speed times dt (1 % to spare): the
                    // neighbours of every sub-step are among those listed here.
                    let speed = self
                        .agents_buf
                        .iter()
                        .map(|a| a.max_speed.max(a.velocity.length()));
                    self.reach_buf.clear();
                    self.reach_buf.extend(speed.map(|s| 1.01 * s * dt));
                    if oc.sense_typical
                        && let Some(last) = self.reach_buf.last_mut()
                    {
                        *last = 1.01 * velocity.length() * dt;
                    }
                    self.candidates
                        .plan(&self.agents_buf, moving, &self.reach_buf, &params);
                }
                self.orca.new_velocities_among(
                    &self.agents_buf,
                    moving,
                    &self.obstacles,
                    &params,
                    &self.candidates,
                    &mut self.velocities_buf,
                );
            }

            let typ0 = p0 + velocity * t0.min(move_time);
            for (o, &v) in self.others.iter_mut().zip(&self.velocities_buf) {
                // Closest approach over [t0, t0 + h], split where the typical UAV stops.
                let d =
                    closest_approach_stopping(o.position - typ0, v, velocity, move_time - t0, h);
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
                        self.roadmap.plan_into(
                            self.others[i].position,
                            p,
                            self.roadmap.path_clearance(),
                            &mut self.plan_scratch,
                            &mut self.routes[i],
                        );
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
