//! Trajectory files are verifiable: with several ORCA sub-steps per Δt the other UAVs' paths
//! bend inside a step, so the file records every intermediate sub-step instant (`sub`), and the
//! collisions of a mission can be re-derived from the file alone: between two recorded
//! instants every UAV moves in a straight line (the typical UAV stops on arrival).

use uav_core::config::{EnvConfig, GeneratorConfig, Range};
use uav_core::geometry::{Vec2, closest_approach};
use uav_core::policy::{PolicyChoice, PolicyKind};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::trajectory::{Trajectory, simulate};

/// Smallest clearance between the typical UAV and other UAV `j` over one interval, the typical
/// UAV flying from `a0` to `a1` until `stop` (a fraction of the interval, 1 when it does not
/// arrive inside it) and hovering after, the other from `b0` to `b1`.
fn interval_clearance(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2, stop: f64, radii: f64) -> f64 {
    // Times in units of the interval: the typical UAV covers a0 → a1 in [0, stop].
    let va = if stop > 0.0 {
        (a1 - a0) / stop
    } else {
        Vec2::ZERO
    };
    let vb = b1 - b0;
    let (d1, _) = closest_approach(b0 - a0, vb - va, stop);
    let mut d = d1;
    if stop < 1.0 {
        let rel = (b0 + vb * stop) - a1;
        let (d2, _) = closest_approach(rel, vb, 1.0 - stop);
        d = d.min(d2);
    }
    d - radii
}

/// Per step: the smallest clearance to any other UAV, from the file alone; with `use_sub`
/// false, from the steps' end points only.
fn rederive(t: &Trajectory, use_sub: bool) -> Vec<f64> {
    let r = t.scenario.uav.radius;
    let arrival = t.outcome.arrived.then_some(t.outcome.mission_time_s);
    let mut out = Vec::new();
    for w in t.steps.windows(2) {
        let (prev, cur) = (&w[0], &w[1]);
        // The step's instants: its start, the recorded sub-steps, its end.
        let mut instants: Vec<(f64, Vec2, Vec<Vec2>)> = vec![(
            prev.t,
            prev.position,
            prev.others.iter().map(|o| o.position).collect(),
        )];
        if use_sub {
            instants.extend(cur.sub.iter().map(|s| (s.t, s.position, s.others.clone())));
        }
        instants.push((
            cur.t,
            cur.position,
            cur.others.iter().map(|o| o.position).collect(),
        ));
        let mut min = f64::INFINITY;
        for k in instants.windows(2) {
            let ((t0, a0, b0), (t1, a1, b1)) = (&k[0], &k[1]);
            let stop = match arrival {
                Some(ta) if ta < *t1 => ((ta - t0) / (t1 - t0)).clamp(0.0, 1.0),
                _ => 1.0,
            };
            for (j, o) in cur.others.iter().enumerate() {
                min = min.min(interval_clearance(
                    *a0,
                    *a1,
                    b0[j],
                    b1[j],
                    stop,
                    r + o.radius,
                ));
            }
        }
        out.push(min);
    }
    out
}

#[test]
fn collisions_can_be_rederived_from_the_file_alone() {
    let g = GeneratorConfig {
        others: Range::new(20, 20),
        ..GeneratorConfig::default()
    };
    let cfg = EnvConfig::default();
    assert!(cfg.others.orca_substeps > 1);
    let (mut collided, mut end_point_false_alarms, mut worst_false_overlap) = (0, 0, 0.0f64);
    for i in 0..150 {
        let s = generate(&g, &mut stream(77, i)).unwrap();
        let mut policy = PolicyChoice::plain(PolicyKind::Waypoints).build();
        let traj = simulate(&cfg, &s, &mut policy).unwrap();
        // Everything below reads the file, not the world.
        let json = serde_json::to_string(&traj).unwrap();
        let file: Trajectory = serde_json::from_str(&json).unwrap();
        assert!(
            file.steps[1..]
                .iter()
                .all(|r| r.sub.len() == cfg.others.orca_substeps as usize - 1),
            "every step records its sub-steps"
        );
        let per_step = rederive(&file, true);
        let hit = per_step.iter().any(|c| *c <= 0.0);
        assert_eq!(
            hit, file.outcome.collided_uav,
            "mission {i}: re-derived {hit}, recorded {}",
            file.outcome.collided_uav
        );
        collided += hit as u32;
        // From the end points alone the closest approaches come out wrong.
        let coarse = rederive(&file, false);
        if !hit && coarse.iter().any(|c| *c <= 0.0) {
            end_point_false_alarms += 1;
            worst_false_overlap =
                worst_false_overlap.max(-coarse.iter().copied().fold(f64::INFINITY, f64::min));
        }
    }
    assert!(collided > 0, "no mission collided: the test checks nothing");
    // Why the file records the sub-steps: the end points alone misjudge the closest approach.
    assert!(
        end_point_false_alarms > 0,
        "the end points alone agree with the world here; the test shows nothing"
    );
    eprintln!(
        "{collided} of 150 missions collided; end points alone would add {end_point_false_alarms} (overlap up to {worst_false_overlap:.2})"
    );
}

#[test]
fn one_substep_writes_no_sub_field() {
    let mut cfg = EnvConfig::default();
    cfg.others.orca_substeps = 1;
    let s = generate(&GeneratorConfig::default(), &mut stream(3, 0)).unwrap();
    let traj = simulate(
        &cfg,
        &s,
        &mut PolicyChoice::plain(PolicyKind::Straight).build(),
    )
    .unwrap();
    let json = serde_json::to_string(&traj).unwrap();
    assert!(!json.contains("\"sub\""));
}
