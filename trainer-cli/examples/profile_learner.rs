//! Runs the gradient step in a loop, for profiling: `cargo run --release -p trainer-cli
//! --example profile_learner -- [steps]` (e.g. under `perf record --call-graph dwarf`).

use rand::RngExt;
use trainer_cli::train::Backend;
use trainer_cli::train::TrainConfig;
use trainer_cli::train::learner::{Learner, LearnerConfig};
use trainer_cli::train::net::QNetwork;
use uav_core::config::Setting;
use uav_core::qnet::Algo;
use uav_core::rng::{SeedableRng, WorldRng};

fn main() {
    trainer_cli::train::on_own_pool(run);
}

fn run() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(500);
    let device = Backend::Flex.device().autodiff();
    let net = QNetwork::new(
        59,
        &[256, 256],
        35,
        true,
        &mut WorldRng::seed_from_u64(2),
        &device,
    );
    let mut l = Learner::new(
        net,
        &device,
        LearnerConfig {
            // The paper's training: no demonstrations, so no large-margin loss.
            expert_weight: 0.0,
            ..LearnerConfig::of(&TrainConfig::new("bench", Algo::D3qn, Setting::S1))
        },
    );
    let mut rng = WorldRng::seed_from_u64(1);
    let s: Vec<f32> = (0..256 * 59).map(|_| rng.random_range(-2.0..2.0)).collect();
    let a: Vec<u32> = (0..256).map(|_| rng.random_range(0..35)).collect();
    let y: Vec<f32> = (0..256).map(|_| rng.random_range(-1.0..1.0)).collect();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        l.step(&s, &a, &y);
    }
    let per = t.elapsed().as_secs_f64() / steps as f64;
    println!(
        "{:.3} ms per gradient step ({:.0} steps/s)",
        per * 1e3,
        1.0 / per
    );
}
