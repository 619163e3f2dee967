//! Shared helpers of the cross-crate tests: the golden episodes whose digests must be the same
//! on every target (native and wasm32) and in every version, unless a change of behaviour is
//! intended and the golden file is regenerated (`UPDATE_GOLDEN=1 cargo test -p skyharvest-tests
//! --test golden`).

pub mod fuzz;

use uav_core::actions::ActionSet;
use uav_core::config::{EnvConfig, GeneratorConfig, OthersPreset, Range, Setting};
use uav_core::digest::episode_digest;
use uav_core::observation::observation_len;
use uav_core::policy::{Policy, PolicyChoice};
use uav_core::qnet::{
    Algo, Dense, FORMAT, FORMAT_VERSION, LayerFile, PolicyFile, QPolicy, Standardizer,
};
use uav_core::rng::WorldRng;
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::trajectory::Outcome;
use uav_core::world::World;

/// One golden episode.
#[derive(Clone, Debug)]
pub struct GoldenCase {
    /// Name in the golden file.
    pub name: String,
    /// Policy flown.
    pub policy: GoldenPolicy,
    /// Setting of the config.
    pub setting: Setting,
    /// The other UAVs' world.
    pub world: OthersPreset,
    /// Generator.
    pub generator: GeneratorConfig,
    /// Seed and episode index of the scenario stream.
    pub seed: u64,
    /// Episode index.
    pub index: u64,
}

/// A policy of a golden case.
#[derive(Clone, Copy, Debug)]
pub enum GoldenPolicy {
    /// A policy that needs no file, by id (`straight`, `waypoints`, `planner`, `planner-hover`).
    Baseline(&'static str),
    /// A 59 → 256 → 256 → 35 network with seeded random weights (exercises the inference path).
    RandomNet(u64),
    /// The same for the `guarded` observation (139 inputs: the per-action zone flags and
    /// clearances).
    RandomGuardedNet(u64),
}

/// A policy file with seeded random weights (and a non-trivial standardisation) for `env`.
pub fn random_policy_file(env: &EnvConfig, seed: u64) -> PolicyFile {
    use uav_core::rng::SeedableRng as _;
    let mut rng = WorldRng::seed_from_u64(seed);
    let obs = observation_len(env);
    let actions = ActionSet::new(&env.motion, env.world.dt).expect("valid actions");
    let sizes = [obs, 256, 256, actions.len()];
    let mut u = move |b: f32| {
        use rand::RngExt;
        rng.random_range(-b..b)
    };
    let layers = sizes
        .windows(2)
        .map(|w| {
            let b = 1.0 / (w[0] as f32).sqrt();
            LayerFile::from_dense(&Dense {
                inputs: w[0],
                outputs: w[1],
                weights: (0..w[0] * w[1]).map(|_| u(b)).collect(),
                bias: (0..w[1]).map(|_| u(b)).collect(),
            })
        })
        .collect();
    PolicyFile {
        format: FORMAT.into(),
        version: FORMAT_VERSION,
        name: format!("random-{seed}"),
        algo: Algo::D3qn,
        setting: Setting::S1,
        seed,
        env: env.clone(),
        trained_zones: uav_core::config::default_no_fly_zones(),
        actions: actions.actions().to_vec(),
        standardizer: Standardizer {
            mean: (0..obs).map(|k| k as f32 * 0.1).collect(),
            std: (0..obs).map(|k| 1.0 + k as f32).collect(),
        },
        layers,
        meta: Default::default(),
    }
}

/// The golden episodes: the paper's randomisation with the baselines and the planner, a
/// crowded S3 case, a map with a polygon zone and a random network, in the calibrated world;
/// and the cases of the world before calibration in the `non-cooperative` preset, whose
/// digests for the straight line and the network are those recorded before the calibration
/// (the preset is that world, bit for bit).
pub fn golden_cases() -> Vec<GoldenCase> {
    let mut cases = Vec::new();
    for world in OthersPreset::ALL {
        let prefix = match world {
            OthersPreset::Calibrated => "",
            OthersPreset::NonCooperative => "noncoop-",
        };
        let policies: &[&'static str] = if world == OthersPreset::Calibrated {
            &["straight", "waypoints", "planner", "planner-hover"]
        } else {
            &["straight", "waypoints"]
        };
        for index in 0..3 {
            for &policy in policies {
                cases.push(GoldenCase {
                    name: format!("{prefix}{policy}-default-{index}"),
                    policy: GoldenPolicy::Baseline(policy),
                    setting: Setting::S1,
                    world,
                    generator: GeneratorConfig::default(),
                    seed: 2022,
                    index,
                });
            }
        }
        let crowded = GeneratorConfig {
            others: Range::new(20, 20),
            ..GeneratorConfig::for_setting(Setting::S3)
        };
        let crowded_policies: &[&'static str] = if world == OthersPreset::Calibrated {
            &["straight", "planner", "planner-hover"]
        } else {
            &["straight"]
        };
        for &policy in crowded_policies {
            cases.push(GoldenCase {
                name: format!("{prefix}{policy}-crowded-s3"),
                policy: GoldenPolicy::Baseline(policy),
                setting: Setting::S3,
                world,
                generator: crowded.clone(),
                seed: 7,
                index: 0,
            });
        }
        let mut polygon = GeneratorConfig::default();
        polygon.no_fly_zones.push(
            serde_json::from_str(r#"{"polygon": [[50, 70], [70, 60], [80, 80], [60, 75]]}"#)
                .expect("a valid polygon"),
        );
        let polygon_policies: &[&'static str] = if world == OthersPreset::Calibrated {
            &["waypoints", "planner", "planner-hover"]
        } else {
            &["waypoints"]
        };
        for &policy in polygon_policies {
            cases.push(GoldenCase {
                name: format!("{prefix}{policy}-polygon"),
                policy: GoldenPolicy::Baseline(policy),
                setting: Setting::S1,
                world,
                generator: polygon.clone(),
                seed: 11,
                index: 3,
            });
        }
        cases.push(GoldenCase {
            name: format!("{prefix}qnet-random-net"),
            policy: GoldenPolicy::RandomNet(5),
            setting: Setting::S1,
            world,
            generator: GeneratorConfig::default(),
            seed: 2022,
            index: 5,
        });
    }
    // Teams (SPEC.md, "Teams"): the team planner, independent copies, the shield between
    // mates and a network flying every member.
    let team = |k: u32, others: u32| GeneratorConfig {
        team: Range::new(k, k),
        others: Range::new(others, others),
        ..GeneratorConfig::default()
    };
    for (name, policy, g, index) in [
        (
            "team3-planner-team",
            GoldenPolicy::Baseline("planner-team"),
            team(3, 6),
            0,
        ),
        (
            "team2-planner",
            GoldenPolicy::Baseline("planner"),
            team(2, 6),
            1,
        ),
        (
            "team4-straight-shield-crowded",
            GoldenPolicy::Baseline("straight+shield"),
            team(4, 20),
            2,
        ),
        (
            "team3-waypoints",
            GoldenPolicy::Baseline("waypoints"),
            team(3, 10),
            3,
        ),
        (
            "team3-qnet-random-guarded-net",
            GoldenPolicy::RandomGuardedNet(7),
            team(3, 8),
            4,
        ),
    ] {
        cases.push(GoldenCase {
            name: name.into(),
            policy,
            setting: Setting::S1,
            world: OthersPreset::Calibrated,
            generator: g,
            seed: 2026,
            index,
        });
    }
    cases.push(GoldenCase {
        name: "qnet-random-guarded-net".into(),
        policy: GoldenPolicy::RandomGuardedNet(6),
        setting: Setting::S1,
        world: OthersPreset::Calibrated,
        generator: GeneratorConfig::default(),
        seed: 2022,
        index: 6,
    });
    cases
}

/// Runs a golden case: its digest (hex), number of steps and outcome.
pub fn run_golden(case: &GoldenCase) -> (String, u32, Outcome) {
    let scenario = generate(&case.generator, &mut stream(case.seed, case.index))
        .expect("the golden scenario generates");
    let mut cfg = EnvConfig::for_setting(case.setting);
    cfg.others = case.world.config();
    let mut world = World::new_team(&cfg, &scenario).expect("the golden scenario is valid");
    let make = || -> Box<dyn Policy> {
        match case.policy {
            GoldenPolicy::Baseline(id) => PolicyChoice::parse(id, |_| None, &[])
                .expect("a known policy")
                .build(),
            GoldenPolicy::RandomNet(seed) => Box::new(
                QPolicy::from_file(&random_policy_file(&cfg, seed)).expect("a valid random policy"),
            ),
            GoldenPolicy::RandomGuardedNet(seed) => {
                let mut guarded = cfg.clone();
                guarded.sensing.layout = uav_core::config::ObservationLayout::Guarded;
                Box::new(
                    QPolicy::from_file(&random_policy_file(&guarded, seed))
                        .expect("a valid random policy"),
                )
            }
        }
    };
    let digest = if scenario.team_size() > 1 {
        let mut policies: Vec<_> = (0..scenario.team_size()).map(|_| make()).collect();
        uav_core::digest::team_episode_digest(&mut world, &mut policies)
    } else {
        episode_digest(&mut world, make().as_mut())
    };
    (digest.hex(), world.steps(), Outcome::of(&world))
}

/// The golden file's lines: `name digest steps` per case.
pub fn golden_lines() -> Vec<String> {
    golden_cases()
        .iter()
        .map(|c| {
            let (digest, steps, _) = run_golden(c);
            format!("{} {digest} {steps}", c.name)
        })
        .collect()
}

/// The shipped d3qn-s1 policy file (the decision benchmark's network).
pub const SHIPPED_D3QN: &str = include_str!("../../docs/training/d3qn-s1/policy.json");

/// What the decision benchmark measured.
#[derive(Clone, Debug, PartialEq)]
pub struct DecisionReport {
    /// Decisions timed in each pass.
    pub decisions: usize,
    /// Mean µs per whole decision (observation, standardisation, forward pass, argmax).
    pub decide_us: f64,
    /// Mean µs of the observation and standardisation alone.
    pub observe_us: f64,
    /// Mean µs of the forward pass and argmax alone.
    pub forward_us: f64,
    /// Checksum of the actions chosen (the same on every target).
    pub checksum: u64,
}

impl std::fmt::Display for DecisionReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "decision: {:.2} µs (observation {:.2} µs, forward pass {:.2} µs), mean over {} \
             decisions of the shipped d3qn-s1 at J = 20",
            self.decide_us, self.observe_us, self.forward_us, self.decisions
        )
    }
}

/// The workload of the decision benchmark: the shipped d3qn-s1 policy and the first
/// `count` states it meets flying J = 20 missions of the test seed's generator.
pub fn decision_workload(count: usize) -> (QPolicy, uav_core::decisions::DecisionWorkload) {
    let file = PolicyFile::from_json(SHIPPED_D3QN).expect("the shipped policy loads");
    let mut policy = QPolicy::from_file(&file).expect("the shipped policy builds");
    let g = GeneratorConfig {
        others: Range::new(20, 20),
        ..GeneratorConfig::default()
    };
    let scenarios: Vec<_> = (0..20)
        .map(|i| generate(&g, &mut stream(2, i)).expect("generated"))
        .collect();
    let env = policy.env().clone();
    let w = uav_core::decisions::DecisionWorkload::record(&env, &scenarios, &mut policy, count)
        .expect("the missions build");
    (policy, w)
}

/// Times `count` decisions of the shipped policy with the millisecond clock `now` (the
/// front end's: `performance.now()` in wasm), after one untimed warm-up pass, as the mean of
/// `passes` timed passes over the whole workload; the halves are timed the same way.
pub fn decision_benchmark(now: &dyn Fn() -> f64, count: usize, passes: u32) -> DecisionReport {
    let (mut policy, w) = decision_workload(count);
    let checksum = w.decide(&mut policy);
    let mut obs = Vec::new();
    w.observe(&mut policy, &mut obs);
    assert_eq!(w.forward(&mut policy, &obs), checksum);
    let per_decision = |ms: f64| ms * 1000.0 / (w.len() as f64 * f64::from(passes));
    let t0 = now();
    for _ in 0..passes {
        assert_eq!(w.decide(&mut policy), checksum);
    }
    let decide_us = per_decision(now() - t0);
    let t0 = now();
    for _ in 0..passes {
        w.observe(&mut policy, &mut obs);
    }
    let observe_us = per_decision(now() - t0);
    let t0 = now();
    for _ in 0..passes {
        assert_eq!(w.forward(&mut policy, &obs), checksum);
    }
    let forward_us = per_decision(now() - t0);
    DecisionReport {
        decisions: w.len(),
        decide_us,
        observe_us,
        forward_us,
        checksum,
    }
}

/// The checksum of the decision benchmark's 1000 actions, recorded natively
/// (`tests/data/decisions.txt`); wasm must choose the same.
pub const DECISIONS_FILE: &str = include_str!("../data/decisions.txt");
