//! A team's trajectory file is verifiable from the file alone (with the config it was flown
//! under, SPEC.md, "Teams"): each member's motion follows from its recorded action and
//! heading, its landings from that motion, the nodes' data from the radio's matching of the
//! members to the nodes at every radio sub-step, and every collision, with another UAV or a
//! team mate, from the recorded positions at every ORCA sub-step instant.

use uav_core::actions::ActionSet;
use uav_core::config::{EnvConfig, GeneratorConfig, Range};
use uav_core::geometry::{Vec2, closest_approach_both_stopping, first_time_within, unit};
use uav_core::policy::{PolicyChoice, PolicyKind};
use uav_core::radio::Radio;
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::trajectory::{Trajectory, simulate_team};

/// What the file says one member did over one step.
#[derive(Clone, Copy)]
struct Flight {
    airborne: bool,
    p0: Vec2,
    velocity: Vec2,
    /// When in the step it stops (lands), Δt if it does not.
    stop: f64,
}

impl Flight {
    fn at(&self, t: f64) -> Vec2 {
        self.p0 + self.velocity * t.min(self.stop)
    }
}

/// What the file alone says about a mission, member by member.
#[derive(Debug, Default, PartialEq)]
struct Derived {
    collided_uav: Vec<bool>,
    collided_mate: Vec<bool>,
    landed_at: Vec<Option<f64>>,
    collected: Vec<f64>,
}

fn rederive(cfg: &EnvConfig, t: &Trajectory) -> Derived {
    let s = &t.scenario;
    let members: Vec<_> = s.members().collect();
    let k = members.len();
    let dt = cfg.world.dt;
    let actions = ActionSet::new(&cfg.motion, dt).unwrap();
    let radio = Radio::new(&cfg.radio, s.altitude, s.snr_threshold_db);
    let nodes: Vec<Vec2> = s.nodes.iter().map(|n| n.position).collect();
    let mut d = Derived {
        collided_uav: vec![false; k],
        collided_mate: vec![false; k],
        landed_at: vec![None; k],
        collected: vec![0.0; k],
    };
    for (step, w) in t.steps.windows(2).enumerate() {
        let (prev, cur) = (&w[0], &w[1]);
        // Each member's motion: its action's speed on its new heading, until it lands.
        let flights: Vec<Flight> = (0..k)
            .map(|m| {
                let (was, now) = (&prev.uavs[m], &cur.uavs[m]);
                if was.landed {
                    assert!(now.landed && now.action.is_none() && now.position == was.position);
                    return Flight {
                        airborne: false,
                        p0: was.position,
                        velocity: Vec2::ZERO,
                        stop: 0.0,
                    };
                }
                let a = actions
                    .get(now.action.expect("an airborne member acts"))
                    .unwrap();
                let velocity = a.speed * unit(now.heading);
                let dest = members[m].destination;
                let lands =
                    first_time_within(was.position, velocity, dest, cfg.world.goal_tolerance, dt);
                assert_eq!(
                    lands.is_some(),
                    now.landed,
                    "step {step}, member {m}: landing"
                );
                if let Some(at) = lands {
                    assert_eq!(now.position, dest, "a landed member is at its destination");
                    d.landed_at[m] = Some(prev.t + at);
                } else {
                    assert_eq!(
                        now.position,
                        was.position + velocity * dt,
                        "step {step}, member {m}"
                    );
                }
                Flight {
                    airborne: true,
                    p0: was.position,
                    velocity,
                    stop: lands.unwrap_or(dt),
                }
            })
            .collect();
        // The data: the radio's matching at each radio sub-step, from the recorded remainders.
        let mut remaining = prev.remaining.clone();
        let mut got = vec![0.0; k * nodes.len()];
        let mut totals = vec![0.0; k];
        radio.collect_team(
            k,
            |u, x| flights[u].airborne.then(|| flights[u].at(x * dt)),
            dt,
            &nodes,
            &mut remaining,
            &mut got,
            &mut totals,
        );
        assert_eq!(remaining, cur.remaining, "step {step}: the nodes' data");
        for (c, t) in d.collected.iter_mut().zip(&totals) {
            *c += t;
        }
        // Team mates: both fly straight until they land, then hover.
        for j in 0..k {
            for i in 0..j {
                let (a, b) = (flights[i], flights[j]);
                if !(a.airborne && b.airborne) {
                    continue;
                }
                let dist = closest_approach_both_stopping(
                    b.p0 - a.p0,
                    (a.velocity, a.stop),
                    (b.velocity, b.stop),
                    dt,
                );
                if dist - members[i].radius - members[j].radius <= 0.0 {
                    d.collided_mate[i] = true;
                    d.collided_mate[j] = true;
                }
            }
        }
        // The other UAVs: straight between recorded instants (the step's start, `sub`, end).
        let mut instants: Vec<(f64, Vec<Vec2>)> =
            vec![(prev.t, prev.others.iter().map(|o| o.position).collect())];
        for sub in &cur.sub {
            for (m, f) in flights.iter().enumerate() {
                let gap = (sub.uavs[m] - f.at(sub.t - prev.t)).length();
                assert!(
                    gap < 1e-9,
                    "step {step}: member {m} at a sub-step, {gap} off"
                );
            }
            instants.push((sub.t, sub.others.clone()));
        }
        instants.push((cur.t, cur.others.iter().map(|o| o.position).collect()));
        for pair in instants.windows(2) {
            let ((t0, b0), (t1, b1)) = (&pair[0], &pair[1]);
            let (t0, len) = (t0 - prev.t, t1 - t0);
            for (m, f) in flights.iter().enumerate().filter(|(_, f)| f.airborne) {
                let a0 = f.at(t0);
                let own_stop = (f.stop - t0).clamp(0.0, len);
                for (j, o) in cur.others.iter().enumerate() {
                    let vb = (b1[j] - b0[j]) / len;
                    let dist = closest_approach_both_stopping(
                        b0[j] - a0,
                        (f.velocity, own_stop),
                        (vb, len),
                        len,
                    );
                    if dist - members[m].radius - o.radius <= 0.0 {
                        d.collided_uav[m] = true;
                    }
                }
            }
        }
    }
    d
}

#[test]
fn team_data_collisions_and_landings_can_be_rederived_from_the_file_alone() {
    let cfg = EnvConfig::default();
    assert!(cfg.others.orca_substeps > 1 && cfg.radio.substeps > 1);
    let g = GeneratorConfig {
        team: Range::new(2, 4),
        others: Range::new(10, 20),
        ..GeneratorConfig::default()
    };
    let (mut mates, mut others, mut landings, mut shared) = (0, 0, 0, 0);
    for i in 0..60 {
        let s = generate(&g, &mut stream(91, i)).unwrap();
        let k = s.team_size();
        // Waypoints ignore everyone: members meet above the nodes and cross the others' paths.
        let choice = if i % 2 == 0 {
            PolicyChoice::plain(PolicyKind::Waypoints)
        } else {
            PolicyChoice::planner()
        };
        let mut policies: Vec<_> = (0..k).map(|_| choice.build()).collect();
        let traj = simulate_team(&cfg, &s, &mut policies).unwrap();
        // Everything below reads the file, not the world.
        let file: Trajectory =
            serde_json::from_str(&serde_json::to_string(&traj).unwrap()).unwrap();
        let d = rederive(&cfg, &file);
        for (m, out) in file.members.iter().enumerate() {
            let what = format!("mission {i}, member {m} of {k}");
            assert_eq!(
                d.collided_uav[m], out.collided_uav,
                "{what}: other-UAV collision"
            );
            assert_eq!(
                d.collided_mate[m], out.collided_mate,
                "{what}: team-mate collision"
            );
            assert_eq!(d.landed_at[m].is_some(), out.arrived, "{what}: landing");
            if let Some(at) = d.landed_at[m] {
                assert!(
                    (at - out.mission_time_s).abs() < 1e-9,
                    "{what}: landing time"
                );
            }
            assert!(
                (d.collected[m] - out.collected).abs() < 1e-9,
                "{what}: data"
            );
            mates += out.collided_mate as u32;
            others += out.collided_uav as u32;
            landings += out.arrived as u32;
        }
        shared += (file.members.iter().filter(|m| m.collected > 0.0).count() > 1) as u32;
        assert_eq!(
            file.outcome.collided_mate,
            d.collided_mate.iter().any(|c| *c)
        );
    }
    // The test checks something of each kind.
    assert!(
        mates > 0 && others > 0 && landings > 0 && shared > 0,
        "{mates} {others} {landings} {shared}"
    );
    eprintln!(
        "60 team missions: {mates} team-mate and {others} other-UAV collisions (member-wise), {landings} landings, {shared} with data shared"
    );
}
