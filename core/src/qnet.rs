//! The D3QN network's inference and the policy file.
//!
//! Training (in `trainer-cli`, with burn) ends by exporting a [`PolicyFile`]: the network with
//! BatchNorm folded into the linear layers and the dueling heads folded into one output layer
//! (Q = V + A − mean A is linear in the last hidden layer), so inference is three dense layers
//! with ReLU: 59 → 256 → 256 → |A|. The file also carries μ and σ of the observation, the
//! environment config (observation layout, action set), the algorithm, the seed and a format
//! version. [`QNet::forward`] is a plain f32 forward pass whose sums run in a fixed order, so
//! it gives the same bits natively and in wasm32.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::actions::ActionIndex;
use crate::config::EnvConfig;
use crate::observation::{Observer, SensingNoise};
use crate::rng::{SeedableRng, WorldRng};
use crate::world::World;

mod ensemble;
mod file;
mod packed;

#[cfg(test)]
use file::encode_f32;
pub use file::{LayerFile, MAX_FILE_BYTES, PolicyError, PolicyFile, Standardizer};
use file::{check_finite, decode_f32};

pub use ensemble::ensemble;

pub use packed::BatchScratch;
use packed::Packed;

/// The policy file's `format` field.
pub const FORMAT: &str = "skyharvest-policy";
/// The policy file's current version.
pub const FORMAT_VERSION: u32 = 1;

/// The paper's four learning algorithms: two switches, double-DQN targets and dueling heads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    /// DQN: max over the target network, one Q head.
    Dqn,
    /// Double DQN: online argmax, target evaluation.
    Ddqn,
    /// Dueling DQN: dueling heads, DQN targets.
    Dueling,
    /// Dueling double DQN (the paper's choice).
    D3qn,
}

impl Algo {
    /// All four in the paper's table order.
    pub const ALL: [Algo; 4] = [Algo::D3qn, Algo::Dueling, Algo::Ddqn, Algo::Dqn];

    /// Whether targets use the double-DQN rule.
    pub fn double(self) -> bool {
        matches!(self, Algo::Ddqn | Algo::D3qn)
    }

    /// Whether the network has dueling heads.
    pub fn dueling(self) -> bool {
        matches!(self, Algo::Dueling | Algo::D3qn)
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Algo::Dqn => "dqn",
            Algo::Ddqn => "ddqn",
            Algo::Dueling => "dueling",
            Algo::D3qn => "d3qn",
        }
    }
}

impl std::fmt::Display for Algo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A dense layer with weights stored input-major (`weights[i * outputs + o]`), so that the
/// forward pass accumulates each output over the inputs in order (deterministic) while the
/// inner loop over outputs vectorises.
#[derive(Clone, Debug, PartialEq)]
pub struct Dense {
    /// Inputs.
    pub inputs: usize,
    /// Outputs.
    pub outputs: usize,
    /// `inputs × outputs` weights, input-major.
    pub weights: Vec<f32>,
    /// `outputs` biases.
    pub bias: Vec<f32>,
}

impl Dense {
    /// `out = bias + xᵀ W`.
    pub fn forward(&self, x: &[f32], out: &mut [f32]) {
        out.copy_from_slice(&self.bias);
        for (i, &xi) in x.iter().enumerate() {
            // ReLU outputs are often exactly zero: skip them.
            if xi == 0.0 {
                continue;
            }
            let row = &self.weights[i * self.outputs..(i + 1) * self.outputs];
            for (o, &w) in out.iter_mut().zip(row) {
                *o += w * xi;
            }
        }
    }
}

/// A multilayer perceptron with ReLU between layers and none after the last. The weights
/// are shared, never changed: a clone (a policy for one more episode) copies no weights.
#[derive(Clone, Debug, PartialEq)]
pub struct QNet {
    layers: Arc<[Dense]>,
    packed: Arc<[Packed]>,
}

/// Scratch buffers of a forward pass.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    a: Vec<f32>,
    b: Vec<f32>,
    nonzero: Vec<u32>,
}

impl QNet {
    /// A network from its layers (checked by [`PolicyFile::validate`]).
    pub fn new(layers: Vec<Dense>) -> Self {
        let packed = layers.iter().map(Packed::of).collect();
        Self {
            layers: layers.into(),
            packed,
        }
    }

    /// The layers.
    pub fn layers(&self) -> &[Dense] {
        &self.layers
    }

    /// Inputs of the first layer.
    pub fn inputs(&self) -> usize {
        self.layers.first().map_or(0, |l| l.inputs)
    }

    /// Outputs of the last layer (the number of actions).
    pub fn outputs(&self) -> usize {
        self.layers.last().map_or(0, |l| l.outputs)
    }

    /// Decodes layers from their file form, checking that they chain and hold finite values.
    pub fn from_layer_files(files: &[LayerFile]) -> Result<Self, PolicyError> {
        let shape = |field: String, message: String| PolicyError::Shape { field, message };
        if files.is_empty() {
            return Err(shape("layers".into(), "no layers".into()));
        }
        let mut layers = Vec::with_capacity(files.len());
        for (k, l) in files.iter().enumerate() {
            if let Some(prev) = layers.last().map(|d: &Dense| d.outputs)
                && l.inputs != prev
            {
                return Err(shape(
                    format!("layers[{k}].inputs"),
                    format!("is {}, expected {prev}", l.inputs),
                ));
            }
            if l.outputs == 0 || l.inputs == 0 || l.outputs > 1 << 16 || l.inputs > 1 << 16 {
                return Err(shape(
                    format!("layers[{k}]"),
                    format!("unreasonable size {} × {}", l.inputs, l.outputs),
                ));
            }
            let weights = decode_f32(&format!("layers[{k}].weights"), &l.weights)?;
            let bias = decode_f32(&format!("layers[{k}].bias"), &l.bias)?;
            if weights.len() != l.inputs * l.outputs {
                return Err(shape(
                    format!("layers[{k}].weights"),
                    format!(
                        "has {} values, expected {} × {}",
                        weights.len(),
                        l.inputs,
                        l.outputs
                    ),
                ));
            }
            if bias.len() != l.outputs {
                return Err(shape(
                    format!("layers[{k}].bias"),
                    format!("has {} values, expected {}", bias.len(), l.outputs),
                ));
            }
            check_finite(format!("layers[{k}].weights"), &weights)?;
            check_finite(format!("layers[{k}].bias"), &bias)?;
            layers.push(Dense {
                inputs: l.inputs,
                outputs: l.outputs,
                weights,
                bias,
            });
        }
        Ok(Self::new(layers))
    }

    /// The layers in their file form.
    pub fn to_layer_files(&self) -> Vec<LayerFile> {
        self.layers.iter().map(LayerFile::from_dense).collect()
    }

    /// Q values of the (standardised) input `x` into `q`. Gives the same bits as chaining
    /// [`Dense::forward`] with ReLU between layers (tested), several times faster: the inputs
    /// that are exactly zero (ReLU's) are listed once per layer and skipped, and each block of
    /// outputs is summed in registers over contiguous weights.
    pub fn forward(&self, x: &[f32], scratch: &mut Scratch, q: &mut [f32]) {
        packed::single_forward(&self.packed, x, scratch, q);
    }

    /// Q values of several inputs at once: `xs` holds rows of [`QNet::inputs`] values, `qs`
    /// receives rows of [`QNet::outputs`]. Row by row the values of [`QNet::forward`] (tested);
    /// with AVX each layer's weights are read once per batch in chunks that stay in L1 cache,
    /// several times faster per row than one input at a time.
    ///
    /// # Panics
    /// If `xs` is not a whole number of rows or `qs` does not hold as many rows.
    pub fn forward_batch(&self, xs: &[f32], scratch: &mut BatchScratch, qs: &mut [f32]) {
        let (n, m) = (self.inputs(), self.outputs());
        assert!(
            xs.len().is_multiple_of(n) && qs.len() == xs.len() / n * m,
            "forward_batch: {} inputs and {} outputs are not rows of {n} and {m}",
            xs.len(),
            qs.len()
        );
        if !xs.is_empty() {
            packed::forward_batch(&self.packed, xs, scratch, qs);
        }
    }

    /// Whether `other` shares this network's weights (a clone of the same network).
    pub fn same_weights(&self, other: &QNet) -> bool {
        Arc::ptr_eq(&self.layers, &other.layers)
    }

    /// The same Q values layer by layer through [`Dense::forward`], ReLU between layers: the
    /// plain reference that [`QNet::forward`] reproduces bit for bit (tested), and what the
    /// `decision/forward_chained` benchmark times against it.
    pub fn forward_chained(&self, x: &[f32], scratch: &mut Scratch, q: &mut [f32]) {
        let Scratch { a, b, .. } = scratch;
        a.clear();
        a.extend_from_slice(x);
        let last = self.layers.len() - 1;
        for (k, layer) in self.layers.iter().enumerate() {
            if k == last {
                layer.forward(a, q);
            } else {
                b.resize(layer.outputs, 0.0);
                layer.forward(a, b);
                b.iter_mut().for_each(|v| *v = v.max(0.0));
                std::mem::swap(a, b);
            }
        }
    }
}

/// Index of the largest value (the first on ties; NaN never wins).
pub fn argmax(q: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in q.iter().enumerate() {
        if v > q[best] || q[best].is_nan() {
            best = i;
        }
    }
    best
}

/// A learned policy: observe, standardise, forward, argmax.
#[derive(Clone, Debug)]
pub struct QPolicy {
    /// The policy's name (the algorithm's), [`Policy::name`](crate::policy::Policy::name).
    pub(crate) name: String,
    net: QNet,
    standardizer: Standardizer,
    pub(crate) env: EnvConfig,
    pub(crate) observer: Observer,
    obs: Vec<f32>,
    q: Vec<f32>,
    scratch: Scratch,
    noise: SensingNoise,
    noise_rng: WorldRng,
}

impl QPolicy {
    /// The policy of a validated file.
    pub fn from_file(file: &PolicyFile) -> Result<Self, PolicyError> {
        let net = file.network()?;
        Ok(Self {
            name: file.algo.name().to_string(),
            q: vec![0.0; net.outputs()],
            net,
            standardizer: file.standardizer.clone(),
            env: file.env.clone(),
            observer: Observer::new(),
            obs: Vec::new(),
            scratch: Scratch::default(),
            noise: SensingNoise::default(),
            noise_rng: WorldRng::seed_from_u64(0),
        })
    }

    /// The environment config the policy was trained in; worlds it flies should use it (its
    /// observation layout and action set must match).
    pub fn env(&self) -> &EnvConfig {
        &self.env
    }

    /// Adds sensing noise to what the policy sees of other UAVs, drawn from a generator seeded
    /// with `seed` (paper IV-E).
    pub fn with_noise(mut self, noise: SensingNoise, seed: u64) -> Self {
        self.noise = noise;
        self.noise_rng = WorldRng::seed_from_u64(seed);
        self
    }

    /// The network.
    pub fn net(&self) -> &QNet {
        &self.net
    }

    /// The Q values of the last decision.
    pub fn q_values(&self) -> &[f32] {
        &self.q
    }

    /// The standardised observation of `world` followed by its Q values.
    pub fn evaluate(&mut self, world: &World) -> &[f32] {
        self.observe(world);
        self.net.forward(&self.obs, &mut self.scratch, &mut self.q);
        &self.q
    }

    /// The standardised observation of `world`: the first half of a decision.
    pub fn observe(&mut self, world: &World) -> &[f32] {
        let rng = if self.noise.is_active() {
            Some(&mut self.noise_rng)
        } else {
            None
        };
        self.observer
            .observe_as(world, &self.env.sensing, self.noise, rng, &mut self.obs);
        // The `flagged` layout has a flag per action of the world's action set: a world with
        // another set than the policy's (its indices would not match anyway) must not change
        // the network's input size.
        self.obs.resize(self.standardizer.mean.len(), 0.0);
        self.standardizer.apply(&mut self.obs);
        &self.obs
    }

    /// The action for the Q values `q` of this policy's latest observation, computed
    /// elsewhere (a batched forward pass): keeps `q` as [`QPolicy::q_values`] and returns its
    /// argmax, as [`Policy::act`](crate::policy::Policy::act) would have.
    pub fn act_on(&mut self, q: &[f32]) -> ActionIndex {
        argmax(self.keep_q(q))
    }

    /// Keeps `q`, computed elsewhere, as the Q values of the latest decision.
    pub fn keep_q(&mut self, q: &[f32]) -> &[f32] {
        self.q.copy_from_slice(q);
        &self.q
    }

    /// The Q values of a standardised observation `x`: the second half of a decision.
    pub fn q_of(&mut self, x: &[f32]) -> &[f32] {
        self.net.forward(x, &mut self.scratch, &mut self.q);
        &self.q
    }
}

#[cfg(test)]
pub(crate) mod tests;
