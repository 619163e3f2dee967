//! The actor's state between episodes, as a checkpoint saves it (`trainer-cli` writes it as
//! `actor.json`): the networks it holds, the updates in flight, the minibatch generator's
//! position and the run's counters.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use uav_core::qnet::{LayerFile, QNet};
use uav_core::rng::{SeedableRng, WorldRng};

/// A network the actor holds, with the update that produced it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Version {
    /// Gradient steps behind it (0: the initial network).
    pub version: u64,
    /// The loss of that step (none for the initial network).
    pub loss: Option<f32>,
    /// The folded network.
    pub layers: Vec<LayerFile>,
}

impl Version {
    /// Encodes a network.
    pub fn new(version: u64, loss: f32, net: &QNet) -> Self {
        Self {
            version,
            loss: loss.is_finite().then_some(loss),
            layers: net.to_layer_files(),
        }
    }

    /// Decodes the network.
    pub fn net(&self) -> Result<QNet> {
        QNet::from_layer_files(&self.layers)
            .map_err(|e| anyhow::anyhow!("checkpointed network {}: {e}", self.version))
    }
}

/// A generator's exact position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RngState {
    seed: String,
    stream: u64,
    word_pos: String,
}

impl RngState {
    /// Captures `rng`.
    pub fn of(rng: &WorldRng) -> Self {
        let seed = rng.get_seed().iter().map(|b| format!("{b:02x}")).collect();
        Self {
            seed,
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    /// Restores the generator.
    pub fn restore(&self) -> Result<WorldRng> {
        anyhow::ensure!(
            self.seed.len() == 64,
            "bad generator seed in the checkpoint"
        );
        let mut seed = [0u8; 32];
        for (i, b) in seed.iter_mut().enumerate() {
            *b = u8::from_str_radix(&self.seed[2 * i..2 * i + 2], 16)
                .context("bad generator seed in the checkpoint")?;
        }
        let mut rng = WorldRng::from_seed(seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(
            self.word_pos
                .parse::<u128>()
                .context("bad generator position in the checkpoint")?,
        );
        Ok(rng)
    }
}

/// The actor's side of a checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ActorState {
    /// The first episode not yet flown.
    pub next_episode: u64,
    /// Gradient steps requested so far.
    pub requests_sent: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Wall time spent so far.
    pub elapsed_s: f64,
    /// The minibatch generator.
    pub sample_rng: RngState,
    /// The network the actor acts with.
    pub current: Version,
    /// The target network.
    pub target: Version,
    /// Networks already published by the learner but not yet used by the actor.
    pub inbox: Vec<Version>,
    /// Best validation so far: (SR, DR, −mission time), if any.
    pub best_eval: Option<(f64, f64, f64)>,
    /// Successes of the last 100 episodes (for the progress display).
    pub recent_success: Vec<bool>,
}
