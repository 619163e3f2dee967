//! `trainer-cli`: skyharvest's native command line. It turns flags into real objects once
//! (`cli`), then hands them to one module per subcommand.

use std::process::ExitCode;

use clap::Parser;

/// burn allocates and frees activation-sized buffers (256 KB for a 256 × 256 f32 tensor) at
/// every operation; glibc serves allocations of that size with mmap/munmap, and the page faults
/// that follow cost a large share of a training step. mimalloc keeps and reuses them.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    match trainer_cli::commands::run(trainer_cli::cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e)
            if e.downcast_ref::<trainer_cli::commands::Interrupted>()
                .is_some() =>
        {
            // A sweep's task that checkpointed: the array script requeues it on this status.
            eprintln!("{e:#}");
            ExitCode::from(trainer_cli::sweep::slurm::INTERRUPTED as u8)
        }
        Err(e) => {
            // A user's mistake gets its message and its causes, never a stack trace (anyhow
            // prints one in `Debug` form when RUST_BACKTRACE is set).
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
