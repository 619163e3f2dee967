//! μ and σ of the state from random generations (Algorithm 1, line 5), cached per config.

use std::path::Path;

use anyhow::{Context, Result};
use rayon::prelude::*;
use uav_core::config::{EnvConfig, GeneratorConfig};
use uav_core::observation::{Observer, observation_len};
use uav_core::qnet::Standardizer;
use uav_core::rng::stream;
use uav_core::scenario::{generate, sample_where};
use uav_core::world::World;

/// Features whose σ is below this are constant by construction (p̃_gy, a_g, r, v_max, ...):
/// their σ is set to 1 so they standardise to 0.
const MIN_STD: f64 = 1e-6;

/// Samples a chunk holds: [`compute`] sums them chunk by chunk ([`chunk_sums`]) and combines
/// the sums in chunk order ([`combine`]), so the result does not depend on how the chunks are
/// shared out (over threads natively, over a worker's pieces in the browser).
pub const CHUNK: u64 = 10_000;

/// One chunk's sums: per feature the sum and the sum of squares, and the samples counted.
#[derive(Clone, Debug, PartialEq)]
pub struct Sums {
    /// Σ x per feature.
    pub sum: Vec<f64>,
    /// Σ x² per feature.
    pub sq: Vec<f64>,
    /// Samples counted.
    pub count: u64,
}

/// The chunks of `samples` samples.
pub fn chunks(samples: u64) -> u64 {
    samples.div_ceil(CHUNK)
}

/// Computes μ and σ over `samples` random generations: a generated scenario with the typical
/// UAV placed uniformly in the free area and the flight state randomised
/// ([`World::randomize_for_statistics`]). Deterministic for a given seed, whatever the thread
/// count (chunk sums are combined in order).
pub fn compute(
    env: &EnvConfig,
    generator: &GeneratorConfig,
    samples: u64,
    seed: u64,
) -> Result<Standardizer> {
    let sums: Vec<Result<Sums>> = (0..chunks(samples))
        .into_par_iter()
        .map(|c| chunk_sums(env, generator, samples, seed, c))
        .collect();
    combine(
        observation_len(env),
        sums.into_iter().collect::<Result<Vec<_>>>()?,
    )
}

/// The sums of chunk `c` (samples `c * CHUNK ..`, at most `samples` in all).
pub fn chunk_sums(
    env: &EnvConfig,
    generator: &GeneratorConfig,
    samples: u64,
    seed: u64,
    c: u64,
) -> Result<Sums> {
    let n = observation_len(env);
    let mut sum = vec![0.0f64; n];
    let mut sq = vec![0.0f64; n];
    let mut obs = Observer::new();
    let mut out = Vec::with_capacity(n);
    let mut count = 0;
    for i in (c * CHUNK)..((c + 1) * CHUNK).min(samples) {
        let mut rng = stream(seed, i);
        let mut s = generate(generator, &mut rng).context("generating a sample")?;
        let zones = &s.no_fly_zones;
        s.uav.start = sample_where(&mut rng, &s.area, "a sample position", |p| {
            !zones.iter().any(|z| z.contains(p))
        })?;
        // Keep the destination where the generator put it, unless the UAV landed on it.
        if (s.uav.start - s.uav.destination).length() < 1e-9 {
            continue;
        }
        let mut w = World::new(env, &s).context("a sample world")?;
        w.randomize_for_statistics(&mut rng);
        obs.observe(&w, &mut out);
        for (k, &x) in out.iter().enumerate() {
            let x = x as f64;
            sum[k] += x;
            sq[k] += x * x;
        }
        count += 1;
    }
    Ok(Sums { sum, sq, count })
}

/// μ and σ of `n` features from the chunks' sums, added in their order.
pub fn combine(n: usize, sums: impl IntoIterator<Item = Sums>) -> Result<Standardizer> {
    let mut sum = vec![0.0f64; n];
    let mut sq = vec![0.0f64; n];
    let mut count = 0u64;
    for s in sums {
        for k in 0..n {
            sum[k] += s.sum[k];
            sq[k] += s.sq[k];
        }
        count += s.count;
    }
    anyhow::ensure!(count > 1, "too few samples for the statistics");
    Ok(from_sums(&sum, &sq, count))
}

/// μ and σ per feature from the sums `sum` and sums of squares `sq` of `count` samples;
/// features whose σ is below [`MIN_STD`] get σ = 1.
pub fn from_sums(sum: &[f64], sq: &[f64], count: u64) -> Standardizer {
    let mean: Vec<f64> = sum.iter().map(|s| s / count as f64).collect();
    let std: Vec<f64> = sq
        .iter()
        .zip(&mean)
        .map(|(q, m)| (q / count as f64 - m * m).max(0.0).sqrt())
        .collect();
    Standardizer {
        mean: mean.iter().map(|&m| m as f32).collect(),
        std: std
            .iter()
            .map(|&s| if s < MIN_STD { 1.0 } else { s as f32 })
            .collect(),
    }
}

/// [`compute`], cached as JSON under `cache_dir` by a digest of everything it depends on.
pub fn cached(
    env: &EnvConfig,
    generator: &GeneratorConfig,
    samples: u64,
    seed: u64,
    cache_dir: &Path,
) -> Result<Standardizer> {
    let key = serde_json::json!({"sensing": env.sensing, "radio": env.radio, "motion": env.motion, "generator": generator, "samples": samples, "seed": seed, "v": 1});
    let mut d = uav_core::digest::Digest::default();
    d.bytes(key.to_string().as_bytes());
    let path = cache_dir.join(format!("stats-{}.json", d.hex()));
    if let Ok(text) = std::fs::read_to_string(&path)
        && let Ok(s) = serde_json::from_str::<Standardizer>(&text)
        && s.mean.len() == observation_len(env)
    {
        return Ok(s);
    }
    let s = compute(env, generator, samples, seed)?;
    std::fs::create_dir_all(cache_dir)
        .with_context(|| format!("cannot create {}", cache_dir.display()))?;
    std::fs::write(&path, serde_json::to_string(&s)?)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_are_sane_and_deterministic() {
        let env = EnvConfig::default();
        let g = GeneratorConfig::default();
        let s = compute(&env, &g, 4000, 1).unwrap();
        assert_eq!(s.mean.len(), 59);
        assert_eq!(s, compute(&env, &g, 4000, 1).unwrap());
        // Constant features (p̃_gy = 0, a_g = 0, r = 1, v_max = 5) get σ = 1.
        for k in [3, 5, 6, 7] {
            assert_eq!(s.std[k], 1.0, "feature {k}");
        }
        assert_eq!(s.mean[6], 1.0);
        assert_eq!(s.mean[7], 5.0);
        // Time left is uniform on (0, 100]: mean ≈ 50, σ ≈ 28.9.
        assert!((s.mean[58] - 50.0).abs() < 2.0, "{}", s.mean[58]);
        assert!((s.std[58] - 28.87).abs() < 1.5, "{}", s.std[58]);
        // Distance to the destination spreads over tens of units.
        assert!(s.std[4] > 10.0);
    }
}
