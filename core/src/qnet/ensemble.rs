//! Several trained networks of one observation layout and action set as one policy file:
//! their Q values averaged. Beyond the paper.
//!
//! The ensemble is itself a plain multilayer perceptron, so every front end loads and flies
//! it like any other policy file: each member's standardisation is folded into its first
//! layer (computed in f64: `W'ᵢⱼ = Wᵢⱼ / σᵢ`, `b'ⱼ = bⱼ − Σᵢ Wᵢⱼ μᵢ / σᵢ`), the first layers
//! are stacked side by side over the shared raw observation, the hidden layers are placed on
//! the block diagonal (each member's units see only its own), and the output layer sums the
//! members' Q values times `1 / K`. The file's standardiser is the identity (μ 0, σ 1), which
//! leaves every input's bits as they are.
//!
//! The ensemble's Q values equal the mean of its members' up to f32 rounding (tested), not
//! bit for bit: it is a policy of its own, evaluated as such.

use super::{Dense, LayerFile, PolicyError, PolicyFile, Standardizer};

/// The mean of `members`' Q values as one policy file named `name`. The members must share
/// the algorithm, the environment config (observation layout, action set), the trained
/// zones and the number of layers; the first member gives the setting and the seed, and
/// `meta` records every member (`member.K`) and the training facts all of them share
/// (`demonstrations`, `shield_mask`); the caller adds its own provenance (`command`,
/// `commit`).
///
/// # Errors
/// A [`PolicyError::Shape`] naming the member and the field that differs, or no members; any
/// error of a member's own validation.
pub fn ensemble(name: &str, members: &[PolicyFile]) -> Result<PolicyFile, PolicyError> {
    let shape = |field: String, message: String| PolicyError::Shape { field, message };
    let Some(first) = members.first() else {
        return Err(shape(
            "members".into(),
            "an ensemble needs at least one member".into(),
        ));
    };
    let mut nets = Vec::with_capacity(members.len());
    for (k, m) in members.iter().enumerate() {
        let net = m
            .network()
            .map_err(|e| shape(format!("members[{k}]"), e.to_string()))?;
        if k > 0 {
            let differs = |field: &str| {
                shape(
                    format!("members[{k}].{field}"),
                    format!("differs from members[0]'s (`{}`)", first.name),
                )
            };
            if m.algo != first.algo {
                return Err(differs("algo"));
            }
            if m.env != first.env {
                return Err(differs("env"));
            }
            if m.trained_zones != first.trained_zones {
                return Err(differs("trained_zones"));
            }
            if m.layers.len() != first.layers.len() {
                return Err(differs("layers (their number)"));
            }
        }
        nets.push((net, &m.standardizer));
    }

    let depth = first.layers.len();
    let inputs = first.layers[0].inputs;
    let outputs = nets[0].0.outputs();
    let scale = 1.0 / members.len() as f64;
    let mut layers: Vec<Dense> = Vec::with_capacity(depth);
    for l in 0..depth {
        let last = l + 1 == depth;
        let width_in: usize = if l == 0 {
            inputs
        } else {
            nets.iter().map(|(n, _)| n.layers()[l].inputs).sum()
        };
        let width_out: usize = if last {
            outputs
        } else {
            nets.iter().map(|(n, _)| n.layers()[l].outputs).sum()
        };
        let mut weights = vec![0.0f32; width_in * width_out];
        let mut bias = vec![0.0f64; width_out];
        let (mut row0, mut col0) = (0usize, 0usize);
        for (net, st) in &nets {
            let d = &net.layers()[l];
            let col = if last { 0 } else { col0 };
            for j in 0..d.outputs {
                let mut b = f64::from(d.bias[j]);
                if l == 0 {
                    for i in 0..d.inputs {
                        let w = f64::from(d.weights[i * d.outputs + j]);
                        b -= w * f64::from(st.mean[i]) / f64::from(st.std[i]);
                    }
                }
                bias[col + j] += if last { b * scale } else { b };
            }
            for i in 0..d.inputs {
                let row = if l == 0 { i } else { row0 + i };
                for j in 0..d.outputs {
                    let mut w = f64::from(d.weights[i * d.outputs + j]);
                    if l == 0 {
                        w /= f64::from(st.std[i]);
                    }
                    if last {
                        w *= scale;
                    }
                    weights[row * width_out + col + j] = w as f32;
                }
            }
            row0 += d.inputs;
            col0 += d.outputs;
        }
        layers.push(Dense {
            inputs: width_in,
            outputs: width_out,
            weights,
            bias: bias.into_iter().map(|b| b as f32).collect(),
        });
    }

    let mut meta = std::collections::BTreeMap::new();
    meta.insert(
        "ensemble".to_string(),
        format!(
            "the mean Q of {} networks (each one's standardisation folded into its first layer)",
            members.len()
        ),
    );
    // The training facts every member shares (whether they learned from the planner's
    // demonstrations, behind the shield's mask) hold for the ensemble too.
    for key in ["demonstrations", "shield_mask"] {
        if let Some(v) = first.meta.get(key)
            && members.iter().all(|m| m.meta.get(key) == Some(v))
        {
            meta.insert(key.to_string(), v.clone());
        }
    }
    for (k, m) in members.iter().enumerate() {
        let mut what = format!("{} (seed {})", m.name, m.seed);
        for key in ["commit", "episodes", "selected"] {
            if let Some(v) = m.meta.get(key) {
                what.push_str(&format!("; {key}: {v}"));
            }
        }
        meta.insert(format!("member.{k}"), what);
    }
    let file = PolicyFile {
        format: first.format.clone(),
        version: first.version,
        name: name.to_string(),
        algo: first.algo,
        setting: first.setting,
        seed: first.seed,
        env: first.env.clone(),
        trained_zones: first.trained_zones.clone(),
        actions: first.actions.clone(),
        standardizer: Standardizer {
            mean: vec![0.0; inputs],
            std: vec![1.0; inputs],
        },
        layers: layers.iter().map(LayerFile::from_dense).collect(),
        meta,
    };
    file.network()?;
    Ok(file)
}

#[cfg(test)]
mod tests;
