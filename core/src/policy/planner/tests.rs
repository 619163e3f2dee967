//! The planner's unit tests.
use super::*;
use crate::config::EnvConfig;
use crate::geometry::{Rect, Zone};
use crate::roadmap::Roadmap;
use crate::scenario::Scenario;

use crate::policy::tests::scenario_with as scenario;

fn fly(s: &Scenario) -> (World, Planner) {
    fly_with(s, Planner::default())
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
    let mut p = Planner::new(PlannerConfig::hover());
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
        ..PlannerConfig::hover()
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

/// Flies `s` with `p` from reset to the end.
fn fly_with(s: &Scenario, mut p: Planner) -> (World, Planner) {
    let mut w = World::new(&EnvConfig::default(), s).unwrap();
    Policy::reset(&mut p, &w);
    while !w.is_done() {
        let a = p.act(&w);
        w.step(a);
    }
    (w, p)
}

#[test]
fn the_route_simulation_times_a_straight_flight_exactly() {
    // No data to collect: the route is the straight flight, (|p^D - p^S| - tolerance) / v_max.
    let s = scenario(&[], vec![], 200.0);
    let w = World::new(&EnvConfig::default(), &s).unwrap();
    let roadmap = Roadmap::new(w.zones(), w.area(), 3.0);
    let sim = route::RouteSim {
        radio: w.radio(),
        nodes: &[],
        roadmap: &roadmap,
        destination: s.uav.destination,
        goal_tolerance: 1.0,
        speed: 5.0,
        dt: 1.0,
        reach: 1.0,
    };
    let t = sim.time(
        s.uav.start,
        &[],
        &[],
        0.25,
        &mut route::SimScratch::default(),
    );
    let expect = ((s.uav.destination - s.uav.start).length() - 1.0) / 5.0;
    assert!((t - expect).abs() < 1e-9, "{t} vs {expect}");
}

#[test]
fn the_route_simulation_hovers_until_a_stop_is_empty_and_charges_what_is_left() {
    // One node on the way with 12 units: hovering above it at the rate there, S(0) = 0.5036,
    // log2(1.5036) = 0.5884 units/s, takes most of 12 / 0.5884 = 20.4 s (some flows on the
    // approach and on the way out, about 12 s in range); without a stop, what the straight
    // flight leaves costs LEFTOVER_PENALTY_S a unit.
    let s = scenario(&[(50.0, 50.0, 12.0)], vec![], 200.0);
    let w = World::new(&EnvConfig::default(), &s).unwrap();
    let roadmap = Roadmap::new(w.zones(), w.area(), 3.0);
    let nodes = [Vec2::new(50.0, 50.0)];
    let sim = route::RouteSim {
        radio: w.radio(),
        nodes: &nodes,
        roadmap: &roadmap,
        destination: s.uav.destination,
        goal_tolerance: 1.0,
        speed: 5.0,
        dt: 1.0,
        reach: 1.0,
    };
    let flight = ((s.uav.destination - s.uav.start).length() - 1.0) / 5.0;
    let mut scratch = route::SimScratch::default();
    let stop = [route::Stop {
        node: 0,
        waypoint: nodes[0],
    }];
    let t = sim.time(s.uav.start, &[12.0], &stop, 0.25, &mut scratch);
    assert!(
        t > flight + 5.0 && t < flight + 12.0 / 0.5884,
        "{t} (flight {flight})"
    );
    assert_eq!(
        sim.leftover(s.uav.start, &[12.0], &stop, 0.25, &mut scratch),
        None
    );
    let released = sim.time(s.uav.start, &[12.0], &[], 0.25, &mut scratch);
    assert!(released > route::LEFTOVER_PENALTY_S, "{released}");
    assert_eq!(
        sim.leftover(s.uav.start, &[12.0], &[], 0.25, &mut scratch),
        Some(0)
    );
}

#[test]
fn the_data_aware_planner_lands_with_everything_sooner_than_the_hovering_one() {
    // 60 random missions without other UAVs: both planners land with every unit; the
    // data-aware one flies about as its simulation planned and is much faster on the whole.
    let generator = crate::config::GeneratorConfig {
        others: crate::config::Range::new(0, 0),
        ..Default::default()
    };
    let (mut hover, mut aware, mut planned) = (0.0, 0.0, 0.0);
    for i in 0..60 {
        let s = crate::scenario::generate(&generator, &mut crate::rng::stream(99, i)).unwrap();
        let (wh, _) = fly_with(&s, Planner::new(PlannerConfig::hover()));
        let (wa, pa) = fly_with(&s, Planner::default());
        for (k, w) in [&wh, &wa].into_iter().enumerate() {
            assert!(w.status().success(), "mission {i}: {:?}", w.status());
            let total: f64 = s.nodes.iter().map(|n| n.data).sum();
            assert!(
                (w.collected() - total).abs() < 1e-9,
                "mission {i}, planner {k}: {} of {total}",
                w.collected()
            );
        }
        hover += wh.time_s();
        aware += wa.time_s();
        planned += pa.planned_time_s().expect("the data-aware planner plans");
    }
    assert!(
        aware < 0.9 * hover,
        "data-aware {aware} s, hovering {hover} s"
    );
    // The flight takes a little longer than planned (whole steps, turn limits), less the
    // 5 % more data than there is that the plan provides for.
    assert!(
        aware > 0.95 * planned && aware < 1.1 * planned,
        "flown {aware} s, planned {planned} s"
    );
}

#[test]
fn a_node_the_rest_of_the_route_would_miss_gets_a_stop_back() {
    // A node far off the way, taken out of the route by hand (as if its data had been
    // expected on the way and the flight went elsewhere): the next decision gives it a stop.
    let s = scenario(&[(90.0, 10.0, 2.0), (50.0, 50.0, 1.0)], vec![], 200.0);
    let w = World::new(&EnvConfig::default(), &s).unwrap();
    let mut p = Planner::default();
    Policy::reset(&mut p, &w);
    assert!(p.order().contains(&0), "{:?}", p.order());
    p.order.retain(|&i| i != 0);
    p.act(&w);
    assert!(p.order().contains(&0), "{:?}", p.order());
    let (w, _) = fly_with(&s, Planner::default());
    assert!(w.status().success() && (w.collected() - 3.0).abs() < 1e-9);
}
