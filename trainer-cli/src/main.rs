//! `trainer-cli`: skyharvest's native command line. It turns flags into real objects once
//! (`cli`), then hands them to one module per subcommand.

mod cli;
mod commands;
mod io;
mod plot;
mod policies;
mod train;

use clap::Parser;

fn main() -> anyhow::Result<()> {
    let args = cli::Cli::parse();
    commands::run(args)
}
