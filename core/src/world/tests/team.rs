//! Teams (SPEC.md, "Teams"): members fly their own actions, share the nodes by the radio's
//! matching, collide with each other apart from the other UAVs, land and leave the airspace;
//! the team's mission ends when every member has landed.

use super::*;

/// A team over the open 100 × 100 map: members at `starts`, flying to `destinations`.
fn team(starts: &[(f64, f64)], destinations: &[(f64, f64)]) -> Scenario {
    let mut s = open_scenario(
        Vec2::new(starts[0].0, starts[0].1),
        Vec2::new(destinations[0].0, destinations[0].1),
    );
    for (st, de) in starts.iter().zip(destinations).skip(1) {
        let mut m = s.uav.clone();
        m.start = Vec2::new(st.0, st.1);
        m.destination = Vec2::new(de.0, de.1);
        s.mates.push(m);
    }
    s
}

fn team_world(s: &Scenario) -> World {
    World::new_team(&EnvConfig::default(), s).unwrap()
}

#[test]
fn a_one_uav_front_end_refuses_a_team_by_name_and_a_team_world_takes_one() {
    let s = team(&[(10.0, 30.0), (10.0, 70.0)], &[(33.0, 30.0), (53.0, 70.0)]);
    let e = World::new(&EnvConfig::default(), &s).unwrap_err();
    assert_eq!(e, WorldError::Team(2));
    assert!(e.to_string().starts_with("uavs: a team of 2"), "{e}");
    let one = open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    let mut w = world(&one);
    assert_eq!(w.reset(&s).unwrap_err(), WorldError::Team(2));
    let mut t = team_world(&one);
    t.reset(&s).unwrap();
    assert_eq!(t.team().len(), 2);
}

#[test]
fn two_members_fly_their_own_actions_land_and_the_last_landing_ends_the_mission() {
    // Member 0: 23 units east (lands at 4.4 s); member 1: 43 units east (at 8.4 s).
    let s = team(&[(10.0, 30.0), (10.0, 70.0)], &[(33.0, 30.0), (53.0, 70.0)]);
    let mut w = team_world(&s);
    assert_eq!(w.team().len(), 2);
    let full = act(&w, 4, 3);
    let hover = act(&w, 0, 3);
    let mut steps = 0;
    while !w.is_done() {
        let outs = w.step_team(&[full, full]).to_vec();
        steps += 1;
        assert_eq!(outs.len(), 2);
        if steps == 5 {
            assert!(outs[0].arrived && !outs[1].arrived && !outs[0].done);
        }
        if steps > 5 {
            // Landed: no action, no motion, no reward.
            assert_eq!(outs[0].action, None);
            assert_eq!(outs[0].reward, 0.0);
            assert_eq!(w.team()[0].uav.position, Vec2::new(33.0, 30.0));
        }
        assert_eq!(outs[1].action, Some(full));
        assert!(steps < 20);
    }
    assert_eq!(steps, 9);
    let st = w.status();
    assert!(st.arrived && st.success(), "{st:?}");
    assert!((st.mission_time_s.unwrap() - 8.4).abs() < 1e-9, "{st:?}");
    assert!((w.team()[0].status.mission_time_s.unwrap() - 4.4).abs() < 1e-9);
    // After the end nothing moves.
    let after = w.step_team(&[hover, hover]);
    assert!(after.iter().all(|o| o.done && o.reward == 0.0));
}

#[test]
fn one_member_is_the_single_uav_world_bit_for_bit() {
    // step_team with one member is step: the same outcomes on a busy mission.
    let s = crate::scenario::generate(
        &crate::config::GeneratorConfig::default(),
        &mut crate::rng::stream(5, 0),
    )
    .unwrap();
    let mut a = world(&s);
    let mut b = team_world(&s);
    let n = a.actions().len() as u32;
    let mut k = 0u32;
    while !a.is_done() {
        let action = ActionIndex::try_from((k * 7 + 3) % n).unwrap();
        let x = a.step(action);
        let y = b.step_team(&[action])[0];
        assert_eq!(x, y);
        assert_eq!(a.uav(), b.uav());
        k += 1;
    }
    assert_eq!(a.status(), b.status());
    assert_eq!(a.status(), &a.team()[0].status);
}

#[test]
fn members_that_touch_collide_with_each_other_not_with_the_others() {
    // Head-on along y = 50: they meet near x = 50 in the fifth step.
    let s = team(&[(20.0, 50.0), (80.0, 50.0)], &[(95.0, 50.0), (5.0, 50.0)]);
    let mut w = team_world(&s);
    let full = act(&w, 4, 3);
    let mut touched = false;
    for _ in 0..8 {
        let outs = w.step_team(&[full, full]).to_vec();
        assert!(!outs[0].collided_uav && !outs[1].collided_uav);
        assert_eq!(outs[0].collided_mate, outs[1].collided_mate);
        touched |= outs[0].collided_mate;
        // The collision's penalty reaches both.
        if outs[0].collided_mate {
            assert!(
                outs[0].terms.collision < 0.0 && outs[1].terms.collision < 0.0,
                "{outs:?}"
            );
        }
    }
    assert!(touched);
    let st = w.status();
    assert!(
        st.collided_mate && !st.collided_uav && !st.success(),
        "{st:?}"
    );
    assert!(w.team().iter().all(|m| m.status.collided_mate));
}

#[test]
fn two_members_above_one_node_share_it_one_at_a_time() {
    // Both hover within coverage of the one node; member 1 is nearer, so it is served and
    // member 0 hears nothing; in all, no more than the node's best rate over the step.
    let mut s = team(&[(50.0, 45.0), (50.0, 52.0)], &[(95.0, 5.0), (5.0, 95.0)]);
    s.nodes = vec![NodeSpec {
        position: Vec2::new(50.0, 50.0),
        data: 100.0,
    }];
    let mut w = team_world(&s);
    let hover = act(&w, 0, 3);
    let outs = w.step_team(&[hover, hover]).to_vec();
    let rate_1 = w.radio().rate(4.0);
    assert_eq!(outs[0].collected, 0.0, "{outs:?}");
    assert!(
        (outs[1].collected - rate_1 * w.config().world.dt).abs() < 1e-12,
        "{outs:?}"
    );
    assert_eq!(outs[1].scheduled, Some(0));
    assert_eq!(outs[0].scheduled, None);
    assert!((w.team()[1].collected - outs[1].collected).abs() < 1e-15);
    assert!((w.collected() - outs[1].collected).abs() < 1e-15);
    // A second node beside member 0: now both are served.
    s.nodes.push(NodeSpec {
        position: Vec2::new(50.0, 40.0),
        data: 100.0,
    });
    let mut w = team_world(&s);
    let outs = w.step_team(&[hover, hover]).to_vec();
    assert_eq!(outs[0].scheduled, Some(1));
    assert_eq!(outs[1].scheduled, Some(0));
}

#[test]
fn a_member_that_never_arrives_times_the_team_out_at_the_deadline() {
    let mut s = team(&[(10.0, 30.0), (10.0, 70.0)], &[(33.0, 30.0), (90.0, 70.0)]);
    s.deadline_s = 10.0;
    let mut w = team_world(&s);
    let full = act(&w, 4, 3);
    let hover = act(&w, 0, 3);
    while !w.is_done() {
        w.step_team(&[full, hover]);
    }
    let st = w.status();
    assert!(st.timed_out && !st.arrived && !st.success(), "{st:?}");
    assert_eq!(st.mission_time_s, Some(10.0));
    assert!(w.team()[0].status.arrived);
    assert!(w.team()[1].status.timed_out);
}

#[test]
fn the_other_uavs_sense_every_airborne_member_and_the_substeps_record_them_all() {
    let mut s = team(&[(10.0, 40.0), (10.0, 60.0)], &[(90.0, 40.0), (90.0, 60.0)]);
    s.others = vec![OtherSpec {
        start: Vec2::new(50.0, 50.0),
        destination: Vec2::new(50.0, 51.0),
        radius: 1.0,
        preferred_speed: 3.0,
    }];
    let mut w = team_world(&s);
    let full = act(&w, 4, 3);
    w.step_team(&[full, full]);
    let subs: Vec<_> = w.team_substeps().collect();
    let k_sub = w.config().others.orca_substeps as usize;
    assert_eq!(subs.len(), k_sub - 1);
    for (t, members, others) in &subs {
        assert_eq!(members.len(), 2);
        assert_eq!(others.len(), 1);
        // Member 1 flies east at full speed from (10, 60).
        assert!(
            (members[1].x - (10.0 + 5.0 * t)).abs() < 1e-9,
            "{t} {members:?}"
        );
    }
    // The single-UAV view of the same instants: the typical UAV and the others.
    for ((_, typical, o1), (_, members, o2)) in w.substeps().zip(&subs) {
        assert_eq!(typical, members[0]);
        assert_eq!(o1, *o2);
    }
}
