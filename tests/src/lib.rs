//! Shared helpers of the cross-crate tests: the golden episodes whose digests must be the same
//! on every target (native and wasm32) and in every version, unless a change of behaviour is
//! intended and the golden file is regenerated (`UPDATE_GOLDEN=1 cargo test -p skyharvest-tests
//! --test golden`).

use uav_core::config::{EnvConfig, GeneratorConfig, Range, Setting};
use uav_core::digest::episode_digest;
use uav_core::policy::Baseline;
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
    pub policy: Baseline,
    /// Setting of the config.
    pub setting: Setting,
    /// Generator.
    pub generator: GeneratorConfig,
    /// Seed and episode index of the scenario stream.
    pub seed: u64,
    /// Episode index.
    pub index: u64,
}

/// The golden episodes: the paper's randomisation with both baselines, a crowded S3 case and a
/// map with a polygon zone.
pub fn golden_cases() -> Vec<GoldenCase> {
    let mut cases = Vec::new();
    for index in 0..3 {
        for policy in [Baseline::Straight, Baseline::Waypoints] {
            cases.push(GoldenCase {
                name: format!("{policy:?}-default-{index}").to_lowercase(),
                policy,
                setting: Setting::S1,
                generator: GeneratorConfig::default(),
                seed: 2022,
                index,
            });
        }
    }
    let crowded = GeneratorConfig { others: Range::new(20, 20), ..GeneratorConfig::for_setting(Setting::S3) };
    cases.push(GoldenCase { name: "straight-crowded-s3".into(), policy: Baseline::Straight, setting: Setting::S3, generator: crowded, seed: 7, index: 0 });
    let mut polygon = GeneratorConfig::default();
    polygon.no_fly_zones.push(
        serde_json::from_str(r#"{"polygon": [[50, 70], [70, 60], [80, 80], [60, 75]]}"#).expect("a valid polygon"),
    );
    cases.push(GoldenCase { name: "waypoints-polygon".into(), policy: Baseline::Waypoints, setting: Setting::S1, generator: polygon, seed: 11, index: 3 });
    cases
}

/// Runs a golden case: its digest (hex), number of steps and outcome.
pub fn run_golden(case: &GoldenCase) -> (String, u32, Outcome) {
    let scenario = generate(&case.generator, &mut stream(case.seed, case.index)).expect("the golden scenario generates");
    let cfg = EnvConfig::for_setting(case.setting);
    let mut world = World::new(&cfg, &scenario).expect("the golden scenario is valid");
    let mut policy = case.policy.build();
    let digest = episode_digest(&mut world, &mut policy);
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
