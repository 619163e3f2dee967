//! The fuzz harness (stable Rust, no engine beyond a seeded generator): every parser a user's
//! file or a stranger's link reaches is fed mutations of valid inputs ([`mutate`]) and must
//! answer each with a value or a refusal: no panic, no input slower than [`SLOW`], none that
//! allocates more than [`MAX_BYTES`] (measured by the binary's counting allocator), and every
//! refusal a short message. `scripts/fuzz.sh` runs it; the inputs that once failed are kept in
//! `tests/data/fuzz/` and replayed by the tests.

pub mod mutate;

/// A refusal longer than this echoes its input rather than naming what is wrong.
pub const MAX_MESSAGE: usize = 600;

#[cfg(not(target_arch = "wasm32"))]
mod harness;
#[cfg(not(target_arch = "wasm32"))]
pub mod parsers;

#[cfg(not(target_arch = "wasm32"))]
pub use harness::*;
