//! The lower bound on a mission's time: no policy lands with all the data sooner than its
//! flight or its link allows.
//!
//! - **Flight**: the UAV lands once within the goal tolerance of p^D, flying at most v_max:
//!   (|p^D − p^S| − tolerance)⁺ / v_max. No-fly zones only lengthen the way.
//! - **Link**: under TDMA one node sends at a time, at most at the rate directly above it,
//!   R_max = B · log2(1 + S(0)) (S(0) = −2.98 dB with the paper's radio, R_max ≈ 0.588 units/s):
//!   Σ D_n / R_max.
//! - **A team** (SPEC.md, "Teams") lands with its last member: the flight bound is the longest
//!   member's; K members hear at most K nodes at once and a node sends to one member at a
//!   time, so the link bound is max(Σ D_n / (K' · R_max), max_n D_n / R_max), K' the smaller
//!   of K and the number of nodes holding data (K = 1: Σ D_n / R_max, as above).
//!
//! The bound is the larger of the two; a mission's *ratio* is its mission time over the bound
//! (≥ 1 for a mission that lands with all its data; a policy that skips nodes may land sooner).

use serde::{Deserialize, Serialize};

use crate::EnvConfig;
use crate::radio::Radio;
use crate::scenario::Scenario;

/// A mission's two lower bounds on its time, in s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissionBound {
    /// The straight flight to the landing area at full speed.
    pub flight_s: f64,
    /// Every node's data sent one node at a time at the best rate (infinite when some node
    /// holds data and even the rate directly above it is 0).
    pub link_s: f64,
}

impl MissionBound {
    /// The mission's lower bound: the larger of the two.
    pub fn seconds(&self) -> f64 {
        self.flight_s.max(self.link_s)
    }
}

/// The lower bounds of `scenario` flown in the world `cfg`.
pub fn mission_bound(cfg: &EnvConfig, scenario: &Scenario) -> MissionBound {
    let flight_s = scenario
        .members()
        .map(|u| {
            let distance = (u.destination - u.start).length();
            (distance - cfg.world.goal_tolerance).max(0.0) / cfg.motion.max_speed
        })
        .fold(0.0, f64::max);
    let radio = Radio::new(&cfg.radio, scenario.altitude, scenario.snr_threshold_db);
    let best_rate = radio.rate(0.0);
    let data: f64 = scenario.nodes.iter().map(|n| n.data).sum();
    let holding = scenario.nodes.iter().filter(|n| n.data > 0.0).count();
    let parallel = scenario.team_size().min(holding).max(1);
    let link_s = if data <= 0.0 {
        0.0
    } else if best_rate > 0.0 && parallel == 1 {
        data / best_rate
    } else if best_rate > 0.0 {
        let largest = scenario.nodes.iter().map(|n| n.data).fold(0.0, f64::max);
        (data / (parallel as f64 * best_rate)).max(largest / best_rate)
    } else {
        f64::INFINITY
    };
    MissionBound { flight_s, link_s }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;
    use crate::scenario::NodeSpec;

    fn mission(start: Vec2, destination: Vec2, data: &[f64]) -> Scenario {
        let mut s = crate::scenario::open_scenario(start, destination);
        s.nodes = data
            .iter()
            .enumerate()
            .map(|(i, &d)| NodeSpec {
                position: Vec2::new(20.0 + 10.0 * i as f64, 50.0),
                data: d,
            })
            .collect();
        s
    }

    #[test]
    fn the_best_rate_is_0_588_units_a_second_directly_above_a_node() {
        // S(0) = P/N · H^-α = 1.2589e-3 W / 1e-6 W / 50² = 0.50357 (−2.98 dB);
        // log2(1.50357) = 0.58840.
        let s = mission(Vec2::new(10.0, 10.0), Vec2::new(10.0, 10.0), &[1.0]);
        let b = mission_bound(&EnvConfig::default(), &s);
        assert!(
            (1.0 / b.link_s - 0.58840).abs() < 5e-5,
            "{}",
            1.0 / b.link_s
        );
    }

    #[test]
    fn the_bound_is_the_longer_of_flight_and_link() {
        let cfg = EnvConfig::default();
        // 90 m less the 1 m tolerance at 5 m/s: 17.8 s; 2 + 3 units at 0.58840/s: 8.50 s.
        let far = mission(Vec2::new(5.0, 50.0), Vec2::new(95.0, 50.0), &[2.0, 3.0]);
        let b = mission_bound(&cfg, &far);
        assert!((b.flight_s - 17.8).abs() < 1e-12, "{}", b.flight_s);
        assert!((b.link_s - 5.0 / 0.58840).abs() < 1e-3, "{}", b.link_s);
        assert_eq!(b.seconds(), b.flight_s);
        // Eight nodes of 2 units: 27.2 s of link against 17.8 s of flight.
        let heavy = mission(Vec2::new(5.0, 50.0), Vec2::new(95.0, 50.0), &[2.0; 8]);
        let b = mission_bound(&cfg, &heavy);
        assert!((b.link_s - 16.0 / 0.58840).abs() < 1e-2, "{}", b.link_s);
        assert_eq!(b.seconds(), b.link_s);
        // Already within the tolerance, no data: 0.
        let here = mission(Vec2::new(50.0, 50.0), Vec2::new(50.5, 50.0), &[]);
        assert_eq!(mission_bound(&cfg, &here).seconds(), 0.0);
    }

    #[test]
    fn data_no_rate_can_send_makes_the_link_bound_infinite() {
        let mut s = mission(Vec2::new(5.0, 50.0), Vec2::new(95.0, 50.0), &[1.0]);
        s.snr_threshold_db = 10.0; // S(0) is −2.98 dB: never linked.
        assert_eq!(
            mission_bound(&EnvConfig::default(), &s).link_s,
            f64::INFINITY
        );
    }

    #[test]
    fn a_team_lands_with_its_longest_flight_and_shares_the_link_node_by_node() {
        let cfg = EnvConfig::default();
        let r = 0.588_40;
        let mut s = mission(
            Vec2::new(5.0, 50.0),
            Vec2::new(15.0, 50.0),
            &[2.0, 2.0, 2.0, 2.0],
        );
        let mut mate = s.uav.clone();
        mate.start = Vec2::new(5.0, 10.0);
        mate.destination = Vec2::new(95.0, 10.0);
        s.mates.push(mate.clone());
        // Two members: 8 units over two links; the mate's 90 m flight (17.8 s) is the longer.
        let b = mission_bound(&cfg, &s);
        assert!((b.flight_s - 17.8).abs() < 1e-12, "{}", b.flight_s);
        assert!((b.link_s - 4.0 / r).abs() < 1e-3, "{}", b.link_s);
        // Three members: 8 / 3 units each.
        mate.start = Vec2::new(5.0, 90.0);
        s.mates.push(mate);
        assert!((mission_bound(&cfg, &s).link_s - 8.0 / 3.0 / r).abs() < 1e-3);
        // One node of 6 units cannot be shared: 6 units at one link.
        s.nodes.truncate(2);
        s.nodes[0].data = 6.0;
        assert!((mission_bound(&cfg, &s).link_s - 6.0 / r).abs() < 1e-2);
        // More members than nodes: no faster than one link per node.
        s.nodes[0].data = 2.0;
        assert!((mission_bound(&cfg, &s).link_s - 2.0 / r).abs() < 1e-3);
    }

    #[test]
    fn no_policy_lands_with_all_the_data_before_the_bound() {
        // Every baseline, on 200 random missions: a mission that lands with every unit takes
        // at least its bound.
        use crate::policy::planner::{Planner, PlannerConfig};
        use crate::policy::{Policy, Straight, Waypoints};
        let cfg = EnvConfig::default();
        let generator = crate::config::GeneratorConfig::default();
        let mut checked = 0;
        for i in 0..200 {
            let s = crate::scenario::generate(&generator, &mut crate::rng::stream(7, i)).unwrap();
            let bound = mission_bound(&cfg, &s).seconds();
            let policies: [Box<dyn Policy>; 3] = [
                Box::new(Straight),
                Box::new(Waypoints::default()),
                Box::new(Planner::new(PlannerConfig::default())),
            ];
            for (k, mut policy) in policies.into_iter().enumerate() {
                let o = crate::trajectory::evaluate(&cfg, &s, policy.as_mut()).unwrap();
                if o.arrived && o.collected >= o.total - 1e-9 {
                    checked += 1;
                    assert!(
                        o.mission_time_s >= bound - 1e-9,
                        "mission {i}, policy {k}: {} s < bound {bound} s",
                        o.mission_time_s
                    );
                }
            }
        }
        assert!(
            checked > 100,
            "{checked} missions landed with all their data"
        );
    }
}
