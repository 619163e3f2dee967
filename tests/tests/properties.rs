//! Property tests of the invariants: no action breaks the kinematic limits, ORCA never exceeds
//! max speed, observations always have their length and are finite, scenario files round-trip,
//! and no input text makes the scenario parser panic.
#![cfg(not(target_arch = "wasm32"))]

use proptest::prelude::*;
use uav_core::config::{EnvConfig, GeneratorConfig, ObservationLayout, Range};
use uav_core::geometry::wrap_angle;
use uav_core::observation::{Observer, observation_len};
use uav_core::orca::{AgentState, Obstacles, Orca, OrcaParams};
use uav_core::rng::stream;
use uav_core::scenario::{Scenario, generate};
use uav_core::{Vec2, World};

fn scenario(seed: u64, others: u32) -> Scenario {
    let cfg = GeneratorConfig {
        others: Range::new(others, others),
        ..GeneratorConfig::default()
    };
    generate(&cfg, &mut stream(seed, 0)).expect("generates")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn no_action_sequence_breaks_the_kinematic_limits(seed in 0u64..10_000, others in 0u32..15, actions in prop::collection::vec(0usize..35, 1..120)) {
        let cfg = EnvConfig::default();
        let mut w = World::new(&cfg, &scenario(seed, others)).unwrap();
        for a in actions {
            if w.is_done() { break; }
            let before = *w.uav();
            let out = w.step(a);
            let after = w.uav();
            let turn = wrap_angle(after.heading - before.heading).abs();
            prop_assert!(turn <= cfg.motion.max_rotation + 1e-12, "turned {turn}");
            prop_assert!(after.velocity.length() <= cfg.motion.max_speed + 1e-12);
            // The position moved by at most v_max · Δt, plus the snap onto the destination.
            let moved = (after.position - before.position).length();
            prop_assert!(moved <= cfg.motion.max_speed * cfg.world.dt + cfg.world.goal_tolerance + 1e-9, "moved {moved}");
            prop_assert!(out.reward.is_finite());
            for o in w.others() {
                prop_assert!(o.velocity.length() <= cfg.others.max_speed * (1.0 + 1e-9));
            }
        }
    }

    #[test]
    fn orca_never_exceeds_max_speed(
        agents in prop::collection::vec((0.0f64..60.0, 0.0f64..60.0, -6.0f64..6.0, -6.0f64..6.0, 0.2f64..2.0, 0.1f64..6.0, -9.0f64..9.0, -9.0f64..9.0), 1..30),
        obstacle in any::<bool>(),
        max_neighbors in 0usize..12,
    ) {
        let agents: Vec<AgentState> = agents.into_iter().map(|(x, y, vx, vy, r, m, px, py)| AgentState {
            position: Vec2::new(x, y), velocity: Vec2::new(vx, vy), radius: r, max_speed: m, pref_velocity: Vec2::new(px, py), margin: 0.0,
        }).collect();
        let square = [Vec2::new(20.0, 20.0), Vec2::new(40.0, 20.0), Vec2::new(40.0, 40.0), Vec2::new(20.0, 40.0)];
        let obstacles = if obstacle { Obstacles::from_polygons([&square[..]]) } else { Obstacles::new() };
        let params = OrcaParams { neighbor_dist: 10.0, max_neighbors, time_horizon: 5.0, time_horizon_obst: 5.0, time_step: 1.0 };
        let mut out = Vec::new();
        Orca::new().new_velocities(&agents, agents.len(), &obstacles, &params, &mut out);
        for (a, v) in agents.iter().zip(&out) {
            prop_assert!(v.is_finite());
            prop_assert!(v.length() <= a.max_speed * (1.0 + 1e-9), "{} > {}", v.length(), a.max_speed);
        }
    }

    #[test]
    fn observations_have_their_length_and_are_finite(seed in 0u64..10_000, others in 0u32..25, mapped in any::<bool>(), steps in 0usize..60) {
        let mut cfg = EnvConfig::default();
        if mapped { cfg.sensing.layout = ObservationLayout::Mapped; }
        let mut w = World::new(&cfg, &scenario(seed, others)).unwrap();
        let mut obs = Observer::new();
        let mut out = Vec::new();
        for i in 0..steps {
            if w.is_done() { break; }
            w.step((i * 11 + seed as usize) % 35);
        }
        obs.observe(&w, &mut out);
        prop_assert_eq!(out.len(), observation_len(&cfg));
        prop_assert_eq!(out.len(), if mapped { 69 } else { 59 });
        prop_assert!(out.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn generated_scenarios_round_trip_through_json(seed in 0u64..100_000) {
        let s = scenario(seed, 6);
        prop_assert_eq!(Scenario::from_json(&s.to_json_pretty()).unwrap(), s.clone());
        prop_assert_eq!(Scenario::from_json(&s.to_json_line()).unwrap(), s);
    }

    #[test]
    fn the_parser_never_panics_on_garbage(text in ".{0,200}") {
        let _ = Scenario::from_json(&text);
    }

    #[test]
    fn the_parser_never_panics_on_mutated_scenarios(seed in 0u64..1000, cut in 0usize..2000, insert in "[\\[\\]{}:,\"0-9eE.+-]{0,6}") {
        let text = scenario(seed, 3).to_json_line();
        let at = cut.min(text.len());
        let at = (0..=at).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
        let mutated = format!("{}{}{}", &text[..at], insert, &text[at..]);
        match Scenario::from_json(&mutated) {
            Ok(s) => prop_assert!(s.validate().is_ok()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
