//! The figures `sweep gather` prints: means over runs and paired differences with a Student t
//! interval (the run-to-run spread, which each run's own many-mission interval does not show).

/// Student's t quantile 0.975 for 1..=30 degrees of freedom.
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// Student's t quantile 0.975 for `df` degrees of freedom (1.96 beyond 30's table, within 2 %).
pub fn t975(df: usize) -> f64 {
    match df {
        0 => f64::NAN,
        1..=30 => T975[df - 1],
        _ => 1.96 + 2.4 / df as f64,
    }
}

/// The mean of `xs` (NaN for none).
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        f64::NAN
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

/// The mean of paired differences and its 95 % interval (mean ± t · s / √n; no interval for
/// fewer than two pairs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairedDiff {
    /// How many pairs.
    pub n: usize,
    /// The mean difference.
    pub mean: f64,
    /// The interval's ends (NaN for n < 2).
    pub lo: f64,
    /// See `lo`.
    pub hi: f64,
}

/// The paired difference of `diffs` (a − b for each pair).
pub fn paired(diffs: &[f64]) -> PairedDiff {
    let n = diffs.len();
    let m = mean(diffs);
    if n < 2 {
        return PairedDiff {
            n,
            mean: m,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let var = diffs.iter().map(|d| (d - m) * (d - m)).sum::<f64>() / (n - 1) as f64;
    let half = t975(n - 1) * (var / n as f64).sqrt();
    PairedDiff {
        n,
        mean: m,
        lo: m - half,
        hi: m + half,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_paired_interval_matches_the_hand_computation() {
        // Differences 1, 2, 3: mean 2, s = 1, n = 3, t(2) = 4.303: 2 ± 4.303 / √3 = 2 ± 2.4843.
        let d = paired(&[1.0, 2.0, 3.0]);
        assert_eq!(d.n, 3);
        assert!((d.mean - 2.0).abs() < 1e-12);
        assert!((d.lo - (2.0 - 2.484_34)).abs() < 1e-4, "{d:?}");
        assert!((d.hi - (2.0 + 2.484_34)).abs() < 1e-4, "{d:?}");
        // One pair: a mean, no interval.
        let one = paired(&[0.5]);
        assert_eq!(one.mean, 0.5);
        assert!(one.lo.is_nan() && one.hi.is_nan());
        assert!(mean(&[]).is_nan());
        assert_eq!(t975(1), 12.706);
        assert!((t975(100) - 1.984).abs() < 0.01);
    }
}
