//! The IoT uplink (paper II-B..II-D): LoS path loss, the UAV's antenna gain, SNR, the
//! thresholded rate, TDMA scheduling by largest received power, the state's link indicator,
//! and the data collected over one step by integration over sub-steps.

use crate::config::{LinkIndicator, RadioConfig};
use crate::geometry::Vec2;

/// Converts decibels to a linear ratio.
pub fn db_to_linear(db: f64) -> f64 {
    libm::pow(10.0, db / 10.0)
}

/// Converts a linear ratio to decibels.
pub fn linear_to_db(x: f64) -> f64 {
    10.0 * libm::log10(x)
}

/// A radio link model evaluated at one altitude and threshold.
#[derive(Clone, Debug, PartialEq)]
pub struct Radio {
    /// Node transmit power P_n in W.
    pub tx_power_w: f64,
    /// Noise power N_s in W.
    pub noise_w: f64,
    /// Altitude H_V.
    pub altitude: f64,
    /// Path-loss exponent α.
    pub alpha: f64,
    /// SNR threshold T_s as a linear ratio.
    pub threshold: f64,
    /// Bandwidth factor of the rate.
    pub bandwidth: f64,
    /// Form of the link indicator.
    pub indicator: LinkIndicator,
    /// Sub-steps per step for integrating collected data.
    pub substeps: u32,
}

impl Radio {
    /// The link of `cfg` at `altitude` with threshold `snr_threshold_db`.
    pub fn new(cfg: &RadioConfig, altitude: f64, snr_threshold_db: f64) -> Self {
        Self {
            tx_power_w: db_to_linear(cfg.tx_power_dbm) * 1e-3,
            noise_w: cfg.noise_w,
            altitude,
            alpha: cfg.path_loss_exponent,
            threshold: db_to_linear(snr_threshold_db),
            bandwidth: cfg.bandwidth,
            indicator: cfg.link_indicator,
            substeps: cfg.substeps.max(1),
        }
    }

    /// Path loss L(d) = (d² + H²)^(α/2) for horizontal distance² `d2`.
    pub fn path_loss(&self, d2: f64) -> f64 {
        let x = d2 + self.altitude * self.altitude;
        if self.alpha == 2.0 {
            x
        } else {
            libm::pow(x, self.alpha / 2.0)
        }
    }

    /// UAV antenna gain G_V(d) = H / sqrt(d² + H²).
    pub fn antenna_gain(&self, d2: f64) -> f64 {
        self.altitude / (d2 + self.altitude * self.altitude).sqrt()
    }

    /// H · (d² + H²)^(-(1+α)/2) = G_V(d) / L(d), the channel's power gain.
    fn channel_gain(&self, d2: f64) -> f64 {
        let x = d2 + self.altitude * self.altitude;
        let g = if self.alpha == 2.0 {
            1.0 / (x * x.sqrt())
        } else {
            libm::pow(x, -(1.0 + self.alpha) / 2.0)
        };
        self.altitude * g
    }

    /// Received power P^r_n = P_n · G_V(d) · L(d)^-1 in W.
    pub fn received_power(&self, d2: f64) -> f64 {
        self.tx_power_w * self.channel_gain(d2)
    }

    /// SNR S_n = (P_n / N_s) · H · (d² + H²)^(-(1+α)/2), linear.
    pub fn snr(&self, d2: f64) -> f64 {
        self.received_power(d2) / self.noise_w
    }

    /// Rate R_n = bandwidth · log2(1 + S_n) if S_n ≥ T_s, else 0 (data units per second).
    pub fn rate(&self, d2: f64) -> f64 {
        let s = self.snr(d2);
        if s >= self.threshold {
            self.bandwidth * libm::log2(1.0 + s)
        } else {
            0.0
        }
    }

    /// Horizontal distance within which S_n ≥ T_s (0 if the threshold is never met).
    pub fn coverage_radius(&self) -> f64 {
        // S(d) = T  ⇔  (d² + H²)^((1+α)/2) = (P/N)·H/T.
        let k = self.tx_power_w / self.noise_w * self.altitude / self.threshold;
        let d2 = libm::pow(k, 2.0 / (1.0 + self.alpha)) - self.altitude * self.altitude;
        if d2 > 0.0 { d2.sqrt() } else { 0.0 }
    }

    /// The state's link indicator 1_nt for node `n`, given every node's received power
    /// (`powers[i]`, 0 for silent nodes).
    pub fn link_indicator(&self, powers: &[f64], n: usize) -> bool {
        match self.indicator {
            LinkIndicator::Snr => powers[n] / self.noise_w >= self.threshold,
            LinkIndicator::Sinr => {
                let interference: f64 = powers
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| i != n)
                    .map(|(_, p)| p)
                    .sum();
                powers[n] / (self.noise_w + interference) >= self.threshold
            }
        }
    }

    /// TDMA scheduling: the active node (remaining > 0) with the largest received power at
    /// `position`; ties go to the lowest index.
    pub fn schedule(&self, position: Vec2, nodes: &[Vec2], remaining: &[f64]) -> Option<usize> {
        // P^r is monotone in distance for equal transmit powers, so compare d² (cheaper).
        let mut best: Option<(usize, f64)> = None;
        for (i, (&p, &r)) in nodes.iter().zip(remaining).enumerate() {
            if r <= 0.0 {
                continue;
            }
            let d2 = (p - position).length_squared();
            if best.is_none_or(|(_, b)| d2 < b) {
                best = Some((i, d2));
            }
        }
        best.map(|(i, _)| i)
    }

    /// Collects data while the UAV moves along `path(s)` for `s ∈ [0, 1]` over `duration`
    /// seconds: `substeps` midpoint sub-steps, each serving the scheduled node at
    /// `min(remaining, R·dt)`. Updates `remaining` and returns what was collected per node in
    /// `collected` (same length), plus the total.
    pub fn collect(
        &self,
        path: impl Fn(f64) -> Vec2,
        duration: f64,
        nodes: &[Vec2],
        remaining: &mut [f64],
        collected: &mut [f64],
    ) -> f64 {
        collected.iter_mut().for_each(|c| *c = 0.0);
        let k = self.substeps;
        let dt = duration / k as f64;
        let mut total = 0.0;
        for i in 0..k {
            let s = (i as f64 + 0.5) / k as f64;
            let pos = path(s);
            let Some(n) = self.schedule(pos, nodes, remaining) else {
                break;
            };
            let got = send(
                &mut remaining[n],
                self.rate((nodes[n] - pos).length_squared()) * dt,
            );
            collected[n] += got;
            total += got;
        }
        total
    }

    /// Collects data while a team of `members` UAVs (at most [`MAX_TEAM`]) flies for
    /// `duration` seconds: member `u` is at `path(u, s)` for `s ∈ [0, 1]`, or out of the
    /// airspace (landed) where that is `None`. At each of the `substeps` midpoint sub-steps the
    /// (member, active node) pairs with S_n ≥ T_s are matched greedily in descending received
    /// power, ties to the lower member and then the lower node (SPEC.md, "Teams"): each member
    /// hears at most one node and each node sends to at most one member, `min(remaining, R·dt)`.
    /// Updates `remaining`, writes what each member got from each node into `collected`
    /// (member-major: `members × nodes.len()`) and each member's total into `totals`. With one
    /// member it is [`Radio::collect`], bit for bit (the paper's TDMA rule).
    ///
    /// # Panics
    /// If `members` exceeds [`MAX_TEAM`] or the buffers' lengths do not match.
    pub fn collect_team(
        &self,
        members: usize,
        path: impl Fn(usize, f64) -> Option<Vec2>,
        duration: f64,
        nodes: &[Vec2],
        remaining: &mut [f64],
        collected: &mut [f64],
        totals: &mut [f64],
    ) {
        assert!(members <= MAX_TEAM, "{members} members, at most {MAX_TEAM}");
        assert_eq!(collected.len(), members * nodes.len());
        assert_eq!(totals.len(), members);
        collected.iter_mut().for_each(|c| *c = 0.0);
        totals.iter_mut().for_each(|t| *t = 0.0);
        let k = self.substeps;
        let dt = duration / k as f64;
        let mut positions = [None; MAX_TEAM];
        for i in 0..k {
            let s = (i as f64 + 0.5) / k as f64;
            for (u, p) in positions.iter_mut().enumerate().take(members) {
                *p = path(u, s);
            }
            let mut heard: [Option<usize>; MAX_TEAM] = [None; MAX_TEAM];
            // Greedy matching: the strongest remaining pair, until none is left.
            loop {
                let mut best: Option<(f64, usize, usize)> = None;
                for (u, pos) in positions.iter().enumerate().take(members) {
                    let Some(pos) = *pos else { continue };
                    if heard[u].is_some() {
                        continue;
                    }
                    for (n, (&p, &r)) in nodes.iter().zip(remaining.iter()).enumerate() {
                        if r <= 0.0 || heard[..members].contains(&Some(n)) {
                            continue;
                        }
                        let d2 = (p - pos).length_squared();
                        // Strictly nearer only: a tie keeps the lower member, then node.
                        if best.is_none_or(|(b, _, _)| d2 < b) {
                            best = Some((d2, u, n));
                        }
                    }
                }
                // Received power falls with distance: when the strongest pair left is below
                // the threshold, so is every other.
                let Some((d2, u, n)) = best.filter(|&(d2, _, _)| self.snr(d2) >= self.threshold)
                else {
                    break;
                };
                heard[u] = Some(n);
                let got = send(&mut remaining[n], self.rate(d2) * dt);
                collected[u * nodes.len() + n] += got;
                totals[u] += got;
            }
        }
    }
}

/// Sends up to `amount` from a node holding `remaining` and returns what it sent; a tiny
/// residue is snapped to 0 so that the node goes silent exactly.
fn send(remaining: &mut f64, amount: f64) -> f64 {
    let got = amount.min(*remaining);
    if got > 0.0 {
        *remaining -= got;
        if *remaining < 1e-12 {
            *remaining = 0.0;
        }
        got
    } else {
        0.0
    }
}

/// The most harvesting UAVs a team may have (SPEC.md, "Teams").
pub const MAX_TEAM: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;

    fn radio(threshold_db: f64) -> Radio {
        Radio::new(&RadioConfig::default(), 50.0, threshold_db)
    }

    #[test]
    fn transmit_power_is_one_dbm() {
        assert!((radio(-5.0).tx_power_w - 1.2589254e-3).abs() < 1e-9);
    }

    #[test]
    fn snr_directly_below_is_minus_2_98_db() {
        // (1.2589e-3 / 1e-6) · 50 · 50^-3 = 0.50357 → -2.980 dB.
        let s = radio(-5.0).snr(0.0);
        assert!((s - 0.503_570).abs() < 1e-5, "{s}");
        assert!((linear_to_db(s) - (-2.98)).abs() < 0.005);
    }

    #[test]
    fn coverage_radius_matches_hand_computation() {
        // -5 dB: (d² + 2500)^1.5 = 1258.93·50/0.316228 → d = 30.15.
        assert!(
            (radio(-5.0).coverage_radius() - 30.15).abs() < 0.005,
            "{}",
            radio(-5.0).coverage_radius()
        );
        assert!(
            (radio(-4.0).coverage_radius() - 20.59).abs() < 0.005,
            "{}",
            radio(-4.0).coverage_radius()
        );
        // Above -2.98 dB nothing is ever covered.
        assert_eq!(radio(-2.0).coverage_radius(), 0.0);
    }

    #[test]
    fn rate_is_thresholded_at_the_coverage_radius() {
        let r = radio(-5.0);
        let edge = r.coverage_radius();
        assert!(r.rate((edge - 1e-6).powi(2)) > 0.0);
        assert_eq!(r.rate((edge + 1e-6).powi(2)), 0.0);
        // log2(1 + 0.50357) = 0.58839 data units per second right below the UAV.
        assert!((r.rate(0.0) - 0.588_39).abs() < 1e-5, "{}", r.rate(0.0));
    }

    #[test]
    fn path_loss_gain_and_power_agree() {
        let r = radio(-5.0);
        let d2: f64 = 30.0 * 30.0;
        let expected = r.tx_power_w * r.antenna_gain(d2) / r.path_loss(d2);
        assert!((r.received_power(d2) - expected).abs() < 1e-18);
        assert!((r.path_loss(d2) - 3400.0).abs() < 1e-9);
        assert!((r.antenna_gain(d2) - 50.0 / 3400f64.sqrt()).abs() < 1e-12);
        // The general-α formula agrees with the α = 2 fast path.
        let general = Radio {
            alpha: 2.000_000_001,
            ..r.clone()
        };
        assert!((general.received_power(d2) / r.received_power(d2) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn scheduling_picks_the_strongest_active_node() {
        let r = radio(-5.0);
        let nodes = [
            Vec2::new(10.0, 0.0),
            Vec2::new(3.0, 0.0),
            Vec2::new(5.0, 0.0),
        ];
        assert_eq!(r.schedule(Vec2::ZERO, &nodes, &[1.0, 1.0, 1.0]), Some(1));
        assert_eq!(r.schedule(Vec2::ZERO, &nodes, &[1.0, 0.0, 1.0]), Some(2));
        assert_eq!(r.schedule(Vec2::ZERO, &nodes, &[0.0, 0.0, 0.0]), None);
    }

    #[test]
    fn link_indicator_forms_differ() {
        let r = radio(-5.0);
        let p = r.received_power(0.0);
        let powers = [p, p, p];
        assert!(r.link_indicator(&powers, 0));
        // Under SINR two equally strong nodes push the ratio to 5.04e-7 / 2.008e-6 = -6.0 dB.
        let sinr = Radio {
            indicator: LinkIndicator::Sinr,
            ..r
        };
        assert!(!sinr.link_indicator(&powers, 0));
        // Alone, the SINR is the SNR (-2.98 dB).
        assert!(sinr.link_indicator(&[p, 0.0, 0.0], 0));
    }

    #[test]
    fn collection_integrates_and_moves_to_the_next_node() {
        let r = radio(-5.0);
        let nodes = [Vec2::ZERO, Vec2::new(1.0, 0.0)];
        let mut remaining = [0.1, 5.0];
        let mut got = [0.0; 2];
        // Hovering above node 0 for 1 s: 0.0588 per sub-step, so node 0 is emptied in the
        // second sub-step, then node 1 is served.
        let total = r.collect(|_| Vec2::ZERO, 1.0, &nodes, &mut remaining, &mut got);
        assert_eq!(remaining[0], 0.0);
        assert!((got[0] - 0.1).abs() < 1e-12);
        let rate1 = r.rate(1.0);
        let rate0 = r.rate(0.0);
        // Node 0 takes 0.0589 in sub-step 1 and the last 0.0411 in sub-step 2; node 1 gets
        // the remaining 8 sub-steps.
        assert!((got[1] - rate1 * 0.8).abs() < 1e-12, "{got:?} {rate0}");
        assert!((total - got[0] - got[1]).abs() < 1e-15);
        // Out of coverage nothing is collected.
        let mut rem = [1.0];
        let total = r.collect(
            |_| Vec2::new(40.0, 0.0),
            1.0,
            &[Vec2::ZERO],
            &mut rem,
            &mut [0.0],
        );
        assert_eq!(total, 0.0);
        assert_eq!(rem[0], 1.0);
    }

    #[test]
    fn a_node_sends_to_one_member_and_a_member_hears_one_node() {
        let r = radio(-5.0);
        // Members 0 and 1 above node 0 (member 1 a little nearer), member 2 between nodes 0
        // and 1 but nearer node 1; member 3 landed.
        let nodes = [Vec2::ZERO, Vec2::new(20.0, 0.0)];
        let at = [
            Some(Vec2::new(2.0, 0.0)),
            Some(Vec2::new(1.0, 0.0)),
            Some(Vec2::new(12.0, 0.0)),
            None,
        ];
        let mut remaining = [10.0, 10.0];
        let mut got = [0.0; 8];
        let mut totals = [0.0; 4];
        r.collect_team(
            4,
            |u, _| at[u],
            1.0,
            &nodes,
            &mut remaining,
            &mut got,
            &mut totals,
        );
        // Node 0 → member 1 (the strongest pair), node 1 → member 2 (stronger than member 0's
        // pair with it); member 0 hears nothing: both nodes are taken.
        assert_eq!(got[0..2], [0.0, 0.0], "member 0");
        assert!(
            (got[2] - r.rate(1.0)).abs() < 1e-12,
            "member 1 from node 0: {got:?}"
        );
        assert_eq!(got[3], 0.0);
        assert_eq!(got[4], 0.0);
        assert!(
            (got[5] - r.rate(64.0)).abs() < 1e-12,
            "member 2 from node 1: {got:?}"
        );
        assert_eq!(got[6..8], [0.0, 0.0], "the landed member");
        assert_eq!(totals[0], 0.0);
        assert!(
            (totals[1] + totals[2] + totals[3] - (20.0 - remaining[0] - remaining[1])).abs()
                < 1e-12
        );
        // A tie goes to the lower member.
        let at = [Some(Vec2::new(3.0, 0.0)), Some(Vec2::new(-3.0, 0.0))];
        let (mut rem, mut got, mut totals) = ([10.0], [0.0; 2], [0.0; 2]);
        r.collect_team(
            2,
            |u, _| at[u],
            1.0,
            &[Vec2::ZERO],
            &mut rem,
            &mut got,
            &mut totals,
        );
        assert!(got[0] > 0.0 && got[1] == 0.0, "{got:?}");
        // Member 0 empties node 0 in the first sub-step while member 1 hears node 1; after that
        // node 1 stays member 1's (the stronger pair) and member 0 hears nothing.
        let nodes = [Vec2::ZERO, Vec2::new(5.0, 0.0)];
        let at = [Some(Vec2::ZERO), Some(Vec2::new(1.0, 0.0))];
        let (mut rem, mut got, mut totals) = ([0.03, 10.0], [0.0; 4], [0.0; 2]);
        r.collect_team(
            2,
            |u, _| at[u],
            1.0,
            &nodes,
            &mut rem,
            &mut got,
            &mut totals,
        );
        assert_eq!(rem[0], 0.0);
        assert!((got[0] - 0.03).abs() < 1e-12 && got[1] == 0.0, "{got:?}");
        assert!((got[3] - r.rate(16.0) * 1.0).abs() < 1e-9, "{got:?}");
    }

    proptest::proptest! {
        /// One member is the paper's TDMA rule: `collect_team(1, ..)` is `collect`, bit for bit.
        #[test]
        fn one_member_collects_what_the_single_uav_does(
            a in (0.0..100.0f64, 0.0..100.0f64),
            b in (0.0..100.0f64, 0.0..100.0f64),
            nodes in proptest::collection::vec(((0.0..100.0f64, 0.0..100.0f64), 0.0..3.0f64), 0..12),
            threshold in -6.0..-3.0f64,
        ) {
            let r = radio(threshold);
            let (a, b) = (Vec2::new(a.0, a.1), Vec2::new(b.0, b.1));
            let positions: Vec<Vec2> = nodes.iter().map(|(p, _)| Vec2::new(p.0, p.1)).collect();
            let mut rem1: Vec<f64> = nodes.iter().map(|(_, d)| *d).collect();
            let mut rem2 = rem1.clone();
            let mut got1 = vec![0.0; nodes.len()];
            let mut got2 = vec![0.0; nodes.len()];
            let path = |s: f64| a + (b - a) * s;
            let total = r.collect(path, 1.0, &positions, &mut rem1, &mut got1);
            let mut totals = [0.0];
            r.collect_team(1, |_, s| Some(path(s)), 1.0, &positions, &mut rem2, &mut got2, &mut totals);
            proptest::prop_assert_eq!(rem1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), rem2.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            proptest::prop_assert_eq!(got1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), got2.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            proptest::prop_assert_eq!(total.to_bits(), totals[0].to_bits());
        }
    }
}
