//! The D3QN algorithm (paper III-C, Algorithm 1) and its variants: the networks, the
//! learner's step, the replay memory, the actor (ε-greedy episodes, minibatches, double-DQN
//! targets), the run as a resumable state machine ([`reinforce::Reinforcement`]), the config,
//! export and validation. `trainer-cli`'s `train` module runs it with the learner on a thread
//! of its own, checkpoints and logs; the browser's worker with the learner inline.

pub mod actor;
pub mod burn_qnet;
pub mod config;
pub mod export;
pub mod learner;
pub mod link;
pub mod net;
pub mod reinforce;
pub mod replay;
pub mod state;
pub mod stats;
pub mod transitions;

pub use config::{Backend, DemoConfig, Loss, TrainConfig};

/// Runs `f` on a private one-thread rayon pool and returns its result (on the calling thread
/// where threads are unsupported, as in wasm32).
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
