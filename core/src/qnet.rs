//! The D3QN network's inference and the policy file.
//!
//! Training (in `trainer-cli`, with burn) ends by exporting a [`PolicyFile`]: the network with
//! BatchNorm folded into the linear layers and the dueling heads folded into one output layer
//! (Q = V + A − mean A is linear in the last hidden layer), so inference is three dense layers
//! with ReLU: 59 → 256 → 256 → |A|. The file also carries μ and σ of the observation, the
//! environment config (observation layout, action set), the algorithm, the seed and a format
//! version. [`QNet::forward`] is a plain f32 forward pass whose sums run in a fixed order, so
//! it gives the same bits natively and in wasm32.

use base64::Engine as _;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

use crate::actions::{Action, ActionIndex, ActionSet};
use crate::config::{EnvConfig, Setting};
use crate::observation::{Observer, SensingNoise, observation_len};
use crate::policy::Policy;
use crate::rng::{SeedableRng, WorldRng};
use crate::world::World;

mod ensemble;
mod packed;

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

/// A layer in the file: shapes and base64 little-endian f32 data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerFile {
    /// Inputs.
    pub inputs: usize,
    /// Outputs.
    pub outputs: usize,
    /// `inputs × outputs` weights, input-major, base64 of little-endian f32.
    pub weights: String,
    /// `outputs` biases, base64 of little-endian f32.
    pub bias: String,
}

/// Observation standardisation: `(x − mean) / std`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Standardizer {
    /// μ per feature.
    pub mean: Vec<f32>,
    /// σ per feature (constant features have σ = 1 so they map to 0).
    pub std: Vec<f32>,
}

impl Standardizer {
    /// Standardises `x` in place.
    pub fn apply(&self, x: &mut [f32]) {
        for ((v, m), s) in x.iter_mut().zip(&self.mean).zip(&self.std) {
            *v = (*v - m) / s;
        }
    }
}

/// A trained policy on disk (JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Short name, e.g. `d3qn-s1`.
    pub name: String,
    /// The algorithm it was trained with.
    pub algo: Algo,
    /// The reward setting it was trained with.
    pub setting: Setting,
    /// The training seed.
    pub seed: u64,
    /// The environment config it was trained in (observation layout, action set, ...).
    pub env: EnvConfig,
    /// The no-fly zones of its training episodes (the paper's state cannot see zones, so a
    /// policy knows only this map). Default: SPEC.md's map.
    #[serde(default = "crate::config::default_no_fly_zones")]
    pub trained_zones: Vec<crate::geometry::Zone>,
    /// The action set, spelled out (checked against `env.motion`).
    pub actions: Vec<Action>,
    /// Observation standardisation.
    pub standardizer: Standardizer,
    /// The folded network.
    pub layers: Vec<LayerFile>,
    /// Free-form provenance: command, commit, episodes, metrics.
    #[serde(default)]
    pub meta: BTreeMap<String, String>,
}

/// Why a policy file was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolicyError {
    /// Not JSON, or not the schema.
    #[error("policy file: {0}")]
    Parse(String),
    /// Another format or version.
    #[error("policy file: {field}: {message}")]
    Version {
        /// `format` or `version`.
        field: &'static str,
        /// Why.
        message: String,
    },
    /// A shape that does not fit.
    #[error("policy file: {field}: {message}")]
    Shape {
        /// Where, e.g. `layers[1].inputs`.
        field: String,
        /// Why.
        message: String,
    },
    /// NaN or infinite values.
    #[error("policy file: {field}: holds a non-finite value at {index}")]
    NotFinite {
        /// Where.
        field: String,
        /// First bad index.
        index: usize,
    },
}

fn encode_f32(v: &[f32]) -> String {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn decode_f32(field: &str, s: &str) -> Result<Vec<f32>, PolicyError> {
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(s)
        .map_err(|e| PolicyError::Shape {
            field: field.to_string(),
            message: format!("not base64: {e}"),
        })?;
    if bytes.len() % 4 != 0 {
        return Err(PolicyError::Shape {
            field: field.to_string(),
            message: format!("{} bytes is not a whole number of f32", bytes.len()),
        });
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}

fn check_finite(field: String, v: &[f32]) -> Result<(), PolicyError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(PolicyError::NotFinite { field, index }),
        None => Ok(()),
    }
}

impl LayerFile {
    /// Encodes a dense layer.
    pub fn from_dense(d: &Dense) -> Self {
        Self {
            inputs: d.inputs,
            outputs: d.outputs,
            weights: encode_f32(&d.weights),
            bias: encode_f32(&d.bias),
        }
    }
}

impl PolicyFile {
    /// Parses and validates a policy file.
    pub fn from_json(text: &str) -> Result<Self, PolicyError> {
        let file: PolicyFile =
            serde_json::from_str(text).map_err(|e| PolicyError::Parse(e.to_string()))?;
        file.network()?;
        Ok(file)
    }

    /// Serialises to JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a policy file always serialises")
    }

    /// Checks the format, the version and every shape, and decodes the network.
    pub fn network(&self) -> Result<QNet, PolicyError> {
        if self.format != FORMAT {
            return Err(PolicyError::Version {
                field: "format",
                message: format!("expected `{FORMAT}`, got `{}`", self.format),
            });
        }
        if self.version != FORMAT_VERSION {
            return Err(PolicyError::Version {
                field: "version",
                message: format!(
                    "unsupported version {}, this build reads version {FORMAT_VERSION}",
                    self.version
                ),
            });
        }
        let shape = |field: String, message: String| PolicyError::Shape { field, message };
        let set = ActionSet::new(&self.env.motion, self.env.world.dt)
            .map_err(|e| shape("env.motion".into(), e.to_string()))?;
        if set.actions() != self.actions.as_slice() {
            return Err(shape(
                "actions".into(),
                format!(
                    "{} actions do not match the {} of env.motion",
                    self.actions.len(),
                    set.len()
                ),
            ));
        }
        let obs_len = observation_len(&self.env);
        for (name, v) in [
            ("standardizer.mean", &self.standardizer.mean),
            ("standardizer.std", &self.standardizer.std),
        ] {
            if v.len() != obs_len {
                return Err(shape(
                    name.into(),
                    format!("has {} values, the observation has {obs_len}", v.len()),
                ));
            }
            check_finite(name.into(), v)?;
        }
        if let Some(i) = self.standardizer.std.iter().position(|&s| s <= 0.0) {
            return Err(shape(
                "standardizer.std".into(),
                format!("value {i} is not positive"),
            ));
        }
        if let Some(first) = self.layers.first()
            && first.inputs != obs_len
        {
            return Err(shape(
                "layers[0].inputs".into(),
                format!("is {}, expected {obs_len}", first.inputs),
            ));
        }
        let net = QNet::from_layer_files(&self.layers)?;
        if net.outputs() != set.len() {
            return Err(shape(
                format!("layers[{}].outputs", self.layers.len() - 1),
                format!("is {}, the action set has {}", net.outputs(), set.len()),
            ));
        }
        Ok(net)
    }
}

/// A learned policy: observe, standardise, forward, argmax.
#[derive(Clone, Debug)]
pub struct QPolicy {
    name: String,
    net: QNet,
    standardizer: Standardizer,
    env: EnvConfig,
    observer: Observer,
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
    /// argmax, as [`Policy::act`] would have.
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

impl Policy for QPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn act(&mut self, world: &World) -> ActionIndex {
        argmax(self.evaluate(world))
    }

    fn q_decision(&mut self) -> Option<&mut QPolicy> {
        Some(self)
    }

    fn act_on_q(&mut self, _world: &World, q: &[f32]) -> ActionIndex {
        self.act_on(q)
    }

    fn explain(&self, world: &World) -> Option<crate::policy::Explanation> {
        let scores = self.clone().evaluate(world).to_vec();
        Some(crate::policy::Explanation {
            chosen: argmax(&scores),
            scores,
            ..Default::default()
        })
    }
}

#[cfg(test)]
pub(crate) mod tests;
