//! The parameterised state of paper III-B, agent-centric: the origin at the typical UAV, the
//! x-axis towards its destination.
//!
//! Layout `paper` (59 floats with the defaults):
//! - own (9): ṽx, ṽy, p̃gx, p̃gy, d_g, a_g, r, v_max, θ̃
//! - J^c nearest sensed UAVs (7 each): p̃x, p̃y, ṽx, ṽy, d, a, r_j
//! - N^c nearest active nodes (7 each): p̃x, p̃y, d, a, D^L, P^r, 1_nt
//! - time left s_tt (1)
//!
//! Missing neighbours or nodes are zero-padded. Layout `mapped` appends `rays` range readings
//! (to the nearest no-fly zone or area edge, along directions evenly spaced in the agent frame
//! starting at the x-axis, capped at `ray_cap`) and the absolute position divided by the area
//! size (2). Layout `flagged` (beyond the paper) appends to `mapped` one flag per action of the
//! action set (35 with the defaults, 104 floats in all): 1 when the action's step would put
//! the typical UAV's step midpoint or end point in a no-fly zone or outside the area (the
//! shield's zone test, [`crate::lookahead::step_enters_zone`]), else 0. Layout `guarded` (beyond the paper)
//! appends to `flagged` one clearance per action (139 floats with the defaults): the smallest
//! gap between the typical UAV's disc and the disc of a UAV in its neighbour slots over the
//! next step if it took the action and they kept their (sensed) velocities, capped at the
//! sensing radius: the shield's clearance, computed from the state's own neighbours.
//! Layout `guarded-all` counts every sensed UAV in the clearances. Layout `team` (a team's
//! member) is `guarded-all` whose node slots hold only the member's share of the nodes, as
//! set by [`Observer::set_owners`] (every node when none is set), and whose clearances are
//! the shield's own ([`crate::lookahead::ActionSafety::closing_clearance`], from the true
//! positions): every airborne mate counts wherever it is, as one that may stop or fly off at
//! full speed. With one UAV these are `guarded-all`'s but for a step that lands, which stops
//! at the landing point as the world stops it.
//! Standardisation with μ, σ belongs to the policy, not here.

use rand::RngExt;

use crate::config::{EnvConfig, ObservationLayout, PowerScale, SensingConfig};
use crate::geometry::{Vec2, angle_of, closest_approach, to_frame, unit, wrap_angle};
use crate::lookahead::{ActionSafety, assess_member, step_enters_zone_for};
use crate::radio::linear_to_db;
use crate::rng::WorldRng;
use crate::world::World;

/// Floats of the typical UAV's own block.
pub const OWN: usize = 9;
/// Floats per neighbour.
pub const PER_NEIGHBOR: usize = 7;
/// Floats per node.
pub const PER_NODE: usize = 7;

/// Length of the observation vector of `env` (its sensing config, and for the `flagged` layout
/// the size of its action set).
pub fn observation_len(env: &EnvConfig) -> usize {
    let cfg = &env.sensing;
    let base = OWN + cfg.max_neighbors * PER_NEIGHBOR + cfg.max_nodes * PER_NODE + 1;
    match cfg.layout {
        ObservationLayout::Paper => base,
        ObservationLayout::Mapped => base + cfg.rays + 2,
        ObservationLayout::Flagged => base + cfg.rays + 2 + action_count(env),
        ObservationLayout::Guarded | ObservationLayout::GuardedAll | ObservationLayout::Team => {
            base + cfg.rays + 2 + 2 * action_count(env)
        }
    }
}

/// The size of `env`'s action set (speeds × rotations).
fn action_count(env: &EnvConfig) -> usize {
    env.motion.speeds.len() * env.motion.rotations.len()
}

/// Names of the features of `env`'s observation in order (for docs, debugging and μ/σ
/// reports).
pub fn feature_names(env: &EnvConfig) -> Vec<String> {
    let cfg = &env.sensing;
    let mut names: Vec<String> = ["vx", "vy", "gx", "gy", "dg", "ag", "r", "vmax", "theta"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for j in 0..cfg.max_neighbors {
        for f in ["px", "py", "vx", "vy", "d", "a", "r"] {
            names.push(format!("uav{j}.{f}"));
        }
    }
    for n in 0..cfg.max_nodes {
        for f in ["px", "py", "d", "a", "data", "power", "link"] {
            names.push(format!("node{n}.{f}"));
        }
    }
    names.push("time_left".into());
    if cfg.layout != ObservationLayout::Paper {
        for k in 0..cfg.rays {
            names.push(format!("ray{k}"));
        }
        names.push("abs_x".into());
        names.push("abs_y".into());
    }
    if cfg.layout.has_zone_flags() {
        for a in 0..action_count(env) {
            names.push(format!("zone_flag{a}"));
        }
    }
    if cfg.layout.has_clearances() {
        for a in 0..action_count(env) {
            names.push(format!("clearance{a}"));
        }
    }
    names
}

/// Uniform noise on what the typical UAV senses of the other UAVs (paper IV-E): each
/// component of a sensed position and/or velocity gets U(−u, u). The world is not affected.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensingNoise {
    /// u for positions (0: none).
    pub position: f64,
    /// u for velocities (0: none).
    pub velocity: f64,
}

impl SensingNoise {
    /// Whether any noise is applied.
    pub fn is_active(&self) -> bool {
        self.position > 0.0 || self.velocity > 0.0
    }
}

/// Builds observations, reusing its scratch space.
#[derive(Clone, Debug, Default)]
pub struct Observer {
    near: Vec<(f64, usize)>,
    powers: Vec<f64>,
    /// The sensed positions, velocities and radii of the UAVs in the neighbour slots (the
    /// `guarded` layout), then of the other sensed ones (`guarded-all`).
    sensed: Vec<(Vec2, Vec2, f64)>,
    /// Each action's step velocity (the `flagged` and `guarded` layouts).
    velocities: Vec<Vec2>,
    /// The member each node belongs to (layout `team`): a member observes only its own.
    owners: Option<Vec<usize>>,
    /// Each action's safety (layout `team`, whose clearances are the shield's).
    safety: Vec<ActionSafety>,
}

impl Observer {
    /// Empty scratch space.
    pub fn new() -> Self {
        Self::default()
    }

    /// The member each node of the mission belongs to (indexed like the world's nodes), or
    /// `None` for every node to every member. Only the `team` layout reads it: a member's
    /// node slots then hold the nearest active nodes of its own share.
    pub fn set_owners(&mut self, owners: Option<Vec<usize>>) {
        self.owners = owners;
    }

    /// Whether `member` observes node `i` under `layout`.
    fn observes_node(&self, layout: ObservationLayout, member: usize, i: usize) -> bool {
        match (&self.owners, layout) {
            (Some(owners), ObservationLayout::Team) => owners.get(i).is_none_or(|&m| m == member),
            _ => true,
        }
    }

    /// Writes the raw (unstandardised) observation of `world` into `out`, which is resized to
    /// [`observation_len`] (the `flagged` layout's flags cover the world's action set).
    pub fn observe(&mut self, world: &World, out: &mut Vec<f32>) {
        self.observe_with_noise(world, SensingNoise::default(), None, out);
    }

    /// As [`Observer::observe`], with sensing noise drawn from `rng` (ignored when `noise`
    /// is inactive or `rng` is `None`).
    pub fn observe_with_noise(
        &mut self,
        world: &World,
        noise: SensingNoise,
        rng: Option<&mut WorldRng>,
        out: &mut Vec<f32>,
    ) {
        self.observe_as(world, &world.config().sensing, noise, rng, out);
    }

    /// As [`Observer::observe_with_noise`], with the sensing config `cfg` instead of the
    /// world's (a learned policy observes as it was trained, whatever the world's config).
    pub fn observe_as(
        &mut self,
        world: &World,
        cfg: &SensingConfig,
        noise: SensingNoise,
        rng: Option<&mut WorldRng>,
        out: &mut Vec<f32>,
    ) {
        self.observe_member(world, world.viewer(), cfg, noise, rng, out);
    }

    /// As [`Observer::observe_as`] (which observes from the viewed member's view,
    /// [`World::view_as`]), from team member `member`'s view (0: the typical UAV): its
    /// airborne team mates are sensed UAVs like the other UAVs (SPEC.md, "Teams"), listed after
    /// them, so a team of one observes as ever.
    pub fn observe_member(
        &mut self,
        world: &World,
        member: usize,
        cfg: &SensingConfig,
        noise: SensingNoise,
        mut rng: Option<&mut WorldRng>,
        out: &mut Vec<f32>,
    ) {
        out.clear();
        let uav = &world.team()[member].uav;
        let n_others = world.others().len();
        // A sensed UAV by index: the other UAVs, then the team's members.
        let sensed_uav = |j: usize| -> (Vec2, Vec2, f64) {
            if j < n_others {
                let o = &world.others()[j];
                (o.position, o.velocity, o.radius)
            } else {
                let m = &world.team()[j - n_others].uav;
                (m.position, m.velocity, m.radius)
            }
        };
        let p = uav.position;
        let to_goal = uav.destination - p;
        let theta_r = angle_of(to_goal);
        let Vec2 { x: cos_t, y: sin_t } = unit(theta_r);
        let mut push = |x: f64| out.push(x as f32);

        // Own block.
        let v = to_frame(uav.velocity, cos_t, sin_t);
        let g = to_frame(to_goal, cos_t, sin_t);
        for x in [
            v.x,
            v.y,
            g.x,
            g.y,
            to_goal.length(),
            angle_of(g),
            uav.radius,
            uav.max_speed,
            wrap_angle(uav.heading - theta_r),
        ] {
            push(x);
        }

        // Nearest sensed UAVs.
        self.near.clear();
        for (j, o) in world.others().iter().enumerate() {
            let d = (o.position - p).length();
            if cfg.sense_others && d <= cfg.radius {
                self.near.push((d, j));
            }
        }
        for (i, m) in world.team().iter().enumerate() {
            let d = (m.uav.position - p).length();
            if i != member && !m.status.arrived && cfg.sense_others && d <= cfg.radius {
                self.near.push((d, n_others + i));
            }
        }
        self.near.sort_by(|a, b| a.0.total_cmp(&b.0));
        // What is sensed of them, nearest first: the neighbour slots' UAVs, and with
        // `guarded-all` every other sensed one after them (noise drawn in that order).
        let noisy = noise.is_active();
        let sensed = if cfg.layout.clears_all_sensed() {
            self.near.len()
        } else {
            self.near.len().min(cfg.max_neighbors)
        };
        self.sensed.clear();
        for &(_, j) in &self.near[..sensed] {
            let (mut op, mut ov, radius) = sensed_uav(j);
            if noisy && let Some(r) = rng.as_deref_mut() {
                op += uniform_vec(r, noise.position);
                ov += uniform_vec(r, noise.velocity);
            }
            self.sensed.push((op, ov, radius));
        }
        for slot in 0..cfg.max_neighbors {
            match self.sensed.get(slot) {
                Some(&(op, ov, radius)) => {
                    let rp = to_frame(op - p, cos_t, sin_t);
                    let rv = to_frame(ov, cos_t, sin_t);
                    for x in [rp.x, rp.y, rv.x, rv.y, rp.length(), angle_of(rp), radius] {
                        push(x);
                    }
                }
                None => (0..PER_NEIGHBOR).for_each(|_| push(0.0)),
            }
        }

        // Nearest active nodes, with received power and link indicator.
        let radio = world.radio();
        self.powers.clear();
        self.near.clear();
        for (i, n) in world.nodes().iter().enumerate() {
            let d2 = (n.position - p).length_squared();
            self.powers.push(if n.is_active() {
                radio.received_power(d2)
            } else {
                0.0
            });
            if n.is_active() && self.observes_node(cfg.layout, member, i) {
                self.near.push((d2, i));
            }
        }
        self.near.sort_by(|a, b| a.0.total_cmp(&b.0));
        for slot in 0..cfg.max_nodes {
            match self.near.get(slot) {
                Some(&(_, i)) => {
                    let n = &world.nodes()[i];
                    let rp = to_frame(n.position - p, cos_t, sin_t);
                    let power = match cfg.power_scale {
                        PowerScale::Watts => self.powers[i],
                        PowerScale::Dbm => linear_to_db(self.powers[i] / 1e-3),
                    };
                    let link = if radio.link_indicator(&self.powers, i) {
                        1.0
                    } else {
                        0.0
                    };
                    for x in [
                        rp.x,
                        rp.y,
                        rp.length(),
                        angle_of(rp),
                        n.remaining,
                        power,
                        link,
                    ] {
                        push(x);
                    }
                }
                None => (0..PER_NODE).for_each(|_| push(0.0)),
            }
        }

        push(world.time_left_s());

        if cfg.layout != ObservationLayout::Paper {
            let area = world.area();
            for k in 0..cfg.rays {
                let dir = unit(theta_r + k as f64 * std::f64::consts::TAU / cfg.rays as f64);
                let mut d = area.exit_distance(p, dir);
                for z in world.zones() {
                    if let Some(t) = z.ray_distance(p, dir) {
                        d = d.min(t);
                    }
                }
                push(d.min(cfg.ray_cap));
            }
            let rel = (p - area.min) / area.size();
            push(rel.x);
            push(rel.y);
        }

        if cfg.layout == ObservationLayout::Team {
            // The shield's own tests, once: each action's zone test, then its closing clearance
            // to the sensed UAVs and to every airborne mate, which may stop or fly off at full
            // speed (true positions).
            assess_member(world, member, &mut self.safety);
            for s in &self.safety {
                push(if s.enters_zone { 1.0 } else { 0.0 });
            }
            for s in &self.safety {
                push(if cfg.sense_others {
                    s.closing_clearance.min(cfg.radius)
                } else {
                    cfg.radius
                });
            }
            return;
        }
        if cfg.layout.has_zone_flags() {
            self.velocities.clear();
            self.velocities.extend(
                world
                    .actions()
                    .actions()
                    .iter()
                    .map(|a| a.velocity(uav.heading)),
            );
            for &v in &self.velocities {
                push(if step_enters_zone_for(world, uav, v) {
                    1.0
                } else {
                    0.0
                });
            }
        }
        if cfg.layout.has_clearances() {
            let dt = world.config().world.dt;
            for &v in &self.velocities {
                let mut clearance = cfg.radius;
                for &(op, ov, radius) in &self.sensed {
                    let (d, _) = closest_approach(op - p, ov - v, dt);
                    clearance = clearance.min(d - uav.radius - radius);
                }
                push(clearance);
            }
        }
    }
}

fn uniform_vec(rng: &mut WorldRng, u: f64) -> Vec2 {
    if u > 0.0 {
        Vec2::new(rng.random_range(-u..=u), rng.random_range(-u..=u))
    } else {
        Vec2::ZERO
    }
}

#[cfg(test)]
mod team_tests;
#[cfg(test)]
mod tests;
