//! The policy file (JSON): the folded network's layers as base64 f32, μ and σ of the
//! observation, the environment it was trained in, its action set and provenance; parsing
//! checks every field, naming the one that is wrong.

use base64::Engine as _;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use super::{Algo, Dense, FORMAT, FORMAT_VERSION, QNet};
use crate::actions::{Action, ActionSet};
use crate::config::{EnvConfig, Setting};
use crate::observation::observation_len;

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

/// The longest policy file in bytes: an ensemble of a dozen networks of the paper's shape fits
/// (the shipped three-member teacher is 3.9 MB); a longer file is refused before it is parsed.
pub const MAX_FILE_BYTES: usize = 16 << 20;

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

/// Encodes f32s as base64 little-endian bytes (the layers' and the standardiser's form).
pub(super) fn encode_f32(v: &[f32]) -> String {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

pub(super) fn decode_f32(field: &str, s: &str) -> Result<Vec<f32>, PolicyError> {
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

pub(super) fn check_finite(field: String, v: &[f32]) -> Result<(), PolicyError> {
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
        if text.len() > MAX_FILE_BYTES {
            return Err(PolicyError::Parse(format!(
                "is {} bytes long, more than the {MAX_FILE_BYTES} a policy file may have",
                text.len()
            )));
        }
        let file: PolicyFile = serde_json::from_str(text)
            .map_err(|e| PolicyError::Parse(crate::clip::clip(&e.to_string())))?;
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
                message: crate::clip::clip(&format!("expected `{FORMAT}`, got `{}`", self.format)),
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
        self.env
            .check()
            .map_err(|e| shape(format!("env.{}", e.field), e.message))?;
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
