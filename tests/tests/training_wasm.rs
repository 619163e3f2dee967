//! The training library in wasm32 (the browser's worker runs it): a loss falls on a fixed
//! batch, and a short run of the Train panel's quick recipe advanced in pieces makes the
//! student whose digest is recorded for its target, `tests/data/training-native.txt` or
//! `tests/data/training-wasm32.txt`. The two targets fly the same missions and gather the same
//! data (the same rows, the same standardiser, bit for bit: the core is the same everywhere),
//! but their fitted weights differ in the last bits: burn-flex's matrix products (gemm) use
//! fused multiply-adds on x86-64 (one rounding) and none in wasm32's simd128 (two), so the
//! losses part in the sixth digit and the weights after. The test checks both.
//! Natively: `cargo test --release -p skyharvest-tests --test training_wasm`
//! (`UPDATE_GOLDEN=1` rewrites the native file); in wasm under Node:
//! `cargo test -p skyharvest-tests --target wasm32-unknown-unknown --release --test
//! training_wasm` (a failure prints the text to record).

use std::collections::BTreeMap;

use rand::RngExt;
use skyharvest_trainer::distil::Distillation;
use skyharvest_trainer::recipes::BrowserRecipe;
use skyharvest_trainer::train::Loss;
use skyharvest_trainer::train::learner::{Learner, LearnerConfig};
use skyharvest_trainer::train::net::QNetwork;
use uav_core::qnet::PolicyFile;
use uav_core::rng::{SeedableRng, WorldRng};

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

/// The recorded digests of the short run's student and reports, natively and in wasm32.
const NATIVE: &str = include_str!("../data/training-native.txt");
const WASM32: &str = include_str!("../data/training-wasm32.txt");
/// This target's.
const RECORDED: &str = if cfg!(target_arch = "wasm32") {
    WASM32
} else {
    NATIVE
};

/// Adam steps on one fixed batch of 64 rows: the regression loss falls to under a tenth.
#[test]
fn a_loss_falls_on_a_fixed_batch() {
    let device = burn::tensor::Device::flex().autodiff();
    let mut rng = WorldRng::seed_from_u64(3);
    let model = QNetwork::new(8, &[32, 32], 4, true, &mut rng, &device);
    let mut learner = Learner::new(
        model,
        &device,
        LearnerConfig {
            lr: 3e-3,
            l2: 0.0,
            adam_epsilon: 1e-8,
            loss: Loss::Mse,
            expert_margin: 0.0,
            expert_weight: 0.0,
        },
    );
    let x: Vec<f32> = (0..64 * 8).map(|_| rng.random_range(-1.0..1.0)).collect();
    // Targets a smooth function of the inputs.
    let y: Vec<f32> = x
        .chunks_exact(8)
        .flat_map(|r| {
            let s: f32 = r.iter().sum();
            [s, -s, r[0] * 2.0, r[1] - r[2]]
        })
        .collect();
    let first = learner.step_regress(&x, &y, 0.0);
    let mut last = first;
    for _ in 0..300 {
        last = learner.step_regress(&x, &y, 0.0);
    }
    assert!(first.is_finite() && last.is_finite());
    assert!(last < 0.1 * first, "loss {first} -> {last}");
}

/// The quick recipe shrunk (two rounds of six missions, a small network), advanced five
/// units at a time as the worker does.
fn short_run() -> String {
    let env = PolicyFile::from_json(include_str!("../../static/policies/d3qn-s1-distilled.json"))
        .unwrap();
    let mut cfg = BrowserRecipe::Quick.config(1);
    cfg.rounds = 2;
    cfg.missions = 6;
    cfg.epochs = 2;
    cfg.batch = 64;
    cfg.hidden = vec![32, 32];
    cfg.validate = 20;
    let mut run = Distillation::new(&cfg, &env, BTreeMap::new()).unwrap();
    let mut lines = Vec::new();
    while !run.is_done() {
        if let Some(done) = run.advance(Some(5)).unwrap() {
            lines.push(done.report.csv_row());
        }
    }
    let p = run.latest().unwrap();
    lines.push(format!(
        "standardizer {:016x}",
        digest(&format!("{:?}", p.standardizer))
    ));
    for (k, l) in p.layers.iter().enumerate() {
        lines.push(format!(
            "layer {k} weights {:016x} bias {:016x}",
            digest(&l.weights),
            digest(&l.bias)
        ));
    }
    lines.join("\n") + "\n"
}

/// FNV-1a of a text.
fn digest(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn a_short_run_of_the_quick_recipe_makes_the_recorded_student() {
    let got = short_run();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(
            concat!(env!("CARGO_MANIFEST_DIR"), "/data/training-native.txt"),
            &got,
        )
        .unwrap();
        return;
    }
    assert_eq!(got, RECORDED);
}

/// What does not depend on the target: each round's rows (added, in all), the SR of the
/// missions flown for data and the standardiser.
fn target_independent(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| {
            if l.starts_with("standardizer") {
                Some(l.to_string())
            } else if l.starts_with("layer") {
                None
            } else {
                let f: Vec<&str> = l.split(',').collect();
                Some(f[..5].join(","))
            }
        })
        .collect()
}

#[test]
fn both_targets_gather_the_same_data() {
    assert_eq!(target_independent(NATIVE), target_independent(WASM32));
    assert_eq!(target_independent(NATIVE).len(), 3);
}
