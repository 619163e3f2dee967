//! The `team` layout: a member's node slots hold its own share, its clearances are the
//! shield's (every airborne mate counted wherever it is).

use super::*;
use crate::config::EnvConfig;
use crate::lookahead::assess_member;
use crate::scenario::{NodeSpec, OtherSpec, Scenario, open_scenario};

fn team_env() -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.sensing.layout = ObservationLayout::Team;
    cfg
}

use super::tests::member_view as view;

/// Node slot `k`'s distance (its block starts after the own block and the neighbour slots).
fn node_distance(cfg: &EnvConfig, o: &[f32], k: usize) -> f32 {
    o[OWN + cfg.sensing.max_neighbors * PER_NEIGHBOR + PER_NODE * k + 2]
}

/// Two members, both at (20, 50), three nodes 10, 20 and 30 east of them.
fn two_members_three_nodes() -> Scenario {
    let mut s = open_scenario(Vec2::new(20.0, 50.0), Vec2::new(20.0, 95.0));
    let mut mate = s.uav.clone();
    mate.start = Vec2::new(20.0, 46.0);
    s.mates.push(mate);
    s.nodes = [10.0, 20.0, 30.0]
        .iter()
        .map(|&dx| NodeSpec {
            position: Vec2::new(20.0 + dx, 50.0),
            data: 2.0,
        })
        .collect();
    s
}

#[test]
fn a_member_sees_only_the_nodes_of_its_own_share() {
    let cfg = team_env();
    let s = two_members_three_nodes();
    let w = World::new_team(&cfg, &s).unwrap();
    let mut obs = Observer::new();
    obs.set_owners(Some(vec![0, 1, 0]));
    let zero = view(&mut obs, &w, 0, &cfg);
    assert!(
        (node_distance(&cfg, &zero, 0) - 10.0).abs() < 1e-4,
        "{zero:?}"
    );
    assert!((node_distance(&cfg, &zero, 1) - 30.0).abs() < 1e-4);
    assert_eq!(node_distance(&cfg, &zero, 2), 0.0, "only two nodes are its");
    let one = view(&mut obs, &w, 1, &cfg);
    let d1 = (20f64 * 20.0 + 4.0 * 4.0).sqrt();
    assert!((f64::from(node_distance(&cfg, &one, 0)) - d1).abs() < 1e-4);
    assert_eq!(node_distance(&cfg, &one, 1), 0.0);
    // Without owners, or in another layout, every member sees every node.
    let mut all = cfg.clone();
    all.sensing.layout = ObservationLayout::GuardedAll;
    let seen = view(&mut obs, &w, 1, &all);
    assert!(node_distance(&all, &seen, 2) > 0.0);
    obs.set_owners(None);
    let seen = view(&mut obs, &w, 1, &cfg);
    assert!(node_distance(&cfg, &seen, 2) > 0.0);
}

/// Two members 10.5 apart head-on, both hovering: beyond the sensing radius (10), so
/// `guarded-all` sees nobody, while the mate may fly at member 0 at full speed.
#[test]
fn a_mate_beyond_the_sensing_radius_counts_in_the_team_clearances() {
    let cfg = team_env();
    let mut s = open_scenario(Vec2::new(20.0, 50.0), Vec2::new(60.0, 50.0));
    s.uav.heading = Some(0.0);
    let mut mate = s.uav.clone();
    mate.start = Vec2::new(30.5, 50.0);
    mate.heading = Some(std::f64::consts::PI);
    mate.destination = Vec2::new(0.0, 50.0);
    s.mates.push(mate);
    let w = World::new_team(&cfg, &s).unwrap();
    let mut obs = Observer::new();
    let team = view(&mut obs, &w, 0, &cfg);
    let mut all = cfg.clone();
    all.sensing.layout = ObservationLayout::GuardedAll;
    let guarded = view(&mut obs, &w, 0, &all);
    let n = w.actions().len();
    let clearances = observation_len(&cfg) - n;
    let ahead = w.actions().index_of(4, 3);
    // Both fly 5 towards each other: 0.5 apart at the end, 0.5 - 2 r = -1.5.
    assert!(
        (f64::from(team[clearances + ahead]) + 1.5).abs() < 1e-5,
        "{:?}",
        &team[clearances..]
    );
    assert_eq!(f64::from(guarded[clearances + ahead]), cfg.sensing.radius);
    // The shield sees the same (it tests mates wherever they are), and everything but the
    // clearances is guarded-all's.
    let mut safety = Vec::new();
    assess_member(&w, 0, &mut safety);
    assert!((safety[ahead].closing_clearance + 1.5).abs() < 1e-9);
    assert_eq!(team[..clearances], guarded[..clearances]);
}

/// A team of one with another UAV close by, off the landing area: the team layout is
/// `guarded-all`, float for float.
#[test]
fn a_team_of_one_observes_through_team_as_through_guarded_all() {
    let cfg = team_env();
    let mut s = open_scenario(Vec2::new(20.0, 50.0), Vec2::new(80.0, 50.0));
    s.others = vec![OtherSpec {
        start: Vec2::new(26.0, 52.0),
        destination: Vec2::new(0.0, 52.0),
        radius: 1.5,
        preferred_speed: 3.0,
    }];
    s.nodes = vec![NodeSpec {
        position: Vec2::new(40.0, 60.0),
        data: 2.0,
    }];
    let mut w = World::new_team(&cfg, &s).unwrap();
    let mut all = cfg.clone();
    all.sensing.layout = ObservationLayout::GuardedAll;
    // A team of one has no split (the planner's `node_owners` is `None`): one owner for all.
    let mut obs = Observer::new();
    obs.set_owners(Some(vec![0]));
    for _ in 0..3 {
        let team = view(&mut obs, &w, 0, &cfg);
        let guarded = view(&mut obs, &w, 0, &all);
        assert!(
            team.iter().zip(&guarded).all(|(a, b)| (a - b).abs() < 1e-5),
            "{team:?}\n{guarded:?}"
        );
        let ahead = w.actions().index_of(2, 3);
        w.step_team(&[ahead]);
    }
}
