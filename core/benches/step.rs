//! Hot paths of the simulation. Run with `cargo bench -p uav-core --bench step`.
//!
//! - `env_step_j20`: one environment step with 20 other UAVs (ORCA + radio + reward) followed
//!   by the observation, mid-episode, in each world of other UAVs: `calibrated` (the default,
//!   five ORCA sub-steps a step) and `non-cooperative` (one). Every iteration steps a copy of
//!   the same world, so the branch predictor learns its pattern; `env_step_j20_varied` steps
//!   the next of 400 worlds met along 40 missions instead, as an evaluation meets them.
//! - `team_step_j20`: one step of a harvesting team of K = 1, 2 or 4 members (each flying the
//!   same action) with 20 other UAVs, mid-episode, in the calibrated world (no observation:
//!   the cost of the world itself; SPEC.md, "Teams").
//! - `orca_agents`: ORCA new velocities for every agent of a crowd of 20 or 100.
//! - `observation`: building the 59-float state with 20 other UAVs around.
//! - `decision/*`: the shipped d3qn-s1 policy on the 1000 states it meets flying J = 20
//!   missions, one decision per iteration: `decide` (observation, standardisation, forward
//!   pass, argmax), `observe` (the first half), `forward` (the second: the packed forward
//!   pass and argmax) and `forward_chained` (the same network layer by layer through
//!   `Dense::forward`, the forward pass before packing, for comparison); `forward_batch16`:
//!   16 decisions' forward passes and argmaxes at once (`QNet::forward_batch`, what lockstep
//!   evaluation runs), per batch of 16 with the rate per decision.

use divan::{Bencher, black_box};
use uav_core::config::{EnvConfig, GeneratorConfig, OthersPreset, Range};
use uav_core::decisions::DecisionWorkload;
use uav_core::observation::Observer;
use uav_core::orca::{AgentState, Obstacles, Orca, OrcaParams};
use uav_core::qnet::{PolicyFile, QPolicy, argmax};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::{Vec2, World};

fn main() {
    divan::main();
}

/// A world with `j` other UAVs, 10 steps into the episode.
fn busy_world(j: u32, preset: OthersPreset) -> World {
    let g = GeneratorConfig {
        others: Range::new(j, j),
        nodes: Range::new(8, 8),
        ..GeneratorConfig::default()
    };
    let s = generate(&g, &mut stream(42, 0)).unwrap();
    let cfg = EnvConfig {
        others: preset.config(),
        ..EnvConfig::default()
    };
    let mut w = World::new(&cfg, &s).unwrap();
    for _ in 0..10 {
        w.step(31);
    }
    w
}

#[divan::bench(args = ["calibrated", "non-cooperative"])]
fn env_step_j20(bencher: Bencher, preset: &str) {
    let world = busy_world(20, preset.parse().unwrap());
    let mut obs = Observer::new();
    let mut out = Vec::with_capacity(64);
    bencher.with_inputs(|| world.clone()).bench_local_refs(|w| {
        let o = w.step(black_box(31));
        obs.observe(w, &mut out);
        black_box((o, &out));
    });
}

/// The worlds with 20 other UAVs at every 2nd of the first 20 steps of 40 missions: 400 (a
/// mission that ended sooner would give fewer, none stepped after its end).
fn varied_worlds(preset: OthersPreset) -> Vec<World> {
    let g = GeneratorConfig {
        others: Range::new(20, 20),
        nodes: Range::new(8, 8),
        ..GeneratorConfig::default()
    };
    let cfg = EnvConfig {
        others: preset.config(),
        ..EnvConfig::default()
    };
    let mut worlds = Vec::new();
    for m in 0..40 {
        let s = generate(&g, &mut stream(43, m)).unwrap();
        let mut w = World::new(&cfg, &s).unwrap();
        for k in 0..20 {
            if w.status().done {
                break;
            }
            if k % 2 == 0 {
                worlds.push(w.clone());
            }
            w.step(31);
        }
    }
    worlds
}

#[divan::bench(args = ["calibrated", "non-cooperative"])]
fn env_step_j20_varied(bencher: Bencher, preset: &str) {
    let worlds = varied_worlds(preset.parse().unwrap());
    let mut obs = Observer::new();
    let mut out = Vec::with_capacity(64);
    let mut k = 0;
    bencher
        .with_inputs(|| {
            k = (k + 1) % worlds.len();
            worlds[k].clone()
        })
        .bench_local_refs(|w| {
            let o = w.step(black_box(31));
            obs.observe(w, &mut out);
            black_box((o, &out));
        });
}

/// A team of `k` members with 20 other UAVs on the fixed map, 10 steps into the mission:
/// starts 12 apart up the left edge, destinations 12 apart down the right.
fn team_world(k: usize) -> World {
    let g = GeneratorConfig {
        others: Range::new(20, 20),
        nodes: Range::new(8, 8),
        ..GeneratorConfig::default()
    };
    let mut s = generate(&g, &mut stream(42, 0)).unwrap();
    s.uav.start = Vec2::new(3.0, 3.0);
    s.uav.destination = Vec2::new(97.0, 97.0);
    for i in 1..k {
        let mut m = s.uav.clone();
        m.start = Vec2::new(3.0, 3.0 + 6.0 * i as f64);
        m.destination = Vec2::new(97.0, 97.0 - 6.0 * i as f64);
        s.mates.push(m);
    }
    let mut w = World::new_team(&EnvConfig::default(), &s).unwrap();
    let actions = vec![31; k];
    for _ in 0..10 {
        w.step_team(&actions);
    }
    assert!(!w.status().done);
    w
}

#[divan::bench(args = [1, 2, 4])]
fn team_step_j20(bencher: Bencher, k: usize) {
    let world = team_world(k);
    let actions = vec![31; k];
    bencher
        .with_inputs(|| world.clone())
        .bench_local_refs(|w| black_box(w.step_team(black_box(&actions)).len()));
}

#[divan::bench(args = [20, 100])]
fn orca_agents(bencher: Bencher, n: usize) {
    // A crowd in a 60 × 60 square (100 agents: as dense as J = 20 in the 100 × 100 area,
    // ×3), with the default map's two zones.
    let mut rng = stream(7, n as u64);
    use rand::RngExt;
    let side = 60.0 * (n as f64 / 20.0).sqrt();
    let agents: Vec<AgentState> = (0..n)
        .map(|_| AgentState {
            position: Vec2::new(rng.random_range(0.0..side), rng.random_range(0.0..side)),
            velocity: Vec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)),
            radius: rng.random_range(0.5..1.5),
            max_speed: 5.0,
            pref_velocity: Vec2::new(rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0)),
            margin: 0.0,
        })
        .collect();
    let zones = uav_core::config::default_no_fly_zones();
    let obstacles = Obstacles::from_polygons(
        zones
            .iter()
            .map(|z| z.vertices())
            .collect::<Vec<_>>()
            .iter()
            .map(|v| v.as_slice()),
    );
    let params = OrcaParams {
        neighbor_dist: 10.0,
        max_neighbors: 10,
        time_horizon: 5.0,
        time_horizon_obst: 5.0,
        time_step: 1.0,
    };
    let mut orca = Orca::new();
    let mut out = Vec::with_capacity(n);
    bencher
        .counter(divan::counter::ItemsCount::new(n))
        .bench_local(|| {
            orca.new_velocities(black_box(&agents), n, &obstacles, &params, &mut out);
            black_box(&out);
        });
}

#[divan::bench]
fn observation(bencher: Bencher) {
    let world = busy_world(20, OthersPreset::Calibrated);
    let mut obs = Observer::new();
    let mut out = Vec::with_capacity(64);
    bencher.bench_local(|| {
        obs.observe(black_box(&world), &mut out);
        black_box(&out);
    });
}

mod decision {
    use super::*;

    /// The shipped policy and the 1000 states it meets flying J = 20 missions, with their
    /// standardised observations.
    fn workload() -> (QPolicy, DecisionWorkload, Vec<f32>) {
        let file = PolicyFile::from_json(include_str!("../../docs/training/d3qn-s1/policy.json"))
            .expect("the shipped policy loads");
        let mut policy = QPolicy::from_file(&file).unwrap();
        let g = GeneratorConfig {
            others: Range::new(20, 20),
            ..GeneratorConfig::default()
        };
        let scenarios: Vec<_> = (0..20)
            .map(|i| generate(&g, &mut stream(42, i)).unwrap())
            .collect();
        let env = policy.env().clone();
        let w = DecisionWorkload::record(&env, &scenarios, &mut policy, 1000).unwrap();
        let mut obs = Vec::new();
        w.observe(&mut policy, &mut obs);
        (policy, w, obs)
    }

    #[divan::bench]
    fn decide(bencher: Bencher) {
        let (mut policy, w, _) = workload();
        let mut k = 0;
        bencher.bench_local(|| {
            k = (k + 1) % w.len();
            black_box(uav_core::policy::Policy::act(&mut policy, &w.states()[k]))
        });
    }

    #[divan::bench]
    fn observe(bencher: Bencher) {
        let (mut policy, w, _) = workload();
        let mut k = 0;
        bencher.bench_local(|| {
            k = (k + 1) % w.len();
            black_box(policy.observe(&w.states()[k])[0])
        });
    }

    #[divan::bench]
    fn forward(bencher: Bencher) {
        let (mut policy, w, obs) = workload();
        let n = policy.net().inputs();
        let mut k = 0;
        bencher.bench_local(|| {
            k = (k + 1) % w.len();
            black_box(argmax(policy.q_of(&obs[k * n..(k + 1) * n])))
        });
    }

    /// Decisions a batched forward pass takes at once in the benchmark below.
    const BATCH: usize = 16;

    #[divan::bench]
    fn forward_batch16(bencher: Bencher) {
        let (policy, w, obs) = workload();
        let net = policy.net();
        let (n, m) = (net.inputs(), net.outputs());
        let mut scratch = uav_core::qnet::BatchScratch::default();
        let mut qs = vec![0.0; BATCH * m];
        let batches = w.len() / BATCH;
        let mut k = 0;
        bencher
            .counter(divan::counter::ItemsCount::new(BATCH))
            .bench_local(|| {
                k = (k + 1) % batches;
                let xs = &obs[k * BATCH * n..(k + 1) * BATCH * n];
                net.forward_batch(xs, &mut scratch, &mut qs);
                black_box(qs.chunks_exact(m).map(argmax).sum::<usize>())
            });
    }

    #[divan::bench]
    fn forward_chained(bencher: Bencher) {
        let (policy, w, obs) = workload();
        let net = policy.net();
        let n = net.inputs();
        let mut scratch = uav_core::qnet::Scratch::default();
        let mut q = vec![0.0; net.outputs()];
        let mut k = 0;
        bencher.bench_local(|| {
            k = (k + 1) % w.len();
            net.forward_chained(&obs[k * n..(k + 1) * n], &mut scratch, &mut q);
            black_box(argmax(&q))
        });
    }
}
