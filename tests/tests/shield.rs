//! The safety shield: whenever some action is allowed it picks an allowed one, it never breaks
//! the kinematic limits (it only chooses among the action set), and it removes most of a random
//! network's UAV collisions and all of its zone entries on the same scenarios.
#![cfg(not(target_arch = "wasm32"))]

use proptest::prelude::*;
use skyharvest_tests::random_policy_file;
use uav_core::World;
use uav_core::config::{EnvConfig, GeneratorConfig, Range};
use uav_core::lookahead::assess;
use uav_core::policy::Policy;
use uav_core::qnet::QPolicy;
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::shield::{ShieldConfig, Shielded};
use uav_core::trajectory::evaluate;

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn the_shield_picks_an_allowed_action_whenever_there_is_one(seed in 0u64..10_000, others in 2u32..15, net in 0u64..4) {
        let cfg = EnvConfig::default();
        let generator = GeneratorConfig { others: Range::new(others, others), ..GeneratorConfig::default() };
        let scenario = generate(&generator, &mut stream(seed, 0)).unwrap();
        let mut world = World::new(&cfg, &scenario).unwrap();
        let shield = ShieldConfig::default();
        let mut policy = Shielded::new(QPolicy::from_file(&random_policy_file(&cfg, net)).unwrap(), shield);
        policy.reset(&world);
        let mut safety = Vec::new();
        while !world.is_done() {
            assess(&world, &mut safety);
            prop_assert_eq!(safety.len(), world.actions().len());
            let a = policy.act(&world);
            prop_assert!(a < world.actions().len());
            if safety.iter().any(|s| s.allowed(&shield)) {
                prop_assert!(safety[a].allowed(&shield), "step {}: chose {a}, {:?}", world.steps(), safety[a]);
            }
            world.step(a);
        }
    }
}

#[test]
fn the_shield_removes_collisions_and_zone_entries_of_a_random_network() {
    let cfg = EnvConfig::default();
    let generator = GeneratorConfig {
        others: Range::new(10, 10),
        ..GeneratorConfig::default()
    };
    let file = random_policy_file(&cfg, 7);
    let (mut plain, mut shielded) = ((0, 0), (0, 0));
    for i in 0..60 {
        let s = generate(&generator, &mut stream(3, i)).unwrap();
        let a = evaluate(&cfg, &s, &mut QPolicy::from_file(&file).unwrap()).unwrap();
        let b = evaluate(
            &cfg,
            &s,
            &mut Shielded::new(QPolicy::from_file(&file).unwrap(), ShieldConfig::default()),
        )
        .unwrap();
        plain.0 += u32::from(a.collided_uav);
        plain.1 += u32::from(a.collided_zone);
        shielded.0 += u32::from(b.collided_uav);
        shielded.1 += u32::from(b.collided_zone);
    }
    // A random network wanders into zones, edges and UAVs; the shielded one almost never does.
    assert!(
        plain.0 + plain.1 >= 20,
        "the random network should fail often: {plain:?}"
    );
    assert!(
        shielded.1 <= 1,
        "zone entries behind the shield: {shielded:?}"
    );
    assert!(
        shielded.0 * 3 <= plain.0.max(1),
        "UAV collisions: plain {plain:?}, shielded {shielded:?}"
    );
}

#[test]
fn the_straight_baseline_behind_the_shield_avoids_what_it_used_to_hit() {
    use uav_core::policy::{GoalScores, Straight};
    // In the calibrated world the other UAVs avoid a straight line themselves; the worst-case
    // preset, where they graze it, shows what the shield alone does.
    let cfg = EnvConfig {
        others: uav_core::config::OthersPreset::NonCooperative.config(),
        ..EnvConfig::default()
    };
    let generator = GeneratorConfig {
        others: Range::new(10, 10),
        ..GeneratorConfig::default()
    };
    let (mut plain, mut shielded) = ((0, 0, 0), (0, 0, 0));
    for i in 0..80 {
        let s = generate(&generator, &mut stream(5, i)).unwrap();
        let a = evaluate(&cfg, &s, &mut Straight).unwrap();
        let b = evaluate(
            &cfg,
            &s,
            &mut Shielded::new(GoalScores::default(), ShieldConfig::default()),
        )
        .unwrap();
        plain = (
            plain.0 + u32::from(a.collided_uav),
            plain.1 + u32::from(a.collided_zone),
            plain.2 + u32::from(a.arrived),
        );
        shielded = (
            shielded.0 + u32::from(b.collided_uav),
            shielded.1 + u32::from(b.collided_zone),
            shielded.2 + u32::from(b.arrived),
        );
    }
    // Straight lines between the departure and landing areas miss the map's zones but meet
    // UAVs; behind the shield they meet far fewer, enter no zone, and still arrive.
    assert!(
        plain.0 >= 20,
        "plain straight lines should meet UAVs: {plain:?}"
    );
    assert_eq!(
        shielded.1, 0,
        "zone entries behind the shield: {shielded:?}"
    );
    assert!(
        shielded.0 * 4 <= plain.0,
        "UAV collisions: plain {plain:?}, shielded {shielded:?}"
    );
    assert!(shielded.2 >= 76, "arrivals behind the shield: {shielded:?}");
}
