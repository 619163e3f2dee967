//! `trainer-cli train`: the D3QN path-planning algorithm (paper III-C, Algorithm 1) and its
//! variants DQN, DDQN and Dueling DQN.
//!
//! Two threads share the work. The actor (this thread) flies the episodes with ε-greedy
//! actions, fills the replay memory, samples each minibatch and computes its double-DQN
//! targets with the folded online and target networks (burn, batched); the learner thread does
//! the gradient step (burn autodiff, Adam) and publishes the updated network. The actor works
//! two updates behind the learner (update u+1 is prepared with the network of update u−1), so
//! both cores stay busy, and because that lag is fixed the run is deterministic: the same seed
//! and config give the same weights.

mod checkpoint;
mod config;
mod learner;
pub mod metrics;
mod net;
mod replay;
mod run;
mod stats;

pub use config::{Backend, TrainConfig};
pub use learner::Loss;
pub use run::train;

#[cfg(test)]
mod tests;
