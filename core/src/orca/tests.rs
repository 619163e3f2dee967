use super::*;
use crate::geometry::{Vec2, dist_sq_point_segment};
use crate::rng::WorldRng;
use rand::{RngExt, SeedableRng};

const PARAMS: OrcaParams = OrcaParams {
    neighbor_dist: 15.0,
    max_neighbors: 10,
    time_horizon: 10.0,
    time_horizon_obst: 10.0,
    time_step: 0.25,
};

/// A minimal RVO2-style simulator: preferred velocity towards the goal (clamped to 1 s of
/// travel), a tiny seeded perturbation, ORCA, then Euler integration. Returns the minimum
/// pairwise clearance seen and the final positions.
struct Sim {
    agents: Vec<AgentState>,
    goals: Vec<Vec2>,
    obstacles: Obstacles,
    routes: Option<(crate::roadmap::Roadmap, Vec<Vec<Vec2>>)>,
    orca: Orca,
    rng: WorldRng,
    min_clearance: f64,
}

impl Sim {
    fn new(
        starts: &[Vec2],
        goals: &[Vec2],
        radius: f64,
        max_speed: f64,
        obstacles: Obstacles,
    ) -> Self {
        let agents = starts
            .iter()
            .map(|&p| AgentState {
                position: p,
                velocity: Vec2::ZERO,
                radius,
                max_speed,
                pref_velocity: Vec2::ZERO,
                margin: 0.0,
            })
            .collect();
        Self {
            agents,
            goals: goals.to_vec(),
            obstacles,
            routes: None,
            orca: Orca::new(),
            rng: WorldRng::seed_from_u64(3),
            min_clearance: f64::INFINITY,
        }
    }

    fn step(&mut self) {
        for (i, (a, g)) in self.agents.iter_mut().zip(&self.goals).enumerate() {
            let mut g = *g;
            if let Some((_, routes)) = &mut self.routes {
                let route = &mut routes[i];
                while route.len() > 1 && (route[0] - a.position).length() < 1.0 {
                    route.remove(0);
                }
                g = route[0];
            }
            let to_goal = g - a.position;
            let pref = if to_goal.length_squared() > 1.0 {
                to_goal.normalize()
            } else {
                to_goal
            };
            let angle: f64 = self.rng.random::<f64>() * std::f64::consts::TAU;
            let dist: f64 = self.rng.random::<f64>() * 0.0001;
            a.pref_velocity = pref * a.max_speed.min(1.0) + dist * crate::geometry::unit(angle);
        }
        let mut out = Vec::new();
        let n = self.agents.len();
        self.orca
            .new_velocities(&self.agents, n, &self.obstacles, &PARAMS, &mut out);
        for (a, v) in self.agents.iter_mut().zip(out) {
            assert!(
                v.length() <= a.max_speed * (1.0 + 1e-9),
                "speed {} above max {}",
                v.length(),
                a.max_speed
            );
            a.velocity = v;
            a.position += v * PARAMS.time_step;
        }
        for i in 0..n {
            for j in (i + 1)..n {
                let c = (self.agents[i].position - self.agents[j].position).length()
                    - self.agents[i].radius
                    - self.agents[j].radius;
                self.min_clearance = self.min_clearance.min(c);
            }
        }
    }

    fn reached(&self, tol: f64) -> bool {
        self.agents
            .iter()
            .zip(&self.goals)
            .all(|(a, g)| (a.position - *g).length() < tol)
    }
}

#[test]
fn agents_swapping_across_a_circle_reach_their_goals_without_touching() {
    // A slightly jittered circle: a perfect one deadlocks in RVO2 itself (checked against the
    // C++ library: the agents jam into a ring and stop).
    let n = 24;
    let mut jitter = WorldRng::seed_from_u64(5);
    let starts: Vec<Vec2> = (0..n)
        .map(|i| {
            let angle =
                i as f64 * std::f64::consts::TAU / n as f64 + jitter.random_range(-0.05..0.05);
            (30.0 + jitter.random_range(-1.0..1.0)) * crate::geometry::unit(angle)
        })
        .collect();
    let goals: Vec<Vec2> = starts.iter().map(|p| -*p).collect();
    let mut sim = Sim::new(&starts, &goals, 1.5, 2.0, Obstacles::new());
    let mut steps = 0;
    while !sim.reached(0.5) {
        sim.step();
        steps += 1;
        assert!(steps < 2000, "agents did not reach their goals");
    }
    // RVO2 guarantees collision-free motion up to a small numerical tolerance.
    assert!(
        sim.min_clearance > -0.05,
        "agents overlapped by {}",
        -sim.min_clearance
    );
}

#[test]
fn two_agents_head_on_pass_each_other() {
    let starts = [Vec2::new(-10.0, 0.0), Vec2::new(10.0, 0.0)];
    let goals = [Vec2::new(10.0, 0.0), Vec2::new(-10.0, 0.0)];
    let mut sim = Sim::new(&starts, &goals, 1.0, 2.0, Obstacles::new());
    for _ in 0..400 {
        sim.step();
    }
    assert!(sim.reached(0.5));
    assert!(sim.min_clearance > -0.01, "overlap {}", -sim.min_clearance);
}

#[test]
fn agents_stop_at_an_obstacle_face_without_a_roadmap() {
    // ORCA is local: heading straight into a block, agents halt at its face (RVO2 does the
    // same, checked against the C++ library), and never enter it.
    let block = [
        Vec2::new(-5.0, -5.0),
        Vec2::new(5.0, -5.0),
        Vec2::new(5.0, 5.0),
        Vec2::new(-5.0, 5.0),
    ];
    let obstacles = Obstacles::from_polygons([&block[..]]);
    let mut sim = Sim::new(
        &[Vec2::new(-20.0, 0.3)],
        &[Vec2::new(20.0, 0.3)],
        1.0,
        2.0,
        obstacles,
    );
    for _ in 0..600 {
        sim.step();
    }
    let p = sim.agents[0].position;
    assert!((p.x - -6.0).abs() < 0.05 && (p.y - 0.3).abs() < 0.05, "{p}");
}

#[test]
fn agents_route_around_an_obstacle() {
    // A 10 × 10 block between the agents and their goals; a roadmap gives the detour.
    let block = [
        Vec2::new(-5.0, -5.0),
        Vec2::new(5.0, -5.0),
        Vec2::new(5.0, 5.0),
        Vec2::new(-5.0, 5.0),
    ];
    let zone = crate::geometry::Zone::Rect(crate::geometry::Rect::new(block[0], block[2]));
    let obstacles = Obstacles::from_polygons([&block[..]]);
    let starts = [
        Vec2::new(-20.0, 0.3),
        Vec2::new(-20.0, -3.0),
        Vec2::new(20.0, 2.0),
    ];
    let goals = [
        Vec2::new(20.0, 0.3),
        Vec2::new(20.0, -3.0),
        Vec2::new(-20.0, 2.0),
    ];
    let mut sim = Sim::new(&starts, &goals, 1.0, 2.0, obstacles);
    let area = crate::geometry::Rect::new(Vec2::splat(-50.0), Vec2::splat(50.0));
    let map = crate::roadmap::Roadmap::new(&[zone], &area, 2.0);
    let routes = starts
        .iter()
        .zip(&goals)
        .map(|(s, g)| map.plan(*s, *g))
        .collect();
    sim.routes = Some((map, routes));
    let mut steps = 0;
    while !sim.reached(0.5) {
        sim.step();
        for a in &sim.agents {
            // The disc never enters the block (small numerical slack).
            let d = (0..4)
                .map(|k| dist_sq_point_segment(block[k], block[(k + 1) % 4], a.position).sqrt())
                .fold(f64::INFINITY, f64::min);
            let inside = a.position.x.abs() < 5.0 && a.position.y.abs() < 5.0;
            assert!(
                !inside && d > a.radius - 0.05,
                "agent at {} hit the obstacle (edge distance {d})",
                a.position
            );
        }
        steps += 1;
        assert!(steps < 3000, "agents did not get around the obstacle");
    }
}

#[test]
fn agent_lines_are_reciprocal_halves() {
    // Two agents approaching head-on: each takes half of the needed change, in mirror image.
    let a = AgentState {
        position: Vec2::new(-2.0, 0.0),
        velocity: Vec2::new(1.0, 0.0),
        radius: 0.5,
        max_speed: 2.0,
        pref_velocity: Vec2::new(1.0, 0.0),
        margin: 0.0,
    };
    let b = AgentState {
        position: Vec2::new(2.0, 0.0),
        velocity: Vec2::new(-1.0, 0.0),
        radius: 0.5,
        max_speed: 2.0,
        pref_velocity: Vec2::new(-1.0, 0.0),
        margin: 0.0,
    };
    let agents = [a, b];
    let mut orca = Orca::new();
    let va = orca.new_velocity(0, &agents, &Obstacles::new(), &PARAMS);
    let vb = orca.new_velocity(1, &agents, &Obstacles::new(), &PARAMS);
    assert!((va + vb).length() < 1e-9, "not mirror images: {va} {vb}");
    assert!(va != a.pref_velocity, "no avoidance happened");
    // The new relative velocity lies on the boundary of the velocity obstacle for τ = 10.
    let rel_v = va - vb;
    let rel_p = b.position - a.position;
    let (dmin, _) = crate::geometry::closest_approach(rel_p, -rel_v, PARAMS.time_horizon);
    assert!((dmin - 1.0).abs() < 1e-6, "closest approach {dmin}");
}

#[test]
fn no_neighbours_means_the_clamped_preferred_velocity() {
    let a = AgentState {
        position: Vec2::ZERO,
        velocity: Vec2::ZERO,
        radius: 1.0,
        max_speed: 2.0,
        pref_velocity: Vec2::new(3.0, 4.0),
        margin: 0.0,
    };
    let far = AgentState {
        position: Vec2::new(100.0, 0.0),
        ..a
    };
    let v = Orca::new().new_velocity(0, &[a, far], &Obstacles::new(), &PARAMS);
    assert!((v - Vec2::new(1.2, 1.6)).length() < 1e-12);
}

#[test]
fn max_neighbours_keeps_the_nearest() {
    let params = OrcaParams {
        max_neighbors: 2,
        ..PARAMS
    };
    let me = AgentState {
        position: Vec2::ZERO,
        velocity: Vec2::ZERO,
        radius: 0.5,
        max_speed: 1.0,
        pref_velocity: Vec2::ZERO,
        margin: 0.0,
    };
    let at = |x: f64| AgentState {
        position: Vec2::new(x, 0.0),
        ..me
    };
    let agents = [me, at(5.0), at(2.0), at(4.0), at(3.0)];
    let mut orca = Orca::new();
    orca.find_neighbors(0, &agents, &Obstacles::new(), &params, Among::All);
    assert_eq!(
        orca.agent_neighbors.iter().map(|n| n.1).collect::<Vec<_>>(),
        vec![2, 4]
    );
}

#[test]
fn coincident_agents_get_a_finite_velocity() {
    let a = AgentState {
        position: Vec2::ZERO,
        velocity: Vec2::ZERO,
        radius: 1.0,
        max_speed: 2.0,
        pref_velocity: Vec2::X,
        margin: 0.0,
    };
    let v = Orca::new().new_velocity(0, &[a, a], &Obstacles::new(), &PARAMS);
    assert!(v.is_finite() && v.length() <= 2.0 + 1e-9);
}

/// An agent somewhere in a 100 m square, with random velocity, radius, speed bound and
/// preferred velocity (no margin).
fn random_agent(rng: &mut WorldRng) -> AgentState {
    AgentState {
        position: Vec2::new(rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)),
        velocity: Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)),
        radius: rng.random_range(0.5..1.5),
        max_speed: rng.random_range(0.5..5.0),
        pref_velocity: Vec2::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0)),
        margin: 0.0,
    }
}

#[test]
fn random_crowds_never_exceed_max_speed() {
    let mut rng = WorldRng::seed_from_u64(11);
    let block = [
        Vec2::new(40.0, 40.0),
        Vec2::new(60.0, 40.0),
        Vec2::new(50.0, 60.0),
    ];
    let obstacles = Obstacles::from_polygons([&block[..]]);
    let mut orca = Orca::new();
    for _ in 0..200 {
        let n = rng.random_range(2..30);
        let agents: Vec<AgentState> = (0..n).map(|_| random_agent(&mut rng)).collect();
        let mut out = Vec::new();
        orca.new_velocities(&agents, n, &obstacles, &PARAMS, &mut out);
        for (a, v) in agents.iter().zip(&out) {
            assert!(v.is_finite());
            assert!(
                v.length() <= a.max_speed * (1.0 + 1e-9),
                "{} > {}",
                v.length(),
                a.max_speed
            );
        }
    }
}

#[test]
fn obstacle_neighbours_skipping_far_polygons_list_what_every_edge_would() {
    // The bounding-box test must never drop an edge: compare with the edge-by-edge rule.
    let zones = crate::config::default_no_fly_zones();
    let polys: Vec<Vec<Vec2>> = zones.iter().map(|z| z.vertices()).collect();
    let obstacles = Obstacles::from_polygons(polys.iter().map(|v| v.as_slice()));
    let mut rng = crate::rng::stream(5, 0);
    let mut out = Vec::new();
    for _ in 0..5000 {
        let p = Vec2::new(
            rng.random_range(-20.0..120.0),
            rng.random_range(-20.0..120.0),
        );
        let range: f64 = rng.random_range(0.5..40.0);
        let range_sq = range * range;
        obstacles.neighbors(p, range_sq, &mut out);
        let mut want: Vec<(f64, usize)> = Vec::new();
        for (i, v) in obstacles.vertices().iter().enumerate() {
            let next = obstacles.vertex(v.next).point;
            let side = left_of(v.point, next, p);
            if side >= 0.0 || side * side / (next - v.point).length_squared() >= range_sq {
                continue;
            }
            let d = dist_sq_point_segment(v.point, next, p);
            if d < range_sq {
                want.push((d, i));
            }
        }
        want.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(out, want, "at {p} within {range}");
    }
}

/// Flies a random crowd (the default zones as obstacles) for `substeps` sub-steps of `h`,
/// each agent's neighbours looked for among candidates listed at the first sub-step
/// (`reach` a factor on each agent's speed bound times the whole step) or among all.
fn fly_crowd(seed: u64, substeps: usize, reach: Option<f64>) -> (Vec<Vec2>, usize) {
    let zones = crate::config::default_no_fly_zones();
    let polys: Vec<Vec<Vec2>> = zones.iter().map(|z| z.vertices()).collect();
    let obstacles = Obstacles::from_polygons(polys.iter().map(|v| v.as_slice()));
    let mut rng = crate::rng::stream(seed, 0);
    let n = rng.random_range(2..40);
    let mut agents: Vec<AgentState> = (0..n)
        .map(|_| {
            let mut a = random_agent(&mut rng);
            a.margin = rng.random_range(0.0..1.0);
            a
        })
        .collect();
    let params = OrcaParams {
        neighbor_dist: 10.0,
        max_neighbors: rng.random_range(1..12),
        time_horizon: 5.0,
        time_horizon_obst: 5.0,
        time_step: 0.2,
    };
    let mut orca = Orca::new();
    let mut candidates = NeighborCandidates::new();
    let mut out = Vec::new();
    let mut trail = Vec::new();
    let step = substeps as f64 * params.time_step;
    for k in 0..substeps {
        match reach {
            Some(factor) => {
                if k == 0 {
                    let r: Vec<f64> = agents.iter().map(|a| factor * a.max_speed * step).collect();
                    candidates.plan(&agents, n, &r, &params);
                }
                orca.new_velocities_among(&agents, n, &obstacles, &params, &candidates, &mut out);
            }
            None => orca.new_velocities(&agents, n, &obstacles, &params, &mut out),
        }
        for (a, &v) in agents.iter_mut().zip(&out) {
            a.velocity = v;
            a.position += v * params.time_step;
            trail.push(v);
        }
    }
    (trail, candidates.agents_of(0).count())
}

#[test]
fn candidates_give_the_full_scans_velocities_bit_for_bit() {
    let mut listed = 0;
    for seed in 0..300 {
        let (full, _) = fly_crowd(seed, 5, None);
        let (among, n_candidates) = fly_crowd(seed, 5, Some(1.01));
        assert_eq!(
            full.iter()
                .map(|v| v.to_array().map(f64::to_bits))
                .collect::<Vec<_>>(),
            among
                .iter()
                .map(|v| v.to_array().map(f64::to_bits))
                .collect::<Vec<_>>(),
            "crowd {seed}"
        );
        listed += n_candidates;
    }
    // The candidates are a real cut: agent 0 lists fewer than all the others on average.
    assert!(
        listed < 300 * 10,
        "{listed} candidates for agent 0 over 300 crowds"
    );
}

#[test]
fn candidates_too_short_a_reach_fall_back_to_the_full_scan() {
    // A reach of a tenth of the speed bound is broken by the agents that fly at speed: those
    // sub-steps scan everything, so the velocities still match.
    for seed in 0..100 {
        let (full, _) = fly_crowd(seed, 5, None);
        let (among, _) = fly_crowd(seed, 5, Some(0.1));
        assert_eq!(full, among, "crowd {seed}");
    }
}

#[test]
fn candidates_hold_only_for_agents_within_their_reach() {
    let agent = |x: f64| AgentState {
        position: Vec2::new(x, 0.0),
        velocity: Vec2::ZERO,
        radius: 1.0,
        max_speed: 1.0,
        pref_velocity: Vec2::ZERO,
        margin: 0.0,
    };
    let mut agents = vec![agent(0.0), agent(30.0), agent(48.0)];
    let mut c = NeighborCandidates::new();
    c.plan(&agents, 2, &[1.0, 1.0, 2.0], &PARAMS);
    // Range 15 + reaches: 0 and 30 are 30 apart (> 17: no); 30 and 48 are 18 apart, the limit
    // itself, which is kept (only pairs surely beyond it are dropped).
    assert_eq!(c.agents_of(0).count(), 0);
    assert_eq!(c.agents_of(1).collect::<Vec<_>>(), vec![2]);
    assert!(c.covers(&agents));
    agents[2].position.x += 2.0;
    assert!(c.covers(&agents));
    agents[2].position.x += 0.01;
    assert!(!c.covers(&agents));
    assert!(!c.covers(&agents[..2]));
}

#[test]
fn agents_picked_within_range_first_give_the_full_scans_neighbours_bit_for_bit() {
    // Crowds of 1 to 80 agents (the pick serves up to 64), in squares of 20 m to 20 km, some
    // agents stacked on others, exactly the neighbour distance or just within it from another,
    // or at a NaN or infinite position (which the full scan offers RVO2's test as it would any
    // other), some with a NaN neighbour distance, each agent's list checked against the plain
    // scan of every agent.
    let mut rng = WorldRng::seed_from_u64(23);
    let mut orca = Orca::new();
    let mut want = Vec::new();
    let key = |l: &[(f64, usize)]| l.iter().map(|&(d, j)| (d.to_bits(), j)).collect::<Vec<_>>();
    let mut listed = 0;
    for crowd in 0..600 {
        let n = rng.random_range(1..80);
        let side = [20.0, 100.0, 300.0, 20_000.0][crowd % 4];
        let params = OrcaParams {
            neighbor_dist: rng.random_range(0.5..20.0),
            max_neighbors: rng.random_range(1..12),
            ..PARAMS
        };
        let d = params.neighbor_dist;
        let params = OrcaParams {
            neighbor_dist: if crowd % 11 == 0 { f64::NAN } else { d },
            ..params
        };
        let mut agents: Vec<AgentState> = (0..n)
            .map(|_| {
                let mut a = random_agent(&mut rng);
                a.position = Vec2::new(rng.random_range(0.0..side), rng.random_range(0.0..side));
                a
            })
            .collect();
        for k in 1..n {
            let p = agents[k - 1].position;
            agents[k].position = match rng.random_range(0..12) {
                0 => p,
                1 => p + Vec2::new(d, 0.0),
                2 => p + Vec2::new(0.0, d * (1.0 - 1e-12)),
                3 if crowd % 5 == 0 => Vec2::new(f64::NAN, p.y),
                4 if crowd % 7 == 0 => Vec2::new(p.x, f64::INFINITY),
                _ => agents[k].position,
            };
        }
        for i in 0..n {
            let among = orca.among_for(i, &agents, &params);
            orca.find_neighbors(i, &agents, &Obstacles::new(), &params, among);
            want.clear();
            let range_sq = params.neighbor_dist * params.neighbor_dist;
            scan_all(
                i,
                &agents,
                agents[i].position,
                params.max_neighbors,
                range_sq,
                &mut want,
            );
            assert_eq!(
                key(&orca.agent_neighbors),
                key(&want),
                "crowd {crowd}, agent {i}"
            );
            listed += want.len();
        }
    }
    assert!(listed > 1000, "only {listed} neighbours in all");
}

#[test]
fn the_pick_four_at_a_time_gives_the_bits_of_one_at_a_time() {
    // Up to 64 agents (every length of a last quad), stacked, at a range of exactly some
    // agent's squared distance, at NaN or infinite positions, with ranges of 0, ∞ and NaN: for
    // each agent asking, the scalar pick against its definition, the AVX pick (where the CPU
    // has it) against both.
    let mut rng = WorldRng::seed_from_u64(29);
    let (mut vectorised, mut picked, mut nan) = (0, 0, 0);
    let (mut got, mut one_at_a_time) = (Vec::new(), Vec::new());
    for case in 0..3000 {
        let n = case % 65;
        let side = [20.0, 100.0, 20_000.0][case % 3];
        let mut agents: Vec<AgentState> = (0..n).map(|_| random_agent(&mut rng)).collect();
        for a in &mut agents {
            a.position = Vec2::new(rng.random_range(0.0..side), rng.random_range(0.0..side));
        }
        for k in 1..n {
            let p = agents[k - 1].position;
            agents[k].position = match rng.random_range(0..24) {
                0 => p,
                1 if case % 5 == 0 => Vec2::new(f64::NAN, p.y),
                2 if case % 7 == 0 => Vec2::new(p.x, f64::INFINITY),
                3 if case % 9 == 0 => Vec2::new(f64::NEG_INFINITY, p.y),
                _ => agents[k].position,
            };
        }
        let dist_sq = |a: &AgentState, b: &AgentState| (a.position - b.position).length_squared();
        let range_sq = match rng.random_range(0..8) {
            0 if n > 1 => dist_sq(&agents[0], &agents[rng.random_range(1..n)]),
            1 => 0.0,
            2 => f64::INFINITY,
            3 => f64::NAN,
            _ => rng.random_range(0.0..side * side / 4.0),
        };
        let from = rng.random_range(0..=n);
        let who = from..rng.random_range(from..=n);
        let want: Vec<Option<u64>> = agents[who.clone()]
            .iter()
            .map(|me| {
                let nan = range_sq.is_nan() || agents.iter().any(|a| dist_sq(me, a).is_nan());
                (!nan).then(|| {
                    let near = agents
                        .iter()
                        .enumerate()
                        .filter(|(_, a)| dist_sq(me, a) < range_sq);
                    near.fold(0u64, |bits, (j, _)| bits | 1 << j)
                })
            })
            .collect();
        near::within(&agents, who.clone(), range_sq, &mut got);
        assert_eq!(got, want, "case {case}");
        picked += want.iter().flatten().map(|b| b.count_ones()).sum::<u32>();
        nan += want.iter().filter(|w| w.is_none()).count();
        if range_sq.is_nan() {
            continue;
        }
        one_at_a_time.clear();
        near::within_scalar(&agents, who.clone(), range_sq, &mut one_at_a_time);
        assert_eq!(one_at_a_time, want, "case {case}: one at a time");
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            got.clear();
            // SAFETY: the CPU has AVX (just checked).
            #[allow(unsafe_code)]
            unsafe {
                near::avx::within(&agents, who.clone(), range_sq, &mut got);
            }
            assert_eq!(got, want, "case {case}: four at a time");
            vectorised += 1;
        }
    }
    assert!(picked > 50_000, "only {picked} agents picked in all");
    assert!(nan > 1000, "only {nan} agents with a NaN distance or range");
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        assert!(vectorised > 2000, "{vectorised}");
    }
}
