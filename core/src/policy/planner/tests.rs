//! The planner's unit tests.
use super::*;
use crate::config::EnvConfig;
use crate::geometry::{Rect, Zone};
use crate::scenario::Scenario;

use crate::policy::tests::scenario_with as scenario;

fn fly(s: &Scenario) -> (World, Planner) {
    let mut w = World::new(&EnvConfig::default(), s).unwrap();
    let mut p = Planner::default();
    Policy::reset(&mut p, &w);
    while !w.is_done() {
        let a = p.act(&w);
        w.step(a);
    }
    (w, p)
}

#[test]
fn two_opt_untangles_a_crossing_order() {
    // Nearest neighbour from (5, 5): (20, 20), then (80, 20) (a tie with (20, 80) broken by
    // index), (80, 80), (20, 80), and a long last leg to (95, 95): 277.7. 2-opt reverses the
    // last two: (20, 20) (80, 20) (20, 80) (80, 80), 247.3, the optimum.
    let s = scenario(
        &[
            (20.0, 20.0, 1.0),
            (80.0, 20.0, 1.0),
            (20.0, 80.0, 1.0),
            (80.0, 80.0, 1.0),
        ],
        vec![],
        400.0,
    );
    let w = World::new(&EnvConfig::default(), &s).unwrap();
    let mut p = Planner::default();
    Policy::reset(&mut p, &w);
    let len = |order: &[usize]| {
        let mut at = s.uav.start;
        let mut l = 0.0;
        for &i in order {
            l += (s.nodes[i].position - at).length();
            at = s.nodes[i].position;
        }
        l + (s.uav.destination - at).length()
    };
    let mut nn = Planner::new(PlannerConfig {
        two_opt: false,
        ..PlannerConfig::default()
    });
    Policy::reset(&mut nn, &w);
    assert_eq!(nn.order(), &[0, 1, 3, 2]);
    assert_eq!(p.order(), &[0, 1, 2, 3]);
    // Every node appears once.
    let mut sorted = p.order().to_vec();
    sorted.sort();
    assert_eq!(sorted, vec![0, 1, 2, 3]);
    let best = 2.0 * 15.0f64.hypot(15.0) + 60.0 + 60.0f64.hypot(60.0) + 60.0;
    assert!(
        (len(p.order()) - best).abs() < 1e-6,
        "{} vs {best}",
        len(p.order())
    );
}

#[test]
fn collects_everything_and_keeps_out_of_zones() {
    let zones = vec![Zone::Rect(Rect::new(
        Vec2::new(30.0, 30.0),
        Vec2::new(60.0, 60.0),
    ))];
    // One node inside the zone, one behind it.
    let s = scenario(
        &[(45.0, 45.0, 2.0), (70.0, 70.0, 2.0), (20.0, 80.0, 2.0)],
        zones.clone(),
        200.0,
    );
    let mut w = World::new(&EnvConfig::default(), &s).unwrap();
    let mut p = Planner::default();
    Policy::reset(&mut p, &w);
    let inside = p.collection_points()[0];
    assert!(!zones[0].contains(inside) && (inside - Vec2::new(45.0, 45.0)).length() > 15.0);
    while !w.is_done() {
        let a = p.act(&w);
        w.step(a);
        assert!(
            !w.in_zone(w.uav().position),
            "entered a zone at {}",
            w.uav().position
        );
    }
    assert!(w.status().success(), "{:?}", w.status());
    assert!(
        (w.collected() - 6.0).abs() < 1e-9,
        "collected {}",
        w.collected()
    );
}

#[test]
fn skips_nodes_rather_than_miss_the_deadline() {
    // Far corners with much data and a tight deadline: the planner must give some up.
    let s = scenario(
        &[(95.0, 5.0, 3.0), (5.0, 95.0, 3.0), (50.0, 50.0, 3.0)],
        vec![],
        45.0,
    );
    let (w, p) = fly(&s);
    assert!(
        w.status().arrived && !w.status().timed_out,
        "{:?}",
        w.status()
    );
    assert!((0..3).any(|i| p.skipped(i)));
    assert!(w.collected() > 0.0);
}
