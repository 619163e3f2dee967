//! The classical planner (beyond the paper) on many random missions: it never enters a no-fly
//! zone and never misses the deadline on a feasible mission, and it collects the data.

use uav_core::config::{EnvConfig, GeneratorConfig, Range};
use uav_core::geometry::{Vec2, Zone};
use uav_core::metrics::Tally;
use uav_core::policy::PolicyChoice;
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::trajectory::{evaluate, run_with};
use uav_core::world::World;

fn fly(g: &GeneratorConfig, seed: u64, episodes: u64) -> Tally {
    let cfg = EnvConfig::default();
    let planner = PolicyChoice::planner();
    let mut tally = Tally::default();
    for i in 0..episodes {
        let s = generate(g, &mut stream(seed, i)).unwrap();
        let mut policy = planner.build();
        let o = evaluate(&cfg, &s, &mut policy).unwrap();
        assert!(
            !o.collided_zone,
            "mission {i} of seed {seed}: the planner entered a zone"
        );
        tally.add(&o);
    }
    tally
}

#[test]
fn alone_it_always_arrives_in_time_with_the_data() {
    // No other UAVs: every mission of the paper's randomisation is feasible (the straight line
    // takes about 26 s of the 100).
    let g = GeneratorConfig {
        others: Range::new(0, 0),
        ..GeneratorConfig::default()
    };
    let t = fly(&g, 41, 300);
    assert_eq!(t.timeouts, 0, "timeouts: {t:?}");
    assert_eq!(t.successes, 300);
    let s = t.summary();
    assert!(s.dr > 0.995, "DR {}", s.dr);
}

#[test]
fn in_traffic_it_keeps_out_of_zones_and_makes_the_deadline() {
    let t = fly(&GeneratorConfig::default(), 42, 300);
    let s = t.summary();
    assert!(t.timeouts <= 2, "timeouts: {t:?}");
    assert!(s.cr <= 0.02, "CR {}", s.cr);
    assert!(s.sr >= 0.97 && s.dr >= 0.99, "SR {} DR {}", s.sr, s.dr);
}

#[test]
fn without_the_shield_it_still_keeps_out_of_zones_and_off_the_edges() {
    // Flown alone (`planner-unshielded`) it knows nothing of the other UAVs, but it never
    // takes a step that ends (or passes its midpoint) in a zone or off the area: before its
    // actions were scored with the zones, corners passed at full speed and held headings cut
    // into a zone or over the edge in about 21 % of missions.
    let cfg = EnvConfig::default();
    use uav_core::policy::{PlannerStyle, PolicyKind};
    for style in [PlannerStyle::DataAware, PlannerStyle::Hover] {
        let choice = PolicyChoice::plain(PolicyKind::Planner(style));
        let mut tally = Tally::default();
        for i in 0..300 {
            let s = generate(&GeneratorConfig::default(), &mut stream(45, i)).unwrap();
            let mut world = World::new(&cfg, &s).unwrap();
            let o = run_with(&mut world, choice.build().as_mut(), |w| {
                assert!(
                    !w.in_zone(w.uav().position),
                    "mission {i}: inside a zone or off the area at {}",
                    w.uav().position
                )
            });
            tally.add(&o);
        }
        let s = tally.summary();
        assert_eq!(tally.timeouts, 0, "{style:?}: {tally:?}");
        assert!(s.dr >= 0.99, "{style:?}: DR {}", s.dr);
    }
}

#[test]
fn a_tight_deadline_makes_it_skip_nodes_not_miss_the_landing() {
    // 45 s leaves time for the flight to the landing area (about 26 s) but not for every node.
    let g = GeneratorConfig {
        others: Range::new(0, 0),
        deadline_s: 45.0,
        ..GeneratorConfig::default()
    };
    let t = fly(&g, 43, 200);
    assert_eq!(t.timeouts, 0, "timeouts: {t:?}");
    let s = t.summary();
    assert!(
        s.dr < 0.99,
        "with 45 s some data must be left behind (DR {})",
        s.dr
    );
}

#[test]
fn on_maps_it_has_never_seen_it_still_keeps_out() {
    // Zones moved around and a polygon added: the planner plans on whatever map it is given.
    for k in 0..40u64 {
        let shift = Vec2::new((k % 5) as f64 * 6.0 - 12.0, (k / 5 % 4) as f64 * 6.0 - 9.0);
        let mut zones: Vec<Zone> = uav_core::config::default_no_fly_zones()
            .iter()
            .map(|z| z.translated(shift))
            .collect();
        zones.push(
            serde_json::from_str(r#"{"polygon": [[50, 70], [70, 60], [80, 80], [60, 75]]}"#)
                .unwrap(),
        );
        let g = GeneratorConfig {
            no_fly_zones: zones,
            ..GeneratorConfig::default()
        };
        let s = generate(&g, &mut stream(44, k)).unwrap();
        let mut world = World::new(&EnvConfig::default(), &s).unwrap();
        let mut policy = PolicyChoice::planner().build();
        let o = run_with(&mut world, policy.as_mut(), |w| {
            assert!(
                !w.in_zone(w.uav().position),
                "map {k}: inside a zone at {}",
                w.uav().position
            )
        });
        assert!(o.arrived, "map {k}: {o:?}");
    }
}

#[test]
fn explaining_a_decision_changes_nothing_and_names_the_next_action() {
    use uav_core::policy::{PlannerStyle, PolicyKind};
    use uav_core::trajectory::Outcome;
    let cfg = EnvConfig::default();
    let g = GeneratorConfig::default();
    for (choice, shielded) in [
        (PolicyChoice::planner(), true),
        (PolicyChoice::planner_hover(), true),
        (
            PolicyChoice::plain(PolicyKind::Planner(PlannerStyle::DataAware)),
            false,
        ),
    ] {
        for i in 0..4 {
            let s = generate(&g, &mut stream(17, i)).unwrap();
            let mut quiet = World::new(&cfg, &s).unwrap();
            let expected = run_with(&mut quiet, &mut choice.build(), |_| {});
            let mut w = World::new(&cfg, &s).unwrap();
            let mut policy = choice.build();
            policy.reset(&w);
            while !w.is_done() {
                let e = policy.explain(&w).expect("the planner explains itself");
                let a = policy.act(&w);
                assert_eq!(e.chosen, a, "mission {i}: explained the wrong action");
                assert_eq!(e.scores.len(), w.actions().len());
                assert!(e.target.is_some());
                if shielded {
                    assert_eq!(e.vetoed.len(), w.actions().len());
                    assert!(!e.vetoed[a] || e.vetoed.iter().all(|&v| v));
                } else {
                    assert!(e.vetoed.is_empty());
                }
                w.step(a);
            }
            assert_eq!(
                Outcome::of(&w),
                expected,
                "mission {i}: explaining changed the flight"
            );
        }
    }
}
