use super::*;
use crate::actions::{Action, ActionIndex};
use crate::scenario::{NodeSpec, OtherSpec, open_scenario};
use std::f64::consts::PI;

fn world(s: &Scenario) -> World {
    World::new(&EnvConfig::default(), s).unwrap()
}

/// Index of (speed index, rotation index) in the default set: speeds 0..5 step 1.25,
/// rotations -π/3..π/3 step π/9 (index 3 is straight on).
fn act(w: &World, speed: usize, rot: usize) -> ActionIndex {
    w.actions().index_of(speed, rot)
}

#[test]
fn flying_straight_arrives_and_stops_at_the_destination() {
    let s = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(33.0, 50.0));
    let mut w = world(&s);
    assert_eq!(w.uav().heading, 0.0);
    let full = act(&w, 4, 3);
    let mut steps = 0;
    while !w.is_done() {
        let out = w.step(full);
        steps += 1;
        assert!(out.reward.is_finite());
    }
    // 23 units at 5/s: within 1.0 of the goal after 22 units, i.e. at t = 4.4 s.
    assert_eq!(steps, 5);
    assert!(w.status().arrived && w.status().success());
    assert!((w.status().mission_time_s.unwrap() - 4.4).abs() < 1e-9);
    assert_eq!(w.uav().position, Vec2::new(33.0, 50.0));
    assert_eq!(w.uav().velocity, Vec2::ZERO);
    let last = w.last_step().unwrap();
    assert!(last.arrived && last.terminal && !last.truncated);
    assert_eq!(last.terms.arrival, 30.0);
}

#[test]
fn a_step_never_breaks_the_kinematic_limits() {
    let s = open_scenario(Vec2::new(50.0, 50.0), Vec2::new(95.0, 95.0));
    let mut w = world(&s);
    for a in 0..w.actions().len() {
        let mut w2 = w.clone();
        let before = w2.uav().heading;
        w2.step(a);
        let turn = wrap_angle(w2.uav().heading - before).abs();
        assert!(turn <= PI / 3.0 + 1e-12, "action {a} turned {turn}");
        assert!(w2.uav().velocity.length() <= 5.0 + 1e-12);
    }
    // Explicit actions beyond the limits are clamped.
    let out = w.step_action(Action {
        speed: 50.0,
        rotation: 3.0,
    });
    assert!(!out.done);
    assert!((w.uav().velocity.length() - 5.0).abs() < 1e-12);
    assert!((w.uav().heading - (PI / 4.0 + PI / 3.0)).abs() < 1e-12);
}

#[test]
fn the_deadline_ends_the_episode() {
    let mut s = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    s.deadline_s = 3.0;
    let mut w = world(&s);
    let hover = act(&w, 0, 3);
    assert!(!w.step(hover).done);
    assert!(!w.step(hover).done);
    let out = w.step(hover);
    assert!(out.done && out.truncated && !out.terminal);
    assert!(w.status().timed_out && !w.status().success());
    assert_eq!(w.status().mission_time_s, Some(3.0));
    // The deadline term: 80 away needs 16 s, 0 s left: 0.5 · (0 − 16).
    assert!((out.terms.deadline - -8.0).abs() < 1e-9);
    // Stepping after the end changes nothing.
    let before = w.uav().position;
    let after = w.step(act(&w, 4, 3));
    assert!(after.done && after.reward == 0.0);
    assert_eq!(w.uav().position, before);
    assert_eq!(w.steps(), 3);
}

#[test]
fn entering_a_zone_or_leaving_the_area_is_marked_not_terminal() {
    let mut s = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    s.no_fly_zones = vec![Zone::Rect(Rect::new(
        Vec2::new(18.0, 45.0),
        Vec2::new(22.0, 55.0),
    ))];
    let mut w = world(&s);
    let full = act(&w, 4, 3);
    assert!(!w.step(full).entered_zone); // x = 15
    let out = w.step(full); // x = 20: inside
    assert!(out.entered_zone && !out.done);
    assert_eq!(out.terms.zone, -10.0);
    assert!(w.status().collided_zone);
    // Leaving the area counts as a zone.
    let mut s = open_scenario(Vec2::new(2.0, 50.0), Vec2::new(90.0, 50.0));
    s.uav.heading = Some(PI);
    let mut w = world(&s);
    let out = w.step(full);
    assert!(out.entered_zone, "x = -3 is outside the area");
    // With terminal_on_zone the entry ends the episode.
    let mut cfg = EnvConfig::default();
    cfg.world.terminal_on_zone = true;
    let mut w = World::new(&cfg, &s).unwrap();
    let out = w.step(full);
    assert!(out.done && out.terminal);
}

#[test]
fn a_blind_other_uav_on_the_path_collides() {
    let mut s = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    // Hovering other UAV (its destination is where it is) right on the path, 12 ahead.
    s.others = vec![OtherSpec {
        start: Vec2::new(22.0, 50.0),
        destination: Vec2::new(22.0, 50.0),
        radius: 1.0,
        preferred_speed: 0.0,
    }];
    let mut cfg = EnvConfig::default();
    cfg.others.sense_typical = false;
    let mut w = World::new(&cfg, &s).unwrap();
    let full = act(&w, 4, 3);
    let o1 = w.step(full); // 10 → 15: clearance to 22 is 7 − 2 = 5
    assert!(
        (o1.min_clearance - 5.0).abs() < 1e-3,
        "{}",
        o1.min_clearance
    );
    assert!(!o1.collided_uav && o1.terms.collision == 0.0);
    let o2 = w.step(full); // 15 → 20: clearance 0 at x = 20
    let o3 = w.step(full); // 20 → 25 passes through x = 22
    assert!(o2.collided_uav || o3.collided_uav);
    assert!(o3.min_clearance < 0.0 && o3.terms.collision == -10.0);
    assert!(w.status().collided_uav && !w.status().done);
}

#[test]
fn clearance_uses_the_closest_approach_within_the_step() {
    // Two UAVs cross: the typical UAV along +x, the other along -x on the same line; they
    // meet mid-step though both end points are far apart.
    let mut s = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(20.0, 50.0),
        destination: Vec2::new(0.5, 50.0),
        radius: 1.0,
        preferred_speed: 5.0,
    }];
    let mut cfg = EnvConfig::default();
    cfg.others.sense_typical = false;
    cfg.others.perturbation = 0.0;
    let mut w = World::new(&cfg, &s).unwrap();
    let out = w.step(act(&w, 4, 3));
    // After the step: typical at 15, other at 15 too: they met at the end. Check the
    // clearance is the centre distance at closest approach minus the radii: 0 − 2.
    assert!(
        (out.min_clearance - -2.0).abs() < 1e-9,
        "{}",
        out.min_clearance
    );
    assert!(out.collided_uav);
}

#[test]
fn other_uavs_avoid_a_typical_uav_they_can_sense() {
    // A slow other UAV heading straight at a hovering typical UAV steers around it.
    let mut s = open_scenario(Vec2::new(50.0, 50.0), Vec2::new(95.0, 95.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(62.0, 50.0),
        destination: Vec2::new(30.0, 50.0),
        radius: 1.0,
        preferred_speed: 1.0,
    }];
    let mut w = world(&s);
    let hover = act(&w, 0, 3);
    let mut min = f64::INFINITY;
    for _ in 0..40 {
        min = min.min(w.step(hover).min_clearance);
    }
    // ORCA leaves half the avoidance to the typical UAV, so against a hovering one it only
    // grazes (SPEC: avoidance is the typical UAV's job); it does steer around it.
    assert!(
        min > -0.1,
        "the sensing UAV flew into the hovering one: {min}"
    );
    assert!(w.others()[0].position.x < 45.0, "it got past");
    // Blind, it flies straight through.
    let mut cfg = EnvConfig::default();
    cfg.others.sense_typical = false;
    let mut w = World::new(&cfg, &s).unwrap();
    let mut blind_min = f64::INFINITY;
    for _ in 0..40 {
        blind_min = blind_min.min(w.step(hover).min_clearance);
    }
    assert!(blind_min < -1.9, "{blind_min}");
}

#[test]
fn hovering_above_a_node_collects_its_data() {
    let mut s = open_scenario(Vec2::new(20.0, 20.0), Vec2::new(90.0, 90.0));
    s.nodes = vec![
        NodeSpec {
            position: Vec2::new(20.0, 20.0),
            data: 1.0,
        },
        NodeSpec {
            position: Vec2::new(80.0, 20.0),
            data: 1.0,
        },
    ];
    let mut w = world(&s);
    let hover = act(&w, 0, 3);
    let out = w.step(hover);
    // 0.58839 units per second directly below; the far node (60 away) is out of coverage.
    assert!((out.collected - 0.588_39).abs() < 1e-5, "{}", out.collected);
    assert_eq!(out.scheduled, Some(0));
    assert!((out.terms.data - out.collected).abs() < 1e-15);
    let out = w.step(hover);
    assert!((out.collected - (1.0 - 0.588_39)).abs() < 1e-5);
    assert_eq!(w.nodes()[0].remaining, 0.0);
    // The far node is the only active one now, but out of range: nothing flows.
    let out = w.step(hover);
    assert_eq!(out.collected, 0.0);
    assert_eq!(out.scheduled, None);
    assert!((w.collected() - 1.0).abs() < 1e-12);
}

#[test]
fn other_uavs_draw_new_destinations_on_arrival() {
    let mut s = open_scenario(Vec2::new(5.0, 5.0), Vec2::new(95.0, 95.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(50.0, 50.0),
        destination: Vec2::new(52.0, 50.0),
        radius: 1.0,
        preferred_speed: 5.0,
    }];
    let mut w = world(&s);
    let hover = act(&w, 0, 3);
    w.step(hover);
    assert_ne!(w.others()[0].destination, Vec2::new(52.0, 50.0));
    assert_eq!(w.others().len(), 1);
}

#[test]
fn the_same_seed_gives_the_same_episode() {
    let mut rng = crate::rng::stream(4, 0);
    let s =
        crate::scenario::generate(&crate::config::GeneratorConfig::default(), &mut rng).unwrap();
    let run = || {
        let mut w = world(&s);
        let mut trace = Vec::new();
        let mut i = 0;
        while !w.is_done() {
            let out = w.step((i * 7 + 3) % 35);
            trace.push((
                w.uav().position,
                out.reward,
                w.others().iter().map(|o| o.position).collect::<Vec<_>>(),
            ));
            i += 1;
        }
        trace
    };
    assert_eq!(run(), run());
}

#[test]
fn bad_configs_are_named() {
    let s = open_scenario(Vec2::new(5.0, 5.0), Vec2::new(95.0, 95.0));
    let mut cfg = EnvConfig::default();
    cfg.world.dt = 0.0;
    assert_eq!(
        World::new(&cfg, &s).unwrap_err().to_string(),
        "config.world.dt: must be > 0, got 0"
    );
    let mut cfg = EnvConfig::default();
    cfg.motion.speeds.push(7.0);
    assert!(
        World::new(&cfg, &s)
            .unwrap_err()
            .to_string()
            .starts_with("motion.speeds[5]")
    );
    // Counts that size the observation are bounded (a hostile --config is refused, not
    // allocated).
    let mut cfg = EnvConfig::default();
    cfg.sensing.max_nodes = usize::MAX;
    assert_eq!(
        World::new(&cfg, &s).unwrap_err().to_string(),
        format!(
            "config.sensing.max_nodes: must be <= 200, got {}",
            usize::MAX
        )
    );
    let mut cfg = EnvConfig::default();
    cfg.sensing.rays = 361;
    assert_eq!(
        World::new(&cfg, &s).unwrap_err().to_string(),
        "config.sensing.rays: must be <= 360, got 361"
    );
    let mut cfg = EnvConfig::default();
    cfg.sensing.max_neighbors = 200;
    cfg.sensing.max_nodes = 200;
    cfg.sensing.rays = 360;
    assert!(World::new(&cfg, &s).is_ok(), "the largest allowed counts");
}

/// One other UAV flying head-on at `speed` at the typical UAV, which flies straight at full
/// speed: the smallest clearance of the encounter.
fn head_on_clearance(others: crate::config::OthersConfig, speed: f64) -> f64 {
    let mut s = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(90.0, 50.0),
        destination: Vec2::new(10.0, 50.0),
        radius: 1.0,
        preferred_speed: speed,
    }];
    let cfg = EnvConfig {
        others,
        ..EnvConfig::default()
    };
    let mut w = World::new(&cfg, &s).unwrap();
    let straight = act(&w, 4, 3);
    let mut min = f64::INFINITY;
    while !w.is_done() {
        min = min.min(w.step(straight).min_clearance);
    }
    assert!(w.status().arrived, "the typical UAV flies straight through");
    min
}

#[test]
fn head_on_the_calibrated_others_keep_clear_and_the_non_cooperative_ones_graze() {
    use crate::config::OthersPreset;
    // Preferred speeds 1-4 of the paper's range [1, 5]. (At 5, the others' maximum, closing at
    // 10 per second, the calibrated pass overlaps by 0.025: docs/CALIBRATION.md.)
    for speed in [1.0, 2.0, 3.0, 4.0] {
        let calibrated = head_on_clearance(OthersPreset::Calibrated.config(), speed);
        assert!(
            calibrated > 0.05,
            "calibrated, speed {speed}: the pass comes within {calibrated} of contact"
        );
        // Without the margin and with a one-step-late sensor, ORCA takes half of the
        // avoidance, too late: a collision by the paper's rule (d <= r + r_j).
        let old = head_on_clearance(OthersPreset::NonCooperative.config(), speed);
        assert!(
            old <= 0.0,
            "non-cooperative, speed {speed}: clearance {old}"
        );
    }
}

#[test]
fn substeps_are_recorded_between_the_steps_end_points() {
    let mut s = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(90.0, 52.0),
        destination: Vec2::new(10.0, 52.0),
        radius: 1.0,
        preferred_speed: 4.0,
    }];
    let mut w = world(&s);
    let k = w.config().others.orca_substeps as usize;
    assert!(
        k > 1,
        "the calibrated world takes several ORCA sub-steps per step"
    );
    let start = w.others()[0].position;
    let p0 = w.uav().position;
    w.step(act(&w, 4, 3));
    let subs: Vec<_> = w.substeps().map(|(t, p, o)| (t, p, o.to_vec())).collect();
    assert_eq!(subs.len(), k - 1);
    for (i, (t, p, o)) in subs.iter().enumerate() {
        let frac = (i + 1) as f64 / k as f64;
        assert!((t - frac).abs() < 1e-12);
        assert!(
            (*p - (p0 + Vec2::new(5.0 * frac, 0.0))).length() < 1e-9,
            "{p}"
        );
        assert_eq!(o.len(), 1);
        // The other UAV is somewhere between its start and its end of step.
        assert!(o[0].x < start.x && o[0].x > w.others()[0].position.x);
    }
    let mut single = EnvConfig::default();
    single.others.orca_substeps = 1;
    let mut w1 = World::new(&single, &s).unwrap();
    w1.step(act(&w1, 4, 3));
    assert_eq!(w1.substeps().len(), 0);
}

mod team;
