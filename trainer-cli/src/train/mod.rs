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
//!
//! The learning parts (networks, learner, replay, config, export, statistics) live in the
//! `skyharvest-trainer` library, which the browser's training worker builds too; they are
//! re-exported here under their old paths.

mod actor;
pub mod checkpoint;
pub mod machine;
pub mod metrics;
mod pipeline;
pub mod run;
mod transitions;

pub use run::train;
pub use skyharvest_trainer::train::{
    Backend, DemoConfig, Loss, TrainConfig, burn_qnet, config, export, learner, net, on_own_pool,
    replay, stats,
};

#[cfg(test)]
mod tests;
