//! A fixed, deterministic workload for instruction-level profiling of the environment step:
//! `STEPS` steps (action 31) plus the observation after each, at J = 20 with 8 nodes, a fresh
//! mission every 40 steps or at its end, in one world of other UAVs. Prints a checksum of the
//! rewards and observations, so that two builds can be checked to fly alike.
//!
//! The VM's timings move by 10-30 % between runs; instruction counts do not:
//!
//! ```text
//! cargo build --release -p uav-core --example profile_step
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/step.cg \
//!     target/release/examples/profile_step --steps 5000
//! callgrind_annotate --inclusive=yes /tmp/step.cg | head -40
//! ```

use clap::Parser;
use uav_core::World;
use uav_core::config::{EnvConfig, GeneratorConfig, OthersPreset, Range};
use uav_core::observation::Observer;
use uav_core::rng::stream;
use uav_core::scenario::generate;

/// Steps the world a fixed number of times (see the module's documentation).
#[derive(Parser)]
struct Args {
    /// Steps in all.
    #[arg(long, default_value_t = 5000)]
    steps: usize,
    /// The world of other UAVs: calibrated (five ORCA sub-steps a step) or non-cooperative (one).
    #[arg(long, default_value = "calibrated")]
    preset: OthersPreset,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let g = GeneratorConfig {
        others: Range::new(20, 20),
        nodes: Range::new(8, 8),
        ..GeneratorConfig::default()
    };
    let cfg = EnvConfig {
        others: args.preset.config(),
        ..EnvConfig::default()
    };
    let mut observer = Observer::new();
    let mut obs = Vec::with_capacity(64);
    let mut checksum = 0.0;
    let mut steps = 0;
    let mut mission = 0;
    while steps < args.steps {
        let scenario = generate(&g, &mut stream(42, mission))?;
        mission += 1;
        let mut world = World::new(&cfg, &scenario)?;
        for _ in 0..40 {
            let outcome = world.step(31);
            observer.observe(&world, &mut obs);
            checksum += outcome.reward + obs.iter().map(|&x| f64::from(x)).sum::<f64>();
            steps += 1;
            if outcome.done || steps == args.steps {
                break;
            }
        }
    }
    println!("{steps} steps over {mission} missions, checksum {checksum:.9}");
    Ok(())
}
