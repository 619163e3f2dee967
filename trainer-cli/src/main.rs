//! `trainer-cli`: skyharvest's native command line. It turns flags into real objects once
//! (`cli`), then hands them to one module per subcommand.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    match trainer_cli::commands::run(trainer_cli::cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A user's mistake gets its message and its causes, never a stack trace (anyhow
            // prints one in `Debug` form when RUST_BACKTRACE is set).
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
