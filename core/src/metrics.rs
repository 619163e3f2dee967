//! The paper's metrics over many episodes: SR (success rate), DR (data collection rate over
//! successful episodes), DSR = SR·DR, CR (episodes with a UAV collision), plus zone-entry and
//! timeout rates and mean mission time, with 95 % Wilson intervals for the rates.

use serde::{Deserialize, Serialize};

use crate::trajectory::Outcome;

mod team;

pub use team::{TeamSummary, TeamTally};

/// Running counts over episodes; merge tallies from parallel workers with [`Tally::merge`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Episodes counted.
    pub episodes: u64,
    /// Successful episodes.
    pub successes: u64,
    /// Episodes that reached the destination.
    pub arrivals: u64,
    /// Episodes with a UAV collision (a team's: with another UAV or between its members).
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
    /// Σ the missions' lower bounds on their time ([`crate::bound`]), over the episodes
    /// counted with one ([`Tally::add_bounded`]).
    #[serde(default)]
    pub bound_sum: f64,
    /// Episodes counted with their bound.
    #[serde(default)]
    pub bounded: u64,
    /// Σ mission time / bound over the arrivals counted with a positive bound.
    #[serde(default)]
    pub ratio_arrived: f64,
    /// Arrivals counted with a positive bound.
    #[serde(default)]
    pub bounded_arrivals: u64,
    /// Sum of the squared mission times of the arrivals (for the mean's interval).
    #[serde(default)]
    pub mission_time_arrived_sq: f64,
}

impl Tally {
    /// Counts one episode.
    pub fn add(&mut self, o: &Outcome) {
        self.episodes += 1;
        self.successes += o.success as u64;
        self.arrivals += o.arrived as u64;
        self.collisions += (o.collided_uav || o.collided_mate) as u64;
        self.zone_entries += o.collided_zone as u64;
        self.timeouts += o.timed_out as u64;
        if o.success {
            self.data_ratio_success += o.data_ratio();
            self.mission_time_success += o.mission_time_s;
        }
        if o.arrived {
            self.mission_time_arrived += o.mission_time_s;
            self.mission_time_arrived_sq += o.mission_time_s * o.mission_time_s;
        }
    }

    /// Counts one episode whose mission's lower bound on its time is `bound_s`
    /// ([`crate::bound::mission_bound`]).
    pub fn add_bounded(&mut self, o: &Outcome, bound_s: f64) {
        self.add(o);
        self.bound_sum += bound_s;
        self.bounded += 1;
        if o.arrived && bound_s > 0.0 {
            self.ratio_arrived += o.mission_time_s / bound_s;
            self.bounded_arrivals += 1;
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
        self.bound_sum += other.bound_sum;
        self.bounded += other.bounded;
        self.ratio_arrived += other.ratio_arrived;
        self.bounded_arrivals += other.bounded_arrivals;
        self.mission_time_arrived_sq += other.mission_time_arrived_sq;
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
            mission_time_half_ci_s: mean_half_interval(
                self.mission_time_arrived,
                self.mission_time_arrived_sq,
                self.arrivals,
            ),
            mission_time_success_s: mean(self.mission_time_success, self.successes),
            lower_bound_s: mean(self.bound_sum, self.bounded),
            bound_ratio: mean(self.ratio_arrived, self.bounded_arrivals),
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

/// Half the width of the 95 % normal interval of a mean, from the sum and the sum of squares of
/// `k` values (NaN below two values).
pub fn mean_half_interval(sum: f64, sum_sq: f64, k: u64) -> f64 {
    if k < 2 {
        return f64::NAN;
    }
    let n = k as f64;
    let mean = sum / n;
    let var = ((sum_sq - n * mean * mean) / (n - 1.0)).max(0.0);
    1.96 * (var / n).sqrt()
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
    /// Half the width of its 95 % interval (normal approximation).
    #[serde(default)]
    pub mission_time_half_ci_s: f64,
    /// Mean mission time over successful episodes.
    pub mission_time_success_s: f64,
    /// Mean lower bound on the missions' time ([`crate::bound`]; NaN when no episode was
    /// counted with its bound).
    #[serde(default = "nan")]
    pub lower_bound_s: f64,
    /// Mean over arrivals of mission time / the mission's lower bound (the figure of merit
    /// beside SR; NaN when none).
    #[serde(default = "nan")]
    pub bound_ratio: f64,
}

fn nan() -> f64 {
    f64::NAN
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

    #[test]
    fn the_mean_times_interval_is_the_normal_one() {
        // 10, 20, 30: mean 20, sample sd 10, 1.96 * 10 / sqrt(3) = 11.316.
        let h = mean_half_interval(60.0, 1400.0, 3);
        assert!((h - 11.316).abs() < 1e-3, "{h}");
        assert!(mean_half_interval(10.0, 100.0, 1).is_nan());
    }

    fn outcome(success: bool, collided: bool, collected: f64, time: f64) -> Outcome {
        Outcome {
            success,
            arrived: success,
            collided_uav: collided,
            collided_mate: false,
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
    fn the_bound_is_averaged_over_all_episodes_and_the_ratio_over_arrivals() {
        let mut t = Tally::default();
        t.add_bounded(&outcome(true, false, 4.0, 60.0), 30.0); // ratio 2
        t.add_bounded(&outcome(true, false, 4.0, 45.0), 30.0); // ratio 1.5
        t.add_bounded(&outcome(false, true, 1.0, 100.0), 20.0); // did not arrive
        let s = t.summary();
        assert!(
            (s.lower_bound_s - 80.0 / 3.0).abs() < 1e-12,
            "{}",
            s.lower_bound_s
        );
        assert!((s.bound_ratio - 1.75).abs() < 1e-12, "{}", s.bound_ratio);
        let mut halves = Tally::default();
        halves.add_bounded(&outcome(true, false, 4.0, 60.0), 30.0);
        let mut rest = Tally::default();
        rest.add_bounded(&outcome(true, false, 4.0, 45.0), 30.0);
        rest.add_bounded(&outcome(false, true, 1.0, 100.0), 20.0);
        halves.merge(&rest);
        assert_eq!(halves, t);
        // Unbounded tallies say NaN, not 0.
        let plain: Tally = [outcome(true, false, 4.0, 60.0)].iter().collect();
        assert!(plain.summary().lower_bound_s.is_nan() && plain.summary().bound_ratio.is_nan());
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
