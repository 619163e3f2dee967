//! skyharvest's native trainer and command line, as a library so that benchmarks and tests can
//! reach its parts; `main.rs` only parses the flags and calls [`commands::run`].

pub mod cli;
pub mod commands;
pub mod distil;
pub mod evaluate;
pub mod io;
pub mod policies;
pub mod report;
pub mod train;

/// The commit this binary was built from (`SKYHARVEST_COMMIT` at build time), for the
/// provenance written into policy files; `unknown` when it was not set.
pub fn build_commit() -> &'static str {
    option_env!("SKYHARVEST_COMMIT").unwrap_or("unknown")
}

/// The command line this process was started with, for provenance.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// burn allocates and frees activation-sized buffers (256 KB for a 256 × 256 f32 tensor) at
/// every operation; glibc serves allocations of that size with mmap/munmap, and the page faults
/// that follow cost a large share of a training step. mimalloc keeps and reuses them.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
