//! The paper's metrics over many episodes: SR (success rate), DR (data collection rate over
//! successful episodes), DSR = SR·DR, CR (episodes with a UAV collision), plus zone-entry and
//! timeout rates and mean mission time, with 95 % Wilson intervals for the rates.

use serde::{Deserialize, Serialize};

use crate::trajectory::Outcome;

/// Running counts over episodes; merge tallies from parallel workers with [`Tally::merge`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Episodes counted.
    pub episodes: u64,
    /// Successful episodes.
    pub successes: u64,
    /// Episodes that reached the destination.
    pub arrivals: u64,
    /// Episodes with a UAV collision.
    pub collisions: u64,
    /// Episodes with a no-fly-zone or area-edge entry.
    pub zone_entries: u64,
    /// Episodes that ran out of time.
    pub timeouts: u64,
    /// Σ collected/total over successful episodes.
    pub data_ratio_success: f64,
    /// Σ mission time over arrivals.
    pub mission_time_arrived: f64,
    /// Σ mission time over successful episodes.
    pub mission_time_success: f64,
}

impl Tally {
    /// Counts one episode.
    pub fn add(&mut self, o: &Outcome) {
        self.episodes += 1;
        self.successes += o.success as u64;
        self.arrivals += o.arrived as u64;
        self.collisions += o.collided_uav as u64;
        self.zone_entries += o.collided_zone as u64;
        self.timeouts += o.timed_out as u64;
        if o.success {
            self.data_ratio_success += o.data_ratio();
            self.mission_time_success += o.mission_time_s;
        }
        if o.arrived {
            self.mission_time_arrived += o.mission_time_s;
        }
    }

    /// Adds another tally's counts.
    pub fn merge(&mut self, other: &Tally) {
        self.episodes += other.episodes;
        self.successes += other.successes;
        self.arrivals += other.arrivals;
        self.collisions += other.collisions;
        self.zone_entries += other.zone_entries;
        self.timeouts += other.timeouts;
        self.data_ratio_success += other.data_ratio_success;
        self.mission_time_arrived += other.mission_time_arrived;
        self.mission_time_success += other.mission_time_success;
    }

    /// The rates.
    pub fn summary(&self) -> Summary {
        let n = self.episodes;
        let rate = |k: u64| if n > 0 { k as f64 / n as f64 } else { 0.0 };
        let mean = |sum: f64, k: u64| if k > 0 { sum / k as f64 } else { f64::NAN };
        let sr = rate(self.successes);
        let dr = mean(self.data_ratio_success, self.successes);
        Summary {
            episodes: n,
            sr,
            sr_ci: wilson(self.successes, n),
            dr,
            dsr: if dr.is_nan() { 0.0 } else { sr * dr },
            cr: rate(self.collisions),
            cr_ci: wilson(self.collisions, n),
            zone_rate: rate(self.zone_entries),
            timeout_rate: rate(self.timeouts),
            arrival_rate: rate(self.arrivals),
            mission_time_s: mean(self.mission_time_arrived, self.arrivals),
            mission_time_success_s: mean(self.mission_time_success, self.successes),
        }
    }
}

impl<'a> FromIterator<&'a Outcome> for Tally {
    fn from_iter<I: IntoIterator<Item = &'a Outcome>>(iter: I) -> Self {
        let mut t = Tally::default();
        iter.into_iter().for_each(|o| t.add(o));
        t
    }
}

/// Rates over a set of episodes (fractions in [0, 1]; times in s; NaN where undefined).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Episodes.
    pub episodes: u64,
    /// Success rate.
    pub sr: f64,
    /// 95 % Wilson interval of SR.
    pub sr_ci: (f64, f64),
    /// Mean data collection rate over successful episodes.
    pub dr: f64,
    /// SR · DR.
    pub dsr: f64,
    /// Collision rate (episodes with a UAV collision).
    pub cr: f64,
    /// 95 % Wilson interval of CR.
    pub cr_ci: (f64, f64),
    /// Rate of episodes with a no-fly-zone or area-edge entry.
    pub zone_rate: f64,
    /// Rate of episodes that ran out of time.
    pub timeout_rate: f64,
    /// Rate of episodes that reached the destination.
    pub arrival_rate: f64,
    /// Mean mission time over episodes that arrived.
    pub mission_time_s: f64,
    /// Mean mission time over successful episodes.
    pub mission_time_success_s: f64,
}

/// The 95 % Wilson score interval for `k` successes in `n` trials.
pub fn wilson(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let n = n as f64;
    let p = k as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(success: bool, collided: bool, collected: f64, time: f64) -> Outcome {
        Outcome {
            success,
            arrived: success,
            collided_uav: collided,
            collided_zone: false,
            timed_out: !success && !collided,
            mission_time_s: time,
            collected,
            total: 4.0,
        }
    }

    #[test]
    fn rates_over_episodes() {
        let eps = [
            outcome(true, false, 4.0, 60.0),
            outcome(true, false, 3.0, 80.0),
            outcome(false, true, 1.0, 100.0),
            outcome(false, false, 0.0, 100.0),
        ];
        let s = eps.iter().collect::<Tally>().summary();
        assert_eq!(s.episodes, 4);
        assert_eq!(s.sr, 0.5);
        assert_eq!(s.dr, (1.0 + 0.75) / 2.0);
        assert_eq!(s.dsr, 0.5 * 0.875);
        assert_eq!(s.cr, 0.25);
        assert_eq!(s.timeout_rate, 0.25);
        assert_eq!(s.mission_time_s, 70.0);
    }

    #[test]
    fn merging_equals_counting_together() {
        let a = [
            outcome(true, false, 4.0, 60.0),
            outcome(false, true, 1.0, 100.0),
        ];
        let b = [outcome(true, false, 2.0, 50.0)];
        let mut t = a.iter().collect::<Tally>();
        t.merge(&b.iter().collect::<Tally>());
        assert_eq!(t, a.iter().chain(&b).collect::<Tally>());
    }

    #[test]
    fn wilson_interval_matches_the_textbook() {
        // 94 of 100: the Wilson interval is [0.8752, 0.9722].
        let (lo, hi) = wilson(94, 100);
        assert!(
            (lo - 0.8752).abs() < 1e-4 && (hi - 0.9722).abs() < 1e-4,
            "{lo} {hi}"
        );
        // 0 of 5000 still has a positive upper bound (3.84/5003.84 ≈ 0.000767).
        let (lo, hi) = wilson(0, 5000);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.000_767).abs() < 1e-5, "{hi}");
        assert_eq!(wilson(0, 0), (0.0, 1.0));
    }
}
