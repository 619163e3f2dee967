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
//! The algorithm itself (networks, learner, replay, the actor, the run as a state machine,
//! config, export, statistics) lives in the `skyharvest-trainer` library, which the browser's
//! training worker builds too (its learner inline, on one thread); this module runs it with
//! the learner on a thread of its own (`pipeline`), checkpoints and logs.

pub mod checkpoint;
pub mod machine;
pub mod metrics;
mod pipeline;
pub mod run;

pub use run::train;
pub use skyharvest_trainer::train::{
    Backend, DemoConfig, Loss, TrainConfig, burn_qnet, config, export, learner, link, net,
    on_own_pool, reinforce, replay, stats,
};

#[cfg(test)]
mod tests;
