use super::*;
use crate::config::EnvConfig;
use crate::geometry::{Rect, Zone};
use crate::scenario::{NodeSpec, OtherSpec, Scenario, open_scenario};
use std::f64::consts::PI;

fn observe(cfg: &EnvConfig, s: &Scenario) -> Vec<f32> {
    let w = World::new(cfg, s).unwrap();
    let mut out = Vec::new();
    Observer::new().observe(&w, &mut out);
    assert_eq!(out.len(), observation_len(cfg));
    out
}

/// What `member` observes of `w` under `cfg`'s sensing, noiseless; of `cfg`'s length.
pub(super) fn member_view(
    obs: &mut Observer,
    w: &World,
    member: usize,
    cfg: &EnvConfig,
) -> Vec<f32> {
    let mut out = Vec::new();
    obs.observe_member(
        w,
        member,
        &cfg.sensing,
        SensingNoise::default(),
        None,
        &mut out,
    );
    assert_eq!(out.len(), observation_len(cfg));
    out
}

fn close(a: f32, b: f64) -> bool {
    (a as f64 - b).abs() < 1e-4 * (1.0 + b.abs())
}

#[test]
fn lengths_of_the_five_layouts() {
    let mut cfg = EnvConfig::default();
    assert_eq!(observation_len(&cfg), 59);
    assert_eq!(feature_names(&cfg).len(), 59);
    cfg.sensing.layout = ObservationLayout::Mapped;
    assert_eq!(observation_len(&cfg), 69);
    assert_eq!(feature_names(&cfg).len(), 69);
    cfg.sensing.layout = ObservationLayout::Flagged;
    assert_eq!(observation_len(&cfg), 69 + 35);
    assert_eq!(feature_names(&cfg).len(), 104);
    assert_eq!(feature_names(&cfg)[69], "zone_flag0");
    cfg.sensing.layout = ObservationLayout::Guarded;
    assert_eq!(observation_len(&cfg), 69 + 2 * 35);
    assert_eq!(feature_names(&cfg)[104], "clearance0");
    assert_eq!(feature_names(&cfg).len(), observation_len(&cfg));
    cfg.sensing.layout = ObservationLayout::GuardedAll;
    assert_eq!(observation_len(&cfg), 69 + 2 * 35);
    assert_eq!(feature_names(&cfg)[104], "clearance0");
    assert_eq!(feature_names(&cfg).len(), observation_len(&cfg));
    cfg.sensing.layout = ObservationLayout::Flagged;
    cfg.motion.speeds.pop();
    assert_eq!(observation_len(&cfg), 69 + 28, "one flag per action");
}

#[test]
fn own_block_is_destination_aligned() {
    let mut s = open_scenario(Vec2::new(10.0, 10.0), Vec2::new(10.0, 90.0));
    s.uav.heading = Some(0.0); // facing +x while the destination is straight up
    let o = observe(&EnvConfig::default(), &s);
    // Velocity 0 at rest; destination 80 ahead on the frame's x-axis; p̃gy = 0; a_g = 0.
    assert_eq!(&o[0..2], &[0.0, 0.0]);
    assert!(close(o[2], 80.0) && o[3].abs() < 1e-5 && close(o[4], 80.0) && o[5].abs() < 1e-6);
    assert_eq!((o[6], o[7]), (1.0, 5.0));
    // Heading 0 in a frame rotated by π/2: θ̃ = −π/2.
    assert!(close(o[8], -PI / 2.0));
    assert_eq!(o[58], 100.0);
}

#[test]
fn neighbours_are_the_nearest_sensed_ones_rotated_into_the_frame() {
    let mut s = open_scenario(Vec2::new(10.0, 10.0), Vec2::new(10.0, 90.0)); // frame x = world +y
    s.others = vec![
        OtherSpec {
            start: Vec2::new(19.0, 10.0),
            destination: Vec2::new(90.0, 10.0),
            radius: 0.5,
            preferred_speed: 2.0,
        }, // 9 away, to the right
        OtherSpec {
            start: Vec2::new(10.0, 13.0),
            destination: Vec2::new(10.0, 50.0),
            radius: 1.5,
            preferred_speed: 2.0,
        }, // 3 ahead
        OtherSpec {
            start: Vec2::new(10.0, 5.0),
            destination: Vec2::new(10.0, 0.5),
            radius: 1.0,
            preferred_speed: 2.0,
        }, // 5 behind
        OtherSpec {
            start: Vec2::new(30.0, 30.0),
            destination: Vec2::new(50.0, 50.0),
            radius: 1.0,
            preferred_speed: 2.0,
        }, // not sensed
    ];
    let o = observe(&EnvConfig::default(), &s);
    let n0 = &o[9..16];
    let n1 = &o[16..23];
    // Nearest: 3 ahead → (3, 0), distance 3, angle 0, radius 1.5.
    assert!(
        close(n0[0], 3.0)
            && n0[1].abs() < 1e-5
            && close(n0[4], 3.0)
            && n0[5].abs() < 1e-5
            && n0[6] == 1.5
    );
    // Second: 5 behind → (−5, 0), angle π.
    assert!(
        close(n1[0], -5.0) && n1[1].abs() < 1e-5 && close(n1[4], 5.0) && close(n1[5].abs(), PI)
    );
}

#[test]
fn missing_neighbours_and_nodes_are_zero_padded() {
    let mut s = open_scenario(Vec2::new(10.0, 10.0), Vec2::new(90.0, 10.0));
    s.nodes = vec![NodeSpec {
        position: Vec2::new(10.0, 30.0),
        data: 2.0,
    }];
    let o = observe(&EnvConfig::default(), &s);
    assert!(o[9..23].iter().all(|&x| x == 0.0));
    assert!(o[30..58].iter().all(|&x| x == 0.0));
}

#[test]
fn node_block_has_power_and_link() {
    let mut s = open_scenario(Vec2::new(10.0, 10.0), Vec2::new(90.0, 10.0)); // frame = world
    s.nodes = vec![
        NodeSpec {
            position: Vec2::new(50.0, 10.0),
            data: 1.0,
        }, // 40 ahead: out of coverage
        NodeSpec {
            position: Vec2::new(10.0, 30.0),
            data: 2.0,
        }, // 20 to the left: covered
    ];
    let cfg = EnvConfig::default();
    let o = observe(&cfg, &s);
    let first = &o[23..30];
    let radio = crate::radio::Radio::new(&cfg.radio, 50.0, -5.0);
    // Nearest first: the node 20 away on the left, at angle π/2.
    assert!(
        first[0].abs() < 1e-5
            && close(first[1], 20.0)
            && close(first[2], 20.0)
            && close(first[3], PI / 2.0)
    );
    assert_eq!(first[4], 2.0);
    assert!(close(first[5], radio.received_power(400.0)));
    assert_eq!(first[6], 1.0);
    let second = &o[30..37];
    assert!(close(second[0], 40.0) && second[4] == 1.0 && second[6] == 0.0);
    // dBm scale.
    let mut cfg = EnvConfig::default();
    cfg.sensing.power_scale = PowerScale::Dbm;
    let o = observe(&cfg, &s);
    assert!(close(
        o[28],
        10.0 * (radio.received_power(400.0) / 1e-3).log10()
    ));
}

#[test]
fn mapped_layout_reads_ranges_and_position() {
    let mut s = open_scenario(Vec2::new(25.0, 60.0), Vec2::new(95.0, 60.0)); // frame = world
    s.no_fly_zones = vec![Zone::Rect(Rect::new(
        Vec2::new(30.0, 55.0),
        Vec2::new(45.0, 75.0),
    ))];
    let mut cfg = EnvConfig::default();
    cfg.sensing.layout = ObservationLayout::Mapped;
    let o = observe(&cfg, &s);
    let rays = &o[59..67];
    assert!(
        close(rays[0], 5.0),
        "east hits the zone at x = 30: {rays:?}"
    );
    assert!(
        close(rays[2], 20.0),
        "north: the edge is 40 away, capped at 20"
    );
    assert!(close(rays[4], 20.0), "west: 25 to the edge, capped");
    // North-east at 45°: the zone's left edge x = 30 is 5 away in x → 5·√2.
    assert!(close(rays[1], 5.0 * 2f64.sqrt()));
    assert!(close(o[67], 0.25) && close(o[68], 0.6));
}

#[test]
fn flagged_layout_marks_the_actions_whose_step_enters_a_zone_or_leaves_the_area() {
    // At (25, 60) heading east, towards the destination; a zone from x = 28 on. Straight on,
    // 5 units a step ends at x = 30 (inside), 3.75 at 28.75 (inside), 2.5 at 27.5 (outside).
    let mut s = open_scenario(Vec2::new(25.0, 60.0), Vec2::new(95.0, 60.0));
    s.no_fly_zones = vec![Zone::Rect(Rect::new(
        Vec2::new(28.0, 50.0),
        Vec2::new(45.0, 70.0),
    ))];
    let mut cfg = EnvConfig::default();
    cfg.sensing.layout = ObservationLayout::Flagged;
    let o = observe(&cfg, &s);
    assert_eq!(o.len(), 104);
    let flags = &o[69..];
    let w = World::new(&cfg, &s).unwrap();
    let set = w.actions();
    let straight = 3; // rotation index of 0 rad
    assert_eq!(
        flags[set.index_of(4, straight)],
        1.0,
        "5 units east ends at x = 30"
    );
    assert_eq!(
        flags[set.index_of(3, straight)],
        1.0,
        "3.75 ends at x = 28.75"
    );
    assert_eq!(
        flags[set.index_of(2, straight)],
        0.0,
        "2.5 ends at x = 27.5"
    );
    assert_eq!(
        flags[set.index_of(0, straight)],
        0.0,
        "hovering stays outside"
    );
    // Turning 60° left at full speed ends at (27.5, 64.33): outside.
    assert_eq!(flags[set.index_of(4, 6)], 0.0);
    // The flags are the shield's zone test, action by action, and the first 69 floats are
    // the mapped layout's.
    let mut safety = Vec::new();
    crate::lookahead::assess(&w, &mut safety);
    for (f, a) in flags.iter().zip(&safety) {
        assert_eq!(*f == 1.0, a.enters_zone);
    }
    cfg.sensing.layout = ObservationLayout::Mapped;
    assert_eq!(&o[..69], observe(&cfg, &s).as_slice());
}

#[test]
fn guarded_layout_holds_the_shields_clearance_per_action() {
    // One UAV 6 ahead coming head-on at 2 units/s, one 8 to the left standing still, one
    // beyond the sensing radius.
    let mut s = open_scenario(Vec2::new(50.0, 50.0), Vec2::new(90.0, 50.0));
    let other = |start: Vec2, destination: Vec2, speed: f64| OtherSpec {
        start,
        destination,
        radius: 1.0,
        preferred_speed: speed,
    };
    s.others = vec![
        other(Vec2::new(56.0, 50.0), Vec2::new(10.0, 50.0), 2.0),
        other(Vec2::new(50.0, 58.0), Vec2::new(50.0, 58.0), 0.0),
        other(Vec2::new(80.0, 80.0), Vec2::new(90.0, 90.0), 2.0),
    ];
    let mut cfg = EnvConfig::default();
    cfg.sensing.layout = ObservationLayout::Guarded;
    let mut w = World::new(&cfg, &s).unwrap();
    // One hovering step gives the others their velocities.
    w.step(w.actions().index_of(0, 3));
    let mut o = Vec::new();
    Observer::new().observe(&w, &mut o);
    assert_eq!(o.len(), 139);
    let clearances = &o[104..];
    let mut safety = Vec::new();
    crate::lookahead::assess(&w, &mut safety);
    for (i, (c, a)) in clearances.iter().zip(&safety).enumerate() {
        let expected = a.clearance.min(cfg.sensing.radius);
        assert!(
            close(*c, expected),
            "action {i}: {c} against the shield's {expected}"
        );
    }
    // Flying straight at the head-on UAV closes the gap more than hovering does.
    let set = w.actions();
    assert!(clearances[set.index_of(4, 3)] < clearances[set.index_of(0, 3)]);
    assert!(
        clearances[set.index_of(4, 3)] < 0.0,
        "full speed ahead is a contact"
    );
}

#[test]
fn guarded_all_layout_checks_every_sensed_uav_as_the_shield_does() {
    // Three UAVs within the sensing radius of 10: 7.5 ahead, 8 to the left, 9 to the right (the
    // third is beyond the two neighbour slots), all standing still.
    let mut s = open_scenario(Vec2::new(50.0, 50.0), Vec2::new(90.0, 50.0));
    let still = |p: Vec2| OtherSpec {
        start: p,
        destination: p,
        radius: 1.0,
        preferred_speed: 0.0,
    };
    s.others = vec![
        still(Vec2::new(57.5, 50.0)),
        still(Vec2::new(50.0, 58.0)),
        still(Vec2::new(50.0, 41.0)),
    ];
    let mut cfg = EnvConfig::default();
    cfg.sensing.layout = ObservationLayout::GuardedAll;
    assert_eq!(observation_len(&cfg), 139, "as long as guarded");
    let w = World::new(&cfg, &s).unwrap();
    let mut all = Vec::new();
    Observer::new().observe(&w, &mut all);
    assert_eq!(all.len(), 139);
    let mut safety = Vec::new();
    crate::lookahead::assess(&w, &mut safety);
    for (i, (c, a)) in all[104..].iter().zip(&safety).enumerate() {
        let expected = a.clearance.min(cfg.sensing.radius);
        assert!(
            close(*c, expected),
            "action {i}: {c} against the shield's {expected}"
        );
    }
    // `guarded` sees the same slots and flags, but not the UAV on the right: turning right
    // at full speed looks clearer to it than it is.
    cfg.sensing.layout = ObservationLayout::Guarded;
    let slots = observe(&cfg, &s);
    assert_eq!(&slots[..104], &all[..104]);
    let set = w.actions();
    let right = set.index_of(4, 0);
    assert!(
        slots[104 + right] > all[104 + right] + 1.0,
        "right turn: {} (slots) against {} (every sensed UAV)",
        slots[104 + right],
        all[104 + right]
    );
    // With sensing noise, the slots draw theirs first, as in `guarded`.
    let noise = SensingNoise {
        position: 1.0,
        velocity: 1.0,
    };
    let noisy = |layout| {
        let mut c = cfg.sensing.clone();
        c.layout = layout;
        let mut rng = crate::rng::stream(5, 0);
        let mut out = Vec::new();
        Observer::new().observe_as(&w, &c, noise, Some(&mut rng), &mut out);
        out
    };
    let (a, b) = (
        noisy(ObservationLayout::Guarded),
        noisy(ObservationLayout::GuardedAll),
    );
    assert_eq!(&a[..104], &b[..104]);
    assert_ne!(&a[104..], &b[104..]);
}

#[test]
fn flagged_layout_marks_steps_off_the_area() {
    // At (3, 50) heading west, 3 units from the area's west edge; the destination is north.
    let mut s = open_scenario(Vec2::new(3.0, 50.0), Vec2::new(3.0, 90.0));
    s.uav.heading = Some(std::f64::consts::PI);
    let mut cfg = EnvConfig::default();
    cfg.sensing.layout = ObservationLayout::Flagged;
    let o = observe(&cfg, &s);
    let w = World::new(&cfg, &s).unwrap();
    let set = w.actions();
    assert_eq!(
        o[69 + set.index_of(4, 3)],
        1.0,
        "5 units west ends at x = -2"
    );
    assert_eq!(
        o[69 + set.index_of(1, 3)],
        0.0,
        "1.25 west ends at x = 1.75"
    );
    // With the destination on that path by the edge, the full-speed step arrives at x = 1.5
    // and the world stops it at p^D: not off the area.
    let s = open_scenario(Vec2::new(3.0, 50.0), Vec2::new(0.5, 50.0));
    let o = observe(&cfg, &s);
    assert_eq!(
        o[69 + set.index_of(4, 3)],
        0.0,
        "arriving at (0.5, 50) is not leaving the area"
    );
}

#[test]
fn sensing_noise_perturbs_only_neighbours() {
    let mut s = open_scenario(Vec2::new(10.0, 10.0), Vec2::new(90.0, 10.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(15.0, 10.0),
        destination: Vec2::new(50.0, 50.0),
        radius: 1.0,
        preferred_speed: 2.0,
    }];
    s.nodes = vec![NodeSpec {
        position: Vec2::new(10.0, 30.0),
        data: 2.0,
    }];
    let w = World::new(&EnvConfig::default(), &s).unwrap();
    let (mut clean, mut noisy) = (Vec::new(), Vec::new());
    let mut obs = Observer::new();
    obs.observe(&w, &mut clean);
    let mut rng = <WorldRng as crate::rng::SeedableRng>::seed_from_u64(1);
    obs.observe_with_noise(
        &w,
        SensingNoise {
            position: 3.0,
            velocity: 0.0,
        },
        Some(&mut rng),
        &mut noisy,
    );
    assert_ne!(clean[9], noisy[9]);
    assert!((clean[9] - noisy[9]).abs() <= 3.0 + 1e-4);
    assert_eq!(clean[11..13], noisy[11..13], "velocity is clean");
    assert_eq!(clean[..9], noisy[..9]);
    assert_eq!(clean[23..], noisy[23..]);
}

#[test]
fn blind_sensing_zero_fills_the_neighbour_slots() {
    let mut s = open_scenario(Vec2::new(10.0, 10.0), Vec2::new(90.0, 10.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(15.0, 10.0),
        destination: Vec2::new(50.0, 50.0),
        radius: 1.0,
        preferred_speed: 2.0,
    }];
    let seen = observe(&EnvConfig::default(), &s);
    assert!(seen[9..16].iter().any(|&x| x != 0.0));
    let mut cfg = EnvConfig::default();
    cfg.sensing.sense_others = false;
    let blind = observe(&cfg, &s);
    assert!(blind[9..23].iter().all(|&x| x == 0.0));
    assert_eq!(blind[..9], seen[..9]);
}

/// Two members 5 apart and one other UAV: each member senses its mate like the other UAV,
/// nearest first; a landed mate is sensed no more.
#[test]
fn a_member_senses_its_airborne_team_mates_like_the_other_uavs() {
    let cfg = EnvConfig::default();
    let mut s = open_scenario(Vec2::new(20.0, 50.0), Vec2::new(22.0, 50.0));
    let mut mate = s.uav.clone();
    mate.start = Vec2::new(25.0, 50.0);
    mate.destination = Vec2::new(90.0, 55.0);
    s.mates.push(mate);
    s.others = vec![OtherSpec {
        start: Vec2::new(20.0, 58.0),
        destination: Vec2::new(20.0, 59.0),
        radius: 1.5,
        preferred_speed: 0.0,
    }];
    let mut w = World::new_team(&cfg, &s).unwrap();
    let mut obs = Observer::new();
    let view = |w: &World, member: usize, obs: &mut Observer| member_view(obs, w, member, &cfg);
    // Slot k's distance and radius are floats 9 + 7k + 4 and 9 + 7k + 6.
    let slot = |o: &[f32], k: usize| (o[9 + 7 * k + 4], o[9 + 7 * k + 6]);
    let zero = view(&w, 0, &mut obs);
    assert!(
        close(slot(&zero, 0).0, 5.0) && close(slot(&zero, 0).1, 1.0),
        "{zero:?}"
    );
    assert!(close(slot(&zero, 1).0, 8.0) && close(slot(&zero, 1).1, 1.5));
    let one = view(&w, 1, &mut obs);
    assert!(
        close(slot(&one, 0).0, 5.0) && close(slot(&one, 0).1, 1.0),
        "{one:?}"
    );
    assert!(close(slot(&one, 1).0, 89f64.sqrt()));
    // The shield's assessment from member 1 counts its mate too, which may fly off at full
    // speed on its heading (+x), straight through member 1 hovering 5 ahead: 0 - 2 = -2.
    let mut safety = Vec::new();
    crate::lookahead::assess_member(&w, 1, &mut safety);
    let hover = w.actions().index_of(0, 3);
    assert!(
        (safety[hover].clearance + 2.0).abs() < 1e-9,
        "{:?}",
        safety[hover]
    );
    // Member 0 lands in the first step (2 units off); then member 1 senses only the other UAV.
    let full = w.actions().index_of(4, 3);
    w.step_team(&[full, hover]);
    assert!(w.team()[0].status.arrived && !w.team()[1].status.arrived);
    let one = view(&w, 1, &mut obs);
    assert!(
        close(slot(&one, 0).0, 89f64.sqrt()) && close(slot(&one, 0).1, 1.5),
        "{one:?}"
    );
    assert_eq!(slot(&one, 1), (0.0, 0.0));
    crate::lookahead::assess_member(&w, 1, &mut safety);
    // Only the other UAV (which ORCA may have nudged): about sqrt(89) - 2.5, not the 3 or
    // less of the landed mate.
    let alone: f64 = 89f64.sqrt() - 2.5;
    assert!(
        (safety[hover].clearance - alone).abs() < 0.05,
        "{:?}",
        safety[hover]
    );
}
