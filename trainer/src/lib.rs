//! skyharvest's learning code: the networks and their Adam steps (burn autodiff on the flex
//! CPU backend), the replay memory, the training config, policy export and validation,
//! distillation and the deterministic many-episode evaluation. One library serves both
//! front ends: `trainer-cli` (native, the command line over it: the training loop's threads,
//! checkpoints, logs) and the browser's training worker (wasm32, one thread).
//!
//! Nothing here reads a clock or spawns a thread; rayon's parallel loops run on the global
//! pool natively and on the calling thread in wasm32 (rayon falls back to it where threads
//! are unsupported), with the same results, since every loop collects in order.

pub mod distil;
pub mod evaluate;
pub mod recipes;
pub mod train;
