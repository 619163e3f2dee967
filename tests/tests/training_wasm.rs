//! The training library in wasm32 (the browser's worker runs it): a loss falls on a fixed
//! batch, a short run of the Train panel's quick recipe advanced in pieces makes the student
//! whose digest is recorded for its target, `tests/data/training-native.txt` or
//! `tests/data/training-wasm32.txt`, and a short run of its paper recipe (the D3QN training
//! loop on one thread, its learner inline) the network recorded in
//! `tests/data/training-paper-native.txt` or `-wasm32.txt`. The two targets fly the same missions and gather the same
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
use skyharvest_trainer::recipes::{BrowserRecipe, RecipeConfig};
use skyharvest_trainer::train::learner::{Learner, LearnerConfig};
use skyharvest_trainer::train::net::QNetwork;
use skyharvest_trainer::train::reinforce::{Event, Reinforcement, SEED_STATS};
use skyharvest_trainer::train::{Loss, stats};
use uav_core::config::Setting;
use uav_core::observation::observation_len;
use uav_core::qnet::PolicyFile;
use uav_core::rng::{SeedableRng, WorldRng, derive_seed};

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
/// The same for the paper recipe's short run.
const PAPER_NATIVE: &str = include_str!("../data/training-paper-native.txt");
const PAPER_WASM32: &str = include_str!("../data/training-paper-wasm32.txt");
const PAPER_RECORDED: &str = if cfg!(target_arch = "wasm32") {
    PAPER_WASM32
} else {
    PAPER_NATIVE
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
    let RecipeConfig::Distil(mut cfg) = BrowserRecipe::Quick.config(1, Setting::S1) else {
        panic!("the quick recipe distils")
    };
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
    network_lines(p, &mut lines);
    lines.join("\n") + "\n"
}

/// A policy file's standardiser and layers, as digests.
fn network_lines(p: &PolicyFile, lines: &mut Vec<String>) {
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
}

/// The paper recipe shrunk (two statistics chunks, four episodes, a small network and
/// memory; learning from the third episode on), its statistics summed a chunk at a time and
/// the run advanced three steps at a time, as the worker does: each episode's row (but the
/// clock's column), each validation's, and the final network's digests.
fn short_paper_run() -> String {
    let RecipeConfig::Train(cfg) = BrowserRecipe::Paper.config(1, Setting::S1) else {
        panic!("the paper recipe trains")
    };
    let mut cfg = *cfg;
    cfg.stats_samples = 15_000;
    cfg.episodes = 4;
    cfg.eval_every = 2;
    cfg.eval_episodes = 16;
    cfg.hidden = vec![16, 16];
    cfg.batch = 16;
    cfg.replay = 2000;
    cfg.learn_start = 100;
    cfg.target_update = 20;
    let seed = derive_seed(cfg.seed, SEED_STATS);
    let sums = (0..stats::chunks(cfg.stats_samples))
        .map(|c| stats::chunk_sums(&cfg.env, &cfg.generator, cfg.stats_samples, seed, c).unwrap());
    let obs_len = observation_len(&cfg.env);
    let std_ = stats::combine(obs_len, sums).unwrap();
    let mut run = Reinforcement::inline(&cfg, std_, BTreeMap::new()).unwrap();
    let mut lines = Vec::new();
    while !run.is_done() {
        match run.advance(Some(3)).unwrap() {
            Some(Event::Episode(row)) => {
                let csv = row.csv();
                lines.push(format!("episode {}", csv.rsplit_once(',').unwrap().0));
            }
            Some(Event::Validated {
                episode, summary, ..
            }) => lines.push(format!(
                "validation {episode} sr {:.4} dr {:.4} cr {:.4} time {:.3}",
                summary.sr, summary.dr, summary.cr, summary.mission_time_s
            )),
            None => {}
        }
    }
    network_lines(&run.latest().unwrap(), &mut lines);
    lines.join("\n") + "\n"
}

#[test]
fn a_short_run_of_the_paper_recipe_makes_the_recorded_network() {
    let got = short_paper_run();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/data/training-paper-native.txt"
            ),
            &got,
        )
        .unwrap();
        return;
    }
    assert_eq!(got, PAPER_RECORDED, "record this target's run:\n{got}");
}

/// What does not depend on the target in the paper run: the statistics, the untrained
/// network's validation and the episodes before learning starts (the second's row names its
/// first gradient steps, whose losses part in the last digits).
#[test]
fn both_targets_fly_the_paper_recipe_alike_until_it_learns() {
    let head = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|l| {
                l.starts_with("validation 0 ")
                    || l.starts_with("episode 0,")
                    || l.starts_with("standardizer")
            })
            .map(str::to_string)
            .collect()
    };
    assert_eq!(head(PAPER_NATIVE).len(), 3);
    assert_eq!(head(PAPER_NATIVE), head(PAPER_WASM32));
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
