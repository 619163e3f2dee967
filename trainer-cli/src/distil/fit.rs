//! The student's fit on the data: standardisation, target scaling, and the regression passes
//! in shuffled minibatches on one thread.

use rand::RngExt;
use uav_core::qnet::Standardizer;
use uav_core::rng::WorldRng;

use crate::train::learner::Learner;
use crate::train::stats::from_sums;

use super::{Data, DistilConfig};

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

/// `cfg.epochs` passes over the standardised observations of `data` and their targets in
/// shuffled minibatches (each refused row [`DistilConfig::refused_weight`] times a pass), the
/// ranking loss weighted by `ranking`; returns the mean loss of the last pass.
pub(super) fn fit(
    learner: &mut Learner,
    data: &Data,
    inputs: usize,
    n_actions: usize,
    ranking: f32,
    cfg: &DistilConfig,
    rng: &mut WorldRng,
) -> f64 {
    let (xs, q) = (&data.obs, &data.q);
    let mut order = pass_order(&data.refused, cfg.refused_weight);
    let rows = order.len();
    let (mut bx, mut by) = (Vec::new(), Vec::new());
    let mut loss = f64::NAN;
    for _ in 0..cfg.epochs {
        // Fisher-Yates with the run's generator.
        for i in (1..rows).rev() {
            let j = rng.random_range(0..=i);
            order.swap(i, j);
        }
        let (mut sum, mut steps) = (0.0f64, 0u64);
        for chunk in order.chunks_exact(cfg.batch) {
            bx.clear();
            by.clear();
            for &r in chunk {
                bx.extend_from_slice(&xs[r * inputs..(r + 1) * inputs]);
                by.extend_from_slice(&q[r * n_actions..(r + 1) * n_actions]);
            }
            sum += f64::from(learner.step_regress(&bx, &by, ranking));
            steps += 1;
        }
        loss = sum / steps.max(1) as f64;
    }
    loss
}

/// The rows of one pass before shuffling: every row once, a refused one `weight` times.
pub(super) fn pass_order(refused: &[bool], weight: u32) -> Vec<usize> {
    let mut order: Vec<usize> = (0..refused.len()).collect();
    for _ in 1..weight {
        order.extend((0..refused.len()).filter(|&r| refused[r]));
    }
    order
}
