//! `trainer-cli ensemble`: several policy files as one that averages their Q values.

use std::fs;

use anyhow::{Context, Result};
use uav_core::qnet::{PolicyFile, ensemble};

use crate::cli::EnsembleArgs;

pub fn run(args: EnsembleArgs) -> Result<()> {
    run_with(args, &crate::command_line())
}

/// `ensemble` with `command` recorded as the command that made the file (a recipe's stage).
pub fn run_with(args: EnsembleArgs, command: &str) -> Result<()> {
    let mut members = Vec::with_capacity(args.members.len());
    for path in &args.members {
        let text =
            fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let file = PolicyFile::from_json(&text)
            .with_context(|| format!("{} is not a valid policy file", path.display()))?;
        members.push(file);
    }
    let mut merged = ensemble(&args.name, &members).context("cannot merge these policies")?;
    merged.meta.extend(crate::provenance_meta(command));
    fs::write(&args.out, merged.to_json())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!(
        "wrote {} ({} members, layers {})",
        args.out.display(),
        members.len(),
        merged
            .layers
            .iter()
            .map(|l| format!("{}x{}", l.inputs, l.outputs))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
