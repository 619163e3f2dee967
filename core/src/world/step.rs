//! One Δt of the world: every airborne member's motion, the other UAVs' ORCA sub-steps, the
//! data collected, the rewards and the outcome flags. One member is the paper's step; a team
//! (SPEC.md, "Teams") adds the members' matching to nodes, their collisions with each other,
//! and landing: a member that arrives leaves the airspace.

use rand::RngExt;

use super::{StepOutcome, World};
use crate::actions::{Action, ActionIndex};
use crate::config::SensedVelocity;
use crate::geometry::{
    Vec2, closest_approach_both_stopping, closest_approach_stopping, first_time_within, unit,
    units, wrap_angle,
};
use crate::orca::{self, AgentState, OrcaParams};
use crate::reward::{RewardTerms, StepFacts};
use crate::scenario::sample_where;

/// A member's motion over one step.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Motion {
    /// Still in the airspace at the step's start (a landed member is not).
    airborne: bool,
    /// Its position at the step's start.
    p0: Vec2,
    /// Its velocity until it arrives.
    velocity: Vec2,
    /// When in the step it arrives (Δt if it does not).
    move_time: f64,
    /// Its new heading and the rotation taken.
    heading: f64,
    rotation: f64,
    /// Distance to its destination at the step's start.
    dist_before: f64,
    /// It arrives during this step.
    arrives: bool,
}

impl Motion {
    /// Where it is at `t` into the step.
    fn at(&self, t: f64) -> Vec2 {
        self.p0 + self.velocity * t.min(self.move_time)
    }
}

impl World {
    /// Advances one Δt with action `action` (an index into [`World::actions`]). After the
    /// episode has ended, returns a zero outcome with `done` set and changes nothing.
    ///
    /// # Panics
    /// If `action` is out of range (policies are checked against the action set when loaded),
    /// or the world flies a team ([`World::step_team`]).
    pub fn step(&mut self, action: ActionIndex) -> StepOutcome {
        self.step_team(&[action])[0]
    }

    /// Advances one Δt with an explicit action, clamped to the kinematic limits.
    ///
    /// # Panics
    /// If the world flies a team ([`World::step_team_actions`]).
    pub fn step_action(&mut self, action: Action) -> StepOutcome {
        self.step_team_actions(&[action])[0]
    }

    /// Advances one Δt with each member's action (indices into [`World::actions`]; a landed
    /// member's is ignored) and returns each member's outcome.
    ///
    /// # Panics
    /// If an action is out of range or there is not one per member.
    pub fn step_team(&mut self, actions: &[ActionIndex]) -> &[StepOutcome] {
        assert!(
            actions.len() <= crate::radio::MAX_TEAM,
            "at most {} members",
            crate::radio::MAX_TEAM
        );
        let mut explicit = [Action {
            speed: 0.0,
            rotation: 0.0,
        }; crate::radio::MAX_TEAM];
        for (e, &a) in explicit.iter_mut().zip(actions) {
            *e = self
                .actions
                .get(a)
                .unwrap_or_else(|| panic!("action {a} out of range 0..{}", self.actions.len()));
        }
        self.step_team_actions(&explicit[..actions.len()]);
        // A member that had landed before the step took no action.
        for (i, (out, &a)) in self.last_team.iter_mut().zip(actions).enumerate() {
            out.action = self.motions.get(i).is_none_or(|m| m.airborne).then_some(a);
        }
        self.last = self.last_team.first().copied();
        &self.last_team
    }

    /// [`World::step_team`] with explicit actions, clamped to the kinematic limits.
    ///
    /// # Panics
    /// If there is not one action per member.
    pub fn step_team_actions(&mut self, actions: &[Action]) -> &[StepOutcome] {
        assert_eq!(
            actions.len(),
            self.team.len(),
            "one action per member of the team"
        );
        let k = self.team.len();
        self.last_team.clear();
        if self.status.done {
            self.motions.clear();
            self.last_team.resize(
                k,
                StepOutcome {
                    done: true,
                    min_clearance: f64::INFINITY,
                    ..StepOutcome::default()
                },
            );
            return &self.last_team;
        }
        let dt = self.cfg.world.dt;
        let max_rot = self.cfg.motion.max_rotation * dt;
        self.motions.clear();
        for (m, action) in self.team.iter().zip(actions) {
            let u = &m.uav;
            if m.status.arrived {
                self.motions.push(Motion {
                    p0: u.position,
                    move_time: 0.0,
                    heading: u.heading,
                    ..Motion::default()
                });
                continue;
            }
            let speed = action.speed.clamp(0.0, self.cfg.motion.max_speed);
            let rotation = action.rotation.clamp(-max_rot, max_rot);
            let p0 = u.position;
            let heading = wrap_angle(u.heading + rotation);
            let velocity = speed * unit(heading);
            // Arrival: the step's path passes within the goal tolerance of p^D at time τ.
            let arrive_at = first_time_within(
                p0,
                velocity,
                u.destination,
                self.cfg.world.goal_tolerance,
                dt,
            );
            self.motions.push(Motion {
                airborne: true,
                p0,
                velocity,
                move_time: arrive_at.unwrap_or(dt),
                heading,
                rotation,
                dist_before: (u.destination - p0).length(),
                arrives: arrive_at.is_some(),
            });
        }

        self.move_others(dt);
        let mates_touched = self.mates_touching(dt);

        // Data over the step's paths.
        self.remaining_buf.clear();
        self.remaining_buf
            .extend(self.nodes.iter().map(|n| n.remaining));
        let n_nodes = self.nodes.len();
        self.collected_buf.resize(n_nodes, 0.0);
        self.team_collected.clear();
        self.team_totals.clear();
        if k == 1 {
            // The paper's TDMA rule (what `collect_team` does with one member, faster).
            let m = self.motions[0];
            let total = self.radio.collect(
                |s| m.at(s * dt),
                dt,
                &self.node_positions,
                &mut self.remaining_buf,
                &mut self.collected_buf,
            );
            self.team_collected.extend_from_slice(&self.collected_buf);
            self.team_totals.push(total);
        } else {
            self.team_collected.resize(k * n_nodes, 0.0);
            self.team_totals.resize(k, 0.0);
            let motions = &self.motions;
            self.radio.collect_team(
                k,
                |u, s| motions[u].airborne.then(|| motions[u].at(s * dt)),
                dt,
                &self.node_positions,
                &mut self.remaining_buf,
                &mut self.team_collected,
                &mut self.team_totals,
            );
        }
        for (n, r) in self.nodes.iter_mut().zip(&self.remaining_buf) {
            n.remaining = *r;
        }

        let t_prev = self.time_s;
        self.time_s += dt;
        self.steps += 1;

        // Each member's move and flags; the terminal events decide the team's end.
        let mut terminal_event = false;
        let mut entered = [false; crate::radio::MAX_TEAM];
        for (i, m) in self.motions.iter().enumerate() {
            if !m.airborne {
                continue;
            }
            let u = &mut self.team[i].uav;
            u.heading = m.heading;
            if m.arrives {
                u.position = u.destination;
                u.velocity = Vec2::ZERO;
            } else {
                u.position = m.p0 + m.velocity * dt;
                u.velocity = m.velocity;
            }
            let position = u.position;
            entered[i] = self.in_zone(position);
            let collided = self.clearance_buf[i] <= 0.0 || mates_touched[i];
            terminal_event |= (self.cfg.world.terminal_on_collision && collided)
                || (self.cfg.world.terminal_on_zone && entered[i]);
        }
        let all_arrive = self
            .team
            .iter()
            .zip(&self.motions)
            .all(|(m, mo)| m.status.arrived || mo.arrives);
        let timed_out = !all_arrive && !terminal_event && self.time_s >= self.deadline_s - 1e-9;

        let mut last_landing = f64::NEG_INFINITY;
        for (i, m) in self.motions.iter().enumerate() {
            let member = &mut self.team[i];
            if !m.airborne {
                last_landing = last_landing.max(member.status.mission_time_s.unwrap_or(0.0));
                self.last_team.push(StepOutcome {
                    min_clearance: f64::INFINITY,
                    ..StepOutcome::default()
                });
                continue;
            }
            let collected = self.team_totals[i];
            let got = &self.team_collected[i * n_nodes..(i + 1) * n_nodes];
            let scheduled = got
                .iter()
                .enumerate()
                .filter(|&(_, c)| *c > 0.0)
                .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
                .map(|(i, _)| i);
            member.collected += collected;
            self.collected_total += collected;
            let min_clearance = self.clearance_buf[i];
            let collided_uav = min_clearance <= 0.0;
            let collided_mate = mates_touched[i];
            let entered_zone = entered[i];
            let dist_after = (member.uav.destination - member.uav.position).length();
            let terms = RewardTerms::compute(
                &self.cfg.reward,
                &StepFacts {
                    collected,
                    min_clearance: if collided_mate { 0.0 } else { min_clearance },
                    in_zone: entered_zone,
                    time_left: self.deadline_s - self.time_s,
                    dist_before: m.dist_before,
                    dist_after,
                    max_speed: self.cfg.motion.max_speed,
                    arrived: m.arrives,
                    timed_out,
                    turn: m.rotation.abs(),
                },
            );
            let st = &mut member.status;
            st.collided_uav |= collided_uav;
            st.collided_mate |= collided_mate;
            st.collided_zone |= entered_zone;
            if m.arrives {
                st.arrived = true;
                st.mission_time_s = Some(t_prev + m.move_time);
                last_landing = last_landing.max(t_prev + m.move_time);
            } else if terminal_event {
                st.mission_time_s = Some(self.time_s);
            } else if timed_out {
                st.timed_out = true;
                st.mission_time_s = Some(self.deadline_s);
            }
            st.done = m.arrives || terminal_event || timed_out;
            self.last_team.push(StepOutcome {
                reward: terms.total(),
                terms,
                done: false,
                terminal: m.arrives || terminal_event,
                truncated: timed_out,
                arrived: m.arrives,
                collided_uav,
                collided_mate,
                entered_zone,
                collected,
                scheduled,
                mean_rate: collected / dt,
                min_clearance,
                action: None,
            });
        }

        // The team's flags: any member's collision or zone entry, arrival when all have
        // landed (the mission time is the last landing).
        let st = &mut self.status;
        for m in &self.team {
            st.collided_uav |= m.status.collided_uav;
            st.collided_mate |= m.status.collided_mate;
            st.collided_zone |= m.status.collided_zone;
        }
        if all_arrive {
            st.arrived = true;
            st.mission_time_s = Some(last_landing);
        } else if terminal_event {
            st.mission_time_s = Some(self.time_s);
        } else if timed_out {
            st.timed_out = true;
            st.mission_time_s = Some(self.deadline_s);
        }
        st.done = all_arrive || terminal_event || timed_out;
        let done = st.done;
        for out in &mut self.last_team {
            out.done = done;
        }
        &self.last_team
    }

    /// Whether each airborne member touches an airborne team mate during the step: the
    /// closest approach of two members that fly straight until they arrive, then hover.
    fn mates_touching(&self, dt: f64) -> [bool; crate::radio::MAX_TEAM] {
        let mut touched = [false; crate::radio::MAX_TEAM];
        for (j, b) in self.motions.iter().enumerate() {
            for (i, a) in self.motions[..j].iter().enumerate() {
                if !(a.airborne && b.airborne) {
                    continue;
                }
                let d = closest_approach_both_stopping(
                    b.p0 - a.p0,
                    (a.velocity, a.move_time),
                    (b.velocity, b.move_time),
                    dt,
                );
                if d - self.team[i].uav.radius - self.team[j].uav.radius <= 0.0 {
                    touched[i] = true;
                    touched[j] = true;
                }
            }
        }
        touched
    }

    /// Moves the other UAVs by ORCA over one step while each airborne member flies its
    /// [`Motion`] (then hovers). Writes each member's smallest clearance to the other UAVs
    /// during the step into `clearance_buf` (∞ for a landed member, or with no other UAVs).
    fn move_others(&mut self, dt: f64) {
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
        let own_margin = if oc.mutual_margin {
            oc.avoidance_margin
        } else {
            0.0
        };
        self.clearance_buf.clear();
        self.clearance_buf.resize(self.motions.len(), f64::INFINITY);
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
                // Others sense where each airborne member is and how it is moving (in the
                // `non-cooperative` preset: its last step's velocity at the first sub-step).
                for (m, member) in self.motions.iter().zip(&self.team) {
                    if !m.airborne {
                        continue;
                    }
                    let current = if t0 < m.move_time {
                        m.velocity
                    } else {
                        Vec2::ZERO
                    };
                    let sensed_velocity = match oc.sensed_velocity {
                        SensedVelocity::PreviousStep if k == 0 => member.uav.velocity,
                        _ => current,
                    };
                    self.agents_buf.push(AgentState {
                        position: m.at(t0),
                        velocity: sensed_velocity,
                        radius: member.uav.radius,
                        max_speed: self.cfg.motion.max_speed,
                        pref_velocity: sensed_velocity,
                        margin: oc.avoidance_margin,
                    });
                }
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
                    // a member at most its own speed times dt (1 % to spare): the neighbours
                    // of every sub-step are among those listed here.
                    let speed = self
                        .agents_buf
                        .iter()
                        .map(|a| a.max_speed.max(a.velocity.length()));
                    self.reach_buf.clear();
                    self.reach_buf.extend(speed.map(|s| 1.01 * s * dt));
                    if oc.sense_typical {
                        let airborne = self.motions.iter().filter(|m| m.airborne);
                        for (r, m) in self.reach_buf[moving..].iter_mut().zip(airborne) {
                            *r = 1.01 * m.velocity.length() * dt;
                        }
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

            for (o, &v) in self.others.iter_mut().zip(&self.velocities_buf) {
                for ((m, member), c) in self
                    .motions
                    .iter()
                    .zip(&self.team)
                    .zip(self.clearance_buf.iter_mut())
                {
                    if !m.airborne {
                        continue;
                    }
                    // Closest approach over [t0, t0 + h], split where the member stops.
                    let d = closest_approach_stopping(
                        o.position - m.at(t0),
                        v,
                        m.velocity,
                        m.move_time - t0,
                        h,
                    );
                    *c = c.min(d - member.uav.radius - o.radius);
                }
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
                self.sub_positions
                    .extend(self.motions.iter().map(|m| m.at(t1)));
                self.sub_positions
                    .extend(self.others.iter().map(|o| o.position));
            }
        }
    }
}
