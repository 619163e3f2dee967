use super::*;
use crate::config::{GeneratorConfig, Range};
use crate::policy::{PolicyChoice, PolicyKind, Straight};
use crate::rng::stream;
use crate::scenario::generate;
use crate::trajectory::simulate;

fn team_missions(k: u32, seed: u64, n: u64) -> Vec<Scenario> {
    let g = GeneratorConfig {
        team: Range::new(k, k),
        ..GeneratorConfig::default()
    };
    (0..n)
        .map(|i| generate(&g, &mut stream(seed, i)).unwrap())
        .collect()
}

fn copies(choice: &PolicyChoice, k: usize) -> Vec<Box<dyn Policy + Send>> {
    (0..k).map(|_| choice.build()).collect()
}

#[test]
fn a_team_of_one_flies_as_the_single_uav_rollout_does_field_for_field() {
    let cfg = EnvConfig::default();
    for (i, s) in team_missions(1, 5, 6).iter().enumerate() {
        for choice in [
            PolicyChoice::plain(PolicyKind::Waypoints),
            PolicyChoice::planner(),
        ] {
            let one = simulate(&cfg, s, &mut choice.build()).unwrap();
            let team = simulate_team(&cfg, s, &mut copies(&choice, 1)).unwrap();
            assert!(
                team == one,
                "mission {i}, {}: the trajectories differ",
                choice.id()
            );
            let json = serde_json::to_string(&team).unwrap();
            assert!(!json.contains("\"uavs\"") && !json.contains("\"members\""));
            assert!(!json.contains("collided_mate"));
        }
    }
}

#[test]
fn every_member_flies_its_own_view_and_the_file_records_each() {
    let cfg = EnvConfig::default();
    let mut landed_apart = 0;
    for (i, s) in team_missions(3, 8, 8).iter().enumerate() {
        let mut policies = copies(&PolicyChoice::planner(), 3);
        let traj = simulate_team(&cfg, s, &mut policies).unwrap();
        assert_eq!(traj.policy, "planner+shield");
        assert_eq!(traj.members.len(), 3);
        let members: Vec<_> = s.members().collect();
        for r in &traj.steps {
            assert_eq!(
                r.uavs.len(),
                3,
                "mission {i}: every step records every member"
            );
            assert_eq!(
                r.uavs[0].position, r.position,
                "the typical UAV comes first"
            );
            assert!(r.sub.iter().all(|sub| sub.uavs.len() == 3));
        }
        // Each member flew to its own destination: it decided from its own view.
        let last = traj.steps.last().unwrap();
        for (m, (rec, out)) in last.uavs.iter().zip(&traj.members).enumerate() {
            if out.arrived {
                assert!(rec.landed);
                assert_eq!(
                    rec.position, members[m].destination,
                    "mission {i}, member {m}"
                );
            }
        }
        let landings: Vec<f64> = traj.members.iter().map(|m| m.mission_time_s).collect();
        if traj.outcome.arrived {
            let last_landing = landings.iter().copied().fold(0.0, f64::max);
            assert_eq!(traj.outcome.mission_time_s, last_landing);
            landed_apart += (landings[0] != last_landing) as u32;
        }
        // A landed member takes no more actions.
        for m in 0..3 {
            let first_landed = traj.steps.iter().position(|r| r.uavs[m].landed);
            if let Some(f) = first_landed {
                assert!(
                    traj.steps[f + 1..]
                        .iter()
                        .all(|r| r.uavs[m].action.is_none())
                );
                assert!(traj.steps[1..=f].iter().all(|r| r.uavs[m].action.is_some()));
            }
        }
        let shares: f64 = traj.members.iter().map(|m| m.collected).sum();
        assert!(
            (shares - traj.outcome.collected).abs() < 1e-9,
            "mission {i}"
        );
        // The file round-trips.
        let back: Trajectory =
            serde_json::from_str(&serde_json::to_string(&traj).unwrap()).unwrap();
        assert!(
            back == traj,
            "mission {i}: the team trajectory changed in a JSON round trip"
        );
        // The outcome alone is the same without recording.
        let (o, m) = evaluate_team(&cfg, s, &mut copies(&PolicyChoice::planner(), 3)).unwrap();
        assert_eq!(o, traj.outcome);
        assert_eq!(m, traj.members);
    }
    assert!(
        landed_apart > 0,
        "every team landed with the typical UAV last: the test shows little"
    );
}

#[test]
fn viewing_a_member_changes_nothing_the_step_does() {
    let cfg = EnvConfig::default();
    let s = &team_missions(2, 3, 1)[0];
    let mut a = World::new_team(&cfg, s).unwrap();
    let mut b = a.clone();
    let mut straight = Straight;
    while !a.is_done() {
        a.view_as(1);
        let act1 = straight.act(&a);
        a.view_as(0);
        let act0 = straight.act(&a);
        b.view_as(1);
        a.step_team(&[act0, act1]);
        let outs = b.step_team(&[act0, act1]).to_vec();
        assert_eq!(
            b.last_step(),
            Some(&outs[1]),
            "the viewed member's last step"
        );
        b.view_as(0);
        assert_eq!(a.team(), b.team());
        assert_eq!(a.others(), b.others());
        assert_eq!(a.last_team_step(), b.last_team_step());
    }
    // The two members flew apart, each to its own destination.
    assert_ne!(a.team()[0].uav.destination, a.team()[1].uav.destination);
}

#[test]
fn names_of_a_mixed_team_are_joined() {
    let mut p: Vec<Box<dyn Policy + Send>> = vec![
        PolicyChoice::planner().build(),
        PolicyChoice::plain(PolicyKind::Straight).build(),
    ];
    assert_eq!(team_name(&p), "planner+shield, straight");
    p.truncate(1);
    assert_eq!(team_name(&p), "planner+shield");
}

#[test]
fn shielded_members_that_start_within_the_margin_fly_apart_and_never_close_in() {
    use crate::lookahead::assess_member;
    use crate::shield::ShieldConfig;
    let cfg = EnvConfig::default();
    // Two members 3 apart (a disc gap of 1, inside the shield's margin of 2), flying to
    // destinations 3 apart, 80 units on.
    let mut s = crate::scenario::open_scenario(Vec2::new(10.0, 50.0), Vec2::new(90.0, 50.0));
    let mut mate = s.uav.clone();
    mate.start = Vec2::new(10.0, 53.0);
    mate.destination = Vec2::new(90.0, 53.0);
    s.mates.push(mate);
    let w = World::new_team(&cfg, &s).unwrap();
    let mut safety = Vec::new();
    assess_member(&w, 0, &mut safety);
    // The mate may fly off at full speed, turning towards member 0 as far as it can: only
    // member 0's full-speed turn away keeps the gap (a disc gap of 1, the clearance); it does
    // not close in, so the shield allows it, and nothing else.
    let away = w.actions().index_of(4, 0);
    let action = |a: usize| w.actions().get(a).unwrap();
    assert_eq!(
        (action(away).speed, action(away).rotation < 0.0),
        (5.0, true)
    );
    assert!(
        (safety[away].clearance - 1.0).abs() < 1e-9,
        "{:?}",
        safety[away]
    );
    assert_eq!(safety[away].closing_clearance, f64::INFINITY);
    let shield = ShieldConfig::default();
    let allowed: Vec<usize> = (0..safety.len())
        .filter(|&a| safety[a].allowed(&shield))
        .collect();
    assert_eq!(allowed, vec![away]);
    // Straight copies behind the shield land; they never touch.
    let choice = PolicyChoice::plain(PolicyKind::Straight)
        .shielded(ShieldConfig::default())
        .unwrap();
    let (o, members) = evaluate_team(&cfg, &s, &mut copies(&choice, 2)).unwrap();
    assert!(o.success && !o.collided_mate, "{o:?}");
    assert!(members.iter().all(|m| m.arrived));
    // 16 s straight on; the turn apart costs a little.
    assert!(o.mission_time_s < 25.0, "{o:?}");
}

#[test]
fn the_team_planner_splits_the_nodes_one_member_each_and_flies_one_uav_as_the_planner() {
    use crate::policy::planner::{Planner, PlannerConfig};
    let cfg = EnvConfig::default();
    let split = PlannerConfig::team();
    for (i, s) in team_missions(3, 21, 6).iter().enumerate() {
        let mut w = World::new_team(&cfg, s).unwrap();
        let planners: Vec<Planner> = (0..3)
            .map(|m| {
                w.view_as(m);
                let mut p = Planner::new(split.clone());
                Policy::reset(&mut p, &w);
                p
            })
            .collect();
        // Every node is exactly one member's; every member has a share.
        for n in 0..s.nodes.len() {
            let owners = planners.iter().filter(|p| !p.skipped(n)).count();
            assert_eq!(owners, 1, "mission {i}, node {n}");
        }
        assert!(
            planners
                .iter()
                .all(|p| (0..s.nodes.len()).any(|n| !p.skipped(n)))
        );
    }
    // One UAV: the planner, field for field (but its name).
    for s in team_missions(1, 22, 4) {
        let mut plain = simulate(&cfg, &s, &mut PolicyChoice::planner().build()).unwrap();
        let team = simulate_team(&cfg, &s, &mut copies(&PolicyChoice::team_planner(), 1)).unwrap();
        assert_eq!(team.policy, "planner-team+shield");
        plain.policy = team.policy.clone();
        assert!(
            team == plain,
            "the team planner flies one UAV as the planner does"
        );
    }
}
