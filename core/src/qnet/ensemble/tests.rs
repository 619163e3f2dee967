use super::*;
use crate::config::EnvConfig;
use crate::observation::observation_len;
use crate::qnet::tests::random_file;
use crate::qnet::{QPolicy, Scratch, argmax};
use crate::rng::{SeedableRng, WorldRng};
use rand::RngExt;

/// A random policy file whose standardiser is not the identity.
fn member(env: &EnvConfig, seed: u64) -> PolicyFile {
    let mut f = random_file(env, seed);
    let mut rng = WorldRng::seed_from_u64(seed + 100);
    for (m, s) in f.standardizer.mean.iter_mut().zip(&mut f.standardizer.std) {
        *m = rng.random_range(-20.0..20.0);
        *s = rng.random_range(0.5..4.0);
    }
    f.name = format!("member-{seed}");
    f
}

/// A member's Q values on the raw observation `x`: standardise, then forward.
fn q_of(file: &PolicyFile, x: &[f32]) -> Vec<f32> {
    let mut x = x.to_vec();
    file.standardizer.apply(&mut x);
    let net = file.network().unwrap();
    let mut q = vec![0.0; net.outputs()];
    net.forward(&x, &mut Scratch::default(), &mut q);
    q
}

#[test]
fn the_ensembles_q_values_are_the_mean_of_its_members() {
    let env = EnvConfig::default();
    let members: Vec<PolicyFile> = (1..=3).map(|s| member(&env, s)).collect();
    let e = ensemble("mean-of-three", &members).unwrap();
    assert_eq!(e.layers.len(), 3);
    assert_eq!(e.layers[0].outputs, 3 * 256);
    assert_eq!(e.layers[1].inputs, 3 * 256);
    assert_eq!(e.layers[2].outputs, members[0].actions.len());
    assert!(e.standardizer.mean.iter().all(|&m| m == 0.0));
    assert!(e.standardizer.std.iter().all(|&s| s == 1.0));
    let mut rng = WorldRng::seed_from_u64(9);
    let n = observation_len(&env);
    let mut worst = 0.0f32;
    for _ in 0..200 {
        let x: Vec<f32> = (0..n).map(|_| rng.random_range(-30.0..30.0)).collect();
        let qs: Vec<Vec<f32>> = members.iter().map(|m| q_of(m, &x)).collect();
        let got = q_of(&e, &x);
        for (a, g) in got.iter().enumerate() {
            let mean = qs.iter().map(|q| q[a]).sum::<f32>() / 3.0;
            let scale = qs.iter().map(|q| q[a].abs()).fold(1.0f32, f32::max);
            worst = worst.max((g - mean).abs() / scale);
        }
    }
    // f32 rounding of the folded standardisation and of the 1/3 scale, nothing more.
    assert!(worst < 1e-4, "largest relative difference {worst}");
    assert!(worst > 0.0, "the fold is not expected to keep every bit");
}

#[test]
fn a_one_member_ensemble_decides_as_its_member() {
    let env = EnvConfig::default();
    let m = member(&env, 4);
    let e = ensemble("one", std::slice::from_ref(&m)).unwrap();
    let mut rng = WorldRng::seed_from_u64(5);
    let n = observation_len(&env);
    for _ in 0..200 {
        let x: Vec<f32> = (0..n).map(|_| rng.random_range(-30.0..30.0)).collect();
        let (a, b) = (q_of(&m, &x), q_of(&e, &x));
        for (p, q) in a.iter().zip(&b) {
            assert!((p - q).abs() <= 1e-4 * p.abs().max(1.0), "{p} vs {q}");
        }
        assert_eq!(argmax(&a), argmax(&b));
    }
}

#[test]
fn an_ensemble_file_round_trips_and_flies() {
    let env = EnvConfig::default();
    let (mut a, mut b) = (member(&env, 1), member(&env, 2));
    a.meta.insert("demonstrations".into(), "500".into());
    b.meta.insert("demonstrations".into(), "500".into());
    a.meta.insert("shield_mask".into(), "true".into());
    let e = ensemble("pair", &[a, b]).unwrap();
    assert_eq!(
        e.meta["demonstrations"], "500",
        "both learned from demonstrations"
    );
    assert!(
        !e.meta.contains_key("shield_mask"),
        "only one was trained behind the mask"
    );
    let back = PolicyFile::from_json(&e.to_json()).unwrap();
    assert_eq!(back, e);
    assert_eq!(back.meta["member.0"], "member-1 (seed 1)");
    assert_eq!(back.meta["member.1"], "member-2 (seed 2)");
    QPolicy::from_file(&back).unwrap();
}

#[test]
fn members_that_do_not_fit_together_are_refused_by_name() {
    let env = EnvConfig::default();
    let err = ensemble("none", &[]).unwrap_err().to_string();
    assert!(
        err.contains("members") && err.contains("at least one"),
        "{err}"
    );

    let a = member(&env, 1);
    let mut other_env = env.clone();
    other_env.world.goal_tolerance = 2.0;
    let b = member(&other_env, 2);
    let err = ensemble("mixed", &[a.clone(), b]).unwrap_err().to_string();
    assert!(
        err.contains("members[1].env") && err.contains("member-1"),
        "{err}"
    );

    let mut c = member(&env, 3);
    c.algo = crate::qnet::Algo::Dqn;
    let err = ensemble("mixed", &[a.clone(), c]).unwrap_err().to_string();
    assert!(err.contains("members[1].algo"), "{err}");

    let mut d = member(&env, 4);
    d.layers[1].bias = "not base64!".into();
    let err = ensemble("broken", &[a, d]).unwrap_err().to_string();
    assert!(
        err.contains("members[1]") && err.contains("layers[1].bias"),
        "{err}"
    );
}
