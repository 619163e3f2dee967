//! The reward of paper III-B: R = R_d + R_c + R_o + R_t + R_g + R_s, plus the optional
//! progress term β·(d_g,t − d_g,t+1) (beyond the paper; off when β = 0).

use serde::{Deserialize, Serialize};

use crate::config::RewardConfig;

/// What happened in one step, as the reward sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepFacts {
    /// Data collected during the step, Σ D^L_nt − Σ D^L_nt+1.
    pub collected: f64,
    /// Smallest clearance d_tmin − r − r_j to any other UAV during the step (∞ when alone).
    pub min_clearance: f64,
    /// Whether p_t+1 is inside a no-fly zone or outside the area.
    pub in_zone: bool,
    /// Time left after the step, s_tt+1.
    pub time_left: f64,
    /// Distance to the destination before the step, d_g,t.
    pub dist_before: f64,
    /// Distance to the destination after the step, d_g,t+1.
    pub dist_after: f64,
    /// Maximum speed v_max.
    pub max_speed: f64,
    /// Whether the UAV arrived (p_t+1 = p^D).
    pub arrived: bool,
    /// Whether the deadline passed without arrival at this step.
    pub timed_out: bool,
    /// The heading change of the step, |φ_r| in radians.
    pub turn: f64,
}

/// The reward split into its terms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RewardTerms {
    /// R_d = α1 · collected.
    pub data: f64,
    /// R_c: −α2 on contact, −α2·(1 − c/d_b) inside the buffer.
    pub collision: f64,
    /// R_o = −α3 inside a no-fly zone or outside the area.
    pub zone: f64,
    /// R_t = α4 · (s_tt+1 − T^min_gt+1) once the deadline is out of reach.
    pub deadline: f64,
    /// R_g = α5 on arrival.
    pub arrival: f64,
    /// R_s = −α6 every step.
    pub step: f64,
    /// β · (d_g,t − d_g,t+1), beyond the paper.
    pub progress: f64,
    /// −timeout when the deadline passes without arrival, beyond the paper.
    #[serde(default)]
    pub timeout: f64,
    /// −turn · |φ_r|, beyond the paper (smooth flight).
    #[serde(default)]
    pub turn: f64,
}

impl RewardTerms {
    /// Computes every term of one step.
    pub fn compute(cfg: &RewardConfig, f: &StepFacts) -> Self {
        let collision = if f.min_clearance <= 0.0 {
            -cfg.alpha2
        } else if f.min_clearance <= cfg.distance_buffer {
            -cfg.alpha2 * (1.0 - f.min_clearance / cfg.distance_buffer)
        } else {
            0.0
        };
        let t_min = f.dist_after / f.max_speed;
        let deadline = if f.time_left < t_min {
            cfg.alpha4 * (f.time_left - t_min)
        } else {
            0.0
        };
        Self {
            data: cfg.alpha1 * f.collected,
            collision,
            zone: if f.in_zone { -cfg.alpha3 } else { 0.0 },
            deadline,
            arrival: if f.arrived { cfg.alpha5 } else { 0.0 },
            step: -cfg.alpha6,
            progress: cfg.progress * (f.dist_before - f.dist_after),
            timeout: if f.timed_out { -cfg.timeout } else { 0.0 },
            turn: -cfg.turn * f.turn,
        }
    }

    /// The sum R_t.
    pub fn total(&self) -> f64 {
        self.data
            + self.collision
            + self.zone
            + self.deadline
            + self.arrival
            + self.step
            + self.progress
            + self.timeout
            + self.turn
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet() -> StepFacts {
        StepFacts {
            collected: 0.0,
            min_clearance: f64::INFINITY,
            in_zone: false,
            time_left: 50.0,
            dist_before: 60.0,
            dist_after: 55.0,
            max_speed: 5.0,
            arrived: false,
            timed_out: false,
            turn: 0.0,
        }
    }

    #[test]
    fn a_quiet_step_costs_only_the_step_penalty() {
        let t = RewardTerms::compute(&RewardConfig::default(), &quiet());
        assert_eq!(
            t,
            RewardTerms {
                step: -0.05,
                ..RewardTerms::default()
            }
        );
        assert_eq!(t.total(), -0.05);
    }

    #[test]
    fn turn_term_costs_per_radian() {
        let cfg = RewardConfig {
            turn: 0.5,
            ..RewardConfig::default()
        };
        let t = RewardTerms::compute(
            &cfg,
            &StepFacts {
                turn: std::f64::consts::PI / 9.0,
                ..quiet()
            },
        );
        assert!((t.turn + 0.5 * std::f64::consts::PI / 9.0).abs() < 1e-15);
        assert_eq!(
            RewardTerms::compute(
                &RewardConfig::default(),
                &StepFacts {
                    turn: 1.0,
                    ..quiet()
                }
            )
            .turn,
            0.0
        );
    }

    #[test]
    fn data_term_is_alpha1_per_unit() {
        let cfg = RewardConfig {
            alpha1: 2.0,
            ..RewardConfig::default()
        };
        let t = RewardTerms::compute(
            &cfg,
            &StepFacts {
                collected: 0.75,
                ..quiet()
            },
        );
        assert_eq!(t.data, 1.5);
    }

    #[test]
    fn collision_term_has_contact_and_buffer_branches() {
        // S2: α2 = 30, d_b = 1.
        let mut cfg = RewardConfig::default();
        cfg.apply_setting(crate::config::Setting::S2);
        let at = |c: f64| {
            RewardTerms::compute(
                &cfg,
                &StepFacts {
                    min_clearance: c,
                    ..quiet()
                },
            )
            .collision
        };
        assert_eq!(at(-0.3), -30.0);
        assert_eq!(at(0.0), -30.0);
        assert!((at(0.25) - -22.5).abs() < 1e-12);
        assert!((at(1.0) - 0.0).abs() < 1e-12);
        assert_eq!(at(1.01), 0.0);
        assert_eq!(at(f64::INFINITY), 0.0);
    }

    #[test]
    fn zone_arrival_and_step_terms() {
        let cfg = RewardConfig::default();
        let t = RewardTerms::compute(
            &cfg,
            &StepFacts {
                in_zone: true,
                ..quiet()
            },
        );
        assert_eq!(t.zone, -10.0);
        let t = RewardTerms::compute(
            &cfg,
            &StepFacts {
                arrived: true,
                dist_after: 0.0,
                ..quiet()
            },
        );
        assert_eq!(t.arrival, 30.0);
        assert_eq!(t.deadline, 0.0);
    }

    #[test]
    fn deadline_term_fires_only_when_the_deadline_is_out_of_reach() {
        let cfg = RewardConfig::default();
        // 55 away at v_max 5 needs 11 s: 12 s left is fine, 8 s left costs 0.5 · (8 − 11).
        let ok = RewardTerms::compute(
            &cfg,
            &StepFacts {
                time_left: 12.0,
                ..quiet()
            },
        );
        assert_eq!(ok.deadline, 0.0);
        let late = RewardTerms::compute(
            &cfg,
            &StepFacts {
                time_left: 8.0,
                ..quiet()
            },
        );
        assert!((late.deadline - -1.5).abs() < 1e-12);
    }

    #[test]
    fn progress_term_is_off_by_default_and_rewards_closing_in() {
        let t = RewardTerms::compute(&RewardConfig::default(), &quiet());
        assert_eq!(t.progress, 0.0);
        let cfg = RewardConfig {
            progress: 0.5,
            ..RewardConfig::default()
        };
        let t = RewardTerms::compute(&cfg, &quiet());
        assert_eq!(t.progress, 2.5);
        let away = RewardTerms::compute(
            &cfg,
            &StepFacts {
                dist_after: 62.0,
                ..quiet()
            },
        );
        assert_eq!(away.progress, -1.0);
    }
}

#[cfg(test)]
mod timeout_tests {
    use super::*;

    #[test]
    fn timeout_penalty_is_off_by_default() {
        let f = StepFacts {
            collected: 0.0,
            min_clearance: f64::INFINITY,
            in_zone: false,
            time_left: 0.0,
            dist_before: 3.0,
            dist_after: 3.0,
            max_speed: 5.0,
            arrived: false,
            timed_out: true,
            turn: 0.0,
        };
        assert_eq!(
            RewardTerms::compute(&RewardConfig::default(), &f).timeout,
            0.0
        );
        let cfg = RewardConfig {
            timeout: 20.0,
            ..RewardConfig::default()
        };
        assert_eq!(RewardTerms::compute(&cfg, &f).timeout, -20.0);
        assert_eq!(
            RewardTerms::compute(
                &cfg,
                &StepFacts {
                    timed_out: false,
                    ..f
                }
            )
            .timeout,
            0.0
        );
    }
}
