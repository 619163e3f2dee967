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

mod actor;
pub mod burn_qnet;
pub mod checkpoint;
pub mod config;
pub(crate) mod export;
pub mod learner;
pub mod machine;
pub mod metrics;
pub mod net;
mod pipeline;
pub mod replay;
pub mod run;
pub mod stats;
mod transitions;

pub use config::{Backend, DemoConfig, Loss, TrainConfig};
pub use run::train;

/// Runs `f` on a private one-thread rayon pool and returns its result.
///
/// burn-flex hands large matrix products to gemm with rayon parallelism. Called from a thread
/// outside any pool, each product is queued on rayon's global pool and the caller sleeps until
/// a worker runs it: the actor's and the learner's products would then queue on the same
/// workers and take turns. Inside a one-thread pool, rayon runs them inline on the calling
/// thread, so the two threads really compute at the same time.
pub fn on_own_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

#[cfg(test)]
mod tests;
