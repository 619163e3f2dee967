//! `trainer-cli`: skyharvest's native command line. It turns flags into real objects once
//! (`cli`), then hands them to one module per subcommand.

use clap::Parser;

fn main() -> anyhow::Result<()> {
    trainer_cli::commands::run(trainer_cli::cli::Cli::parse())
}
