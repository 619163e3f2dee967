//! The student's data prepared for its fit: standardisation, target scaling and the rows of a
//! pass (the passes themselves, in shuffled minibatches on one thread, are the run's
//! [`super::Distillation`] fit phase).

use uav_core::qnet::Standardizer;

use crate::train::stats::from_sums;

/// μ and σ of the observations in `obs` (rows of `inputs`).
pub(super) fn standardizer_of(obs: &[f32], inputs: usize) -> Standardizer {
    let mut sum = vec![0.0f64; inputs];
    let mut sq = vec![0.0f64; inputs];
    for row in obs.chunks_exact(inputs) {
        for (k, &v) in row.iter().enumerate() {
            sum[k] += f64::from(v);
            sq[k] += f64::from(v) * f64::from(v);
        }
    }
    from_sums(&sum, &sq, (obs.len() / inputs).max(1) as u64)
}

/// Mean and spread (σ, at least 1e-3) of the values in `q`.
pub(super) fn scale_of(q: &[f32]) -> (f32, f32) {
    let n = q.len().max(1) as f64;
    let mean = q.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = q
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean as f32, (var.sqrt() as f32).max(1e-3))
}

/// Spread (root mean square, at least 1e-3) of the values centred per row of `n` actions.
pub(super) fn centred_spread(q: &[f32], n: usize) -> f32 {
    let mut sum = 0.0f64;
    for row in q.chunks_exact(n) {
        let mean = row.iter().map(|&v| f64::from(v)).sum::<f64>() / n as f64;
        sum += row
            .iter()
            .map(|&v| (f64::from(v) - mean).powi(2))
            .sum::<f64>();
    }
    ((sum / q.len().max(1) as f64).sqrt() as f32).max(1e-3)
}

/// The rows of one pass before shuffling: every row once, a refused one `weight` times.
pub(super) fn pass_order(refused: &[bool], weight: u32) -> Vec<usize> {
    let mut order: Vec<usize> = (0..refused.len()).collect();
    for _ in 1..weight {
        order.extend((0..refused.len()).filter(|&r| refused[r]));
    }
    order
}
