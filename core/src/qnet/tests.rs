use super::*;
use crate::actions::ActionSet;
use crate::config::{ObservationLayout, Setting};
use crate::observation::observation_len;
use rand::RngExt;
use std::collections::BTreeMap;

/// A policy file with random weights for `env`.
pub(crate) fn random_file(env: &EnvConfig, seed: u64) -> PolicyFile {
    let mut rng = WorldRng::seed_from_u64(seed);
    let obs = observation_len(env);
    let actions = ActionSet::new(&env.motion, env.world.dt).unwrap();
    let sizes = [obs, 256, 256, actions.len()];
    let layers = sizes
        .windows(2)
        .map(|w| {
            let bound = 1.0 / (w[0] as f32).sqrt();
            let dense = Dense {
                inputs: w[0],
                outputs: w[1],
                weights: (0..w[0] * w[1])
                    .map(|_| rng.random_range(-bound..bound))
                    .collect(),
                bias: (0..w[1]).map(|_| rng.random_range(-bound..bound)).collect(),
            };
            LayerFile::from_dense(&dense)
        })
        .collect();
    PolicyFile {
        format: FORMAT.into(),
        version: FORMAT_VERSION,
        name: "test".into(),
        algo: Algo::D3qn,
        setting: Setting::S1,
        seed,
        env: env.clone(),
        trained_zones: crate::config::default_no_fly_zones(),
        actions: actions.actions().to_vec(),
        standardizer: Standardizer {
            mean: vec![0.0; obs],
            std: vec![1.0; obs],
        },
        layers,
        meta: BTreeMap::new(),
    }
}

#[test]
fn dense_forward_matches_the_naive_sum() {
    let d = Dense {
        inputs: 3,
        outputs: 2,
        weights: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        bias: vec![0.5, -0.5],
    };
    let mut out = [0.0; 2];
    d.forward(&[1.0, 0.0, -2.0], &mut out);
    // out_o = b_o + Σ_i x_i W[i][o]: [0.5 + 1 − 10, −0.5 + 2 − 12].
    assert_eq!(out, [-8.5, -10.5]);
}

#[test]
fn forward_applies_relu_between_layers_only() {
    let l1 = Dense {
        inputs: 1,
        outputs: 2,
        weights: vec![1.0, -1.0],
        bias: vec![0.0, 0.0],
    };
    let l2 = Dense {
        inputs: 2,
        outputs: 1,
        weights: vec![1.0, 1.0],
        bias: vec![-5.0],
    };
    let net = QNet::new(vec![l1, l2]);
    let mut q = [0.0];
    net.forward(&[3.0], &mut Scratch::default(), &mut q);
    // Hidden [3, −3] → ReLU [3, 0] → 3 − 5 = −2 (no ReLU on the output).
    assert_eq!(q, [-2.0]);
    // The layer-by-layer reference agrees.
    let mut r = [0.0];
    net.forward_chained(&[3.0], &mut Scratch::default(), &mut r);
    assert_eq!(r, [-2.0]);
}

#[test]
fn argmax_takes_the_first_largest() {
    assert_eq!(argmax(&[1.0, 3.0, 3.0, -1.0]), 1);
    assert_eq!(argmax(&[f32::NAN, 0.5]), 1);
}

#[test]
fn a_policy_file_round_trips_and_flies() {
    let env = EnvConfig::default();
    let file = random_file(&env, 3);
    let text = file.to_json();
    let back = PolicyFile::from_json(&text).unwrap();
    assert_eq!(back, file);
    let net = back.network().unwrap();
    assert_eq!((net.inputs(), net.outputs()), (59, 35));

    let s = crate::scenario::generate(
        &crate::config::GeneratorConfig::default(),
        &mut crate::rng::stream(1, 0),
    )
    .unwrap();
    let mut policy = QPolicy::from_file(&back).unwrap();
    let a = crate::trajectory::evaluate(&env, &s, &mut policy).unwrap();
    let b = crate::trajectory::evaluate(&env, &s, &mut QPolicy::from_file(&back).unwrap()).unwrap();
    assert_eq!(a, b, "deterministic");
    assert_eq!(policy.q_values().len(), 35);
}

#[test]
fn a_policy_observes_with_its_own_layout() {
    let mut env = EnvConfig::default();
    env.sensing.layout = ObservationLayout::Mapped;
    let file = random_file(&env, 4);
    let mut policy = QPolicy::from_file(&file).unwrap();
    // The world runs the default (paper) layout; the policy still sees 69 floats.
    let s = crate::scenario::generate(
        &crate::config::GeneratorConfig::default(),
        &mut crate::rng::stream(1, 1),
    )
    .unwrap();
    let w = World::new(&EnvConfig::default(), &s).unwrap();
    assert_eq!(policy.evaluate(&w).len(), 35);
}

#[test]
fn bad_files_get_errors_naming_the_problem() {
    let env = EnvConfig::default();
    let good = random_file(&env, 5);
    let check = |f: PolicyFile, expected: &str| {
        let msg = PolicyFile::from_json(&f.to_json()).unwrap_err().to_string();
        assert!(msg.contains(expected), "got `{msg}`, expected `{expected}`");
    };
    check(
        PolicyFile {
            version: 2,
            ..good.clone()
        },
        "version: unsupported version 2",
    );
    check(
        PolicyFile {
            format: "onnx".into(),
            ..good.clone()
        },
        "format: expected `skyharvest-policy`",
    );
    let mut f = good.clone();
    f.layers[0].inputs = 58;
    check(f, "layers[0].inputs: is 58, expected 59");
    let mut f = good.clone();
    f.layers[1].weights = LayerFile::from_dense(&Dense {
        inputs: 1,
        outputs: 1,
        weights: vec![1.0],
        bias: vec![0.0],
    })
    .weights;
    check(f, "layers[1].weights: has 1 values, expected 256 × 256");
    let mut f = good.clone();
    f.layers[2].bias = encode_f32(&[f32::NAN; 35]);
    check(f, "layers[2].bias: holds a non-finite value at 0");
    let mut f = good.clone();
    f.layers[2].weights = "not base64!".into();
    check(f, "layers[2].weights: not base64");
    let mut f = good.clone();
    f.actions.pop();
    check(f, "actions: 34 actions do not match the 35 of env.motion");
    let mut f = good.clone();
    f.standardizer.std[3] = 0.0;
    check(f, "standardizer.std: value 3 is not positive");
    let mut f = good.clone();
    f.env.sensing.layout = ObservationLayout::Mapped;
    check(
        f,
        "standardizer.mean: has 59 values, the observation has 69",
    );
    assert!(
        PolicyFile::from_json("{")
            .unwrap_err()
            .to_string()
            .starts_with("policy file: ")
    );
    assert!(PolicyFile::from_json(r#"{"format": "skyharvest-policy"}"#).is_err());
    // An environment no world accepts: refused before its observation length is computed.
    let mut f = good.clone();
    f.env.sensing.max_nodes = usize::MAX;
    check(f, "policy file: env.sensing.max_nodes: must be <= 200");
    // A file longer than any ensemble needs is refused before it is parsed (no 16 MB of JSON
    // read first).
    let long = format!("{{{}", " ".repeat(MAX_FILE_BYTES));
    assert_eq!(
        PolicyFile::from_json(&long).unwrap_err().to_string(),
        "policy file: is 16777217 bytes long, more than the 16777216 a policy file may have"
    );
}

/// Random layers of `sizes`, weights spanning seven orders of magnitude; `zero_outside(l, o)`
/// gives, for layer `l`'s output `o`, the inputs outside which its weights are exactly zero.
fn random_layers(
    rng: &mut WorldRng,
    sizes: &[usize],
    zero_outside: impl Fn(usize, usize) -> std::ops::Range<usize>,
) -> Vec<Dense> {
    sizes
        .windows(2)
        .enumerate()
        .map(|(l, w)| {
            let mut weights: Vec<f32> = (0..w[0] * w[1])
                .map(|_| rng.random_range(-1.0f32..1.0) * 10f32.powi(rng.random_range(-3..4)))
                .collect();
            for i in 0..w[0] {
                for o in 0..w[1] {
                    if !zero_outside(l, o).contains(&i) {
                        weights[i * w[1] + o] = 0.0;
                    }
                }
            }
            Dense {
                inputs: w[0],
                outputs: w[1],
                weights,
                bias: (0..w[1]).map(|_| rng.random_range(-1.0..1.0)).collect(),
            }
        })
        .collect()
}

/// Every kernel against the chained layers, bit for bit: the one this CPU dispatches to (AVX
/// on most x86-64), the 4-lane one (wasm's) and the batched one.
fn check_packed_against_chained(net: &QNet, rng: &mut WorldRng) {
    let (n, m) = (net.inputs(), net.outputs());
    let mut scratch = Scratch::default();
    let (mut q, mut want) = (vec![0.0; m], vec![0.0; m]);
    let same = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
    let (mut xs, mut wants) = (Vec::new(), Vec::new());
    for case in 0..200 {
        let x: Vec<f32> = (0..n)
            .map(|i| match (case + i) % 7 {
                0 => 0.0,
                1 => -0.0,
                _ => rng.random_range(-3.0..3.0),
            })
            .collect();
        net.forward_chained(&x, &mut scratch, &mut want);
        net.forward(&x, &mut scratch, &mut q);
        assert!(same(&q, &want), "case {case}: {q:?} vs {want:?}");
        packed::single_forward_with(
            &net.packed,
            &x,
            &mut scratch,
            &mut q,
            packed::Packed::forward_vec4,
        );
        assert!(same(&q, &want), "4 lanes, case {case}: {q:?} vs {want:?}");
        xs.extend_from_slice(&x);
        wants.extend_from_slice(&want);
    }
    let mut batch = BatchScratch::default();
    for rows in [1, 2, 7, 200] {
        let mut qs = vec![0.0; rows * m];
        net.forward_batch(&xs[..rows * n], &mut batch, &mut qs);
        assert!(same(&qs, &wants[..rows * m]), "a batch of {rows}");
    }
    net.forward_batch(&[], &mut batch, &mut []);
}

#[test]
fn packed_forward_gives_the_bits_of_the_chained_layers() {
    // Sizes that fill no block exactly (35 outputs, 40 hidden), more inputs than one chunk of
    // the batched kernel (256), inputs with exact zeros, a negative zero and large magnitudes,
    // so any change of summation order would show.
    let mut rng = WorldRng::seed_from_u64(11);
    let net = QNet::new(random_layers(&mut rng, &[59, 40, 256, 35], |l, _| {
        0..[59, 40, 256][l]
    }));
    check_packed_against_chained(&net, &mut rng);
}

#[test]
fn packed_forward_gives_the_bits_for_every_width_of_a_last_block() {
    // Every width of a layer's last block, 1 to 64 outputs past a full block and some within
    // the first: each number of 8-lane vectors the AVX kernels sum, and either half of the
    // 4-lane pass's block.
    let mut rng = WorldRng::seed_from_u64(14);
    for outputs in (1..=72).chain([127, 128, 129]) {
        let net = QNet::new(random_layers(&mut rng, &[9, 70, outputs], |l, _| {
            0..[9, 70][l]
        }));
        check_packed_against_chained(&net, &mut rng);
    }
}

#[test]
fn packed_forward_skips_the_zero_weights_of_block_diagonal_layers_keeping_the_bits() {
    // An ensemble's shape (block-diagonal hidden layers): the 256 outputs of the second layer
    // see 10 of the 40 hidden units each, a block's worth (64) the same 10 but one block
    // straddling two members; the last layer reads only the middle of its inputs; some
    // spans are empty (an output with all-zero weights).
    let mut rng = WorldRng::seed_from_u64(12);
    let net = QNet::new(random_layers(
        &mut rng,
        &[59, 40, 256, 35],
        |l, o| match l {
            0 => 0..59,
            1 if o >= 250 => 0..0,
            1 => (o / 60) * 10..(o / 60) * 10 + 10,
            _ => 100..200,
        },
    ));
    let spans = &net.packed[1].spans;
    assert_eq!(spans[0], (0, 20), "outputs 0..64 read hidden units 0..20");
    assert_eq!(net.packed[2].spans, [(100, 200)]);
    assert_eq!(
        net.packed[0].spans,
        [(0, 59)],
        "a dense layer's span is all its inputs"
    );
    check_packed_against_chained(&net, &mut rng);
}

#[test]
fn a_workload_decided_whole_or_in_halves_chooses_the_same() {
    use crate::decisions::DecisionWorkload;
    let env = EnvConfig::default();
    let mut policy = QPolicy::from_file(&random_file(&env, 5)).unwrap();
    let g = crate::config::GeneratorConfig::default();
    let s = crate::scenario::generate(&g, &mut crate::rng::stream(9, 0)).unwrap();
    let w = DecisionWorkload::record(&env, &[s], &mut policy, 300).unwrap();
    assert!(!w.is_empty());
    let whole = w.decide(&mut policy);
    let mut obs = Vec::new();
    w.observe(&mut policy, &mut obs);
    assert_eq!(obs.len(), w.len() * observation_len(&env));
    assert_eq!(w.forward(&mut policy, &obs), whole);
}

#[test]
fn the_lists_of_non_zero_inputs_agree_whichever_lister_runs() {
    // Every width up to two octets past a chunk, entries that are zeros of both signs, NaN,
    // subnormal or ordinary, appended after an earlier list (the batch lists row after row).
    let mut rng = WorldRng::seed_from_u64(13);
    for width in 0..=72 {
        for case in 0..20 {
            let row: Vec<f32> = (0..width)
                .map(|_| match rng.random_range(0..6) {
                    0 => 0.0,
                    1 => -0.0,
                    2 => f32::NAN,
                    3 => f32::from_bits(1),
                    _ => rng.random_range(-3.0..3.0),
                })
                .collect();
            let offset = rng.random_range(0..1000);
            let earlier = vec![7, 8, 9];
            let want: Vec<u32> = earlier
                .iter()
                .copied()
                .chain(
                    (0..width)
                        .filter(|&i| row[i] != 0.0)
                        .map(|i| offset + i as u32),
                )
                .collect();
            let (mut fast, mut scalar) = (earlier.clone(), earlier.clone());
            packed::push_nonzero(&row, offset, &mut fast);
            packed::push_nonzero_scalar(&row, offset, &mut scalar);
            assert_eq!(fast, want, "width {width}, case {case}");
            assert_eq!(scalar, want, "scalar, width {width}, case {case}");
        }
    }
}
