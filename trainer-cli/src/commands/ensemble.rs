//! `trainer-cli ensemble`: several policy files as one that averages their Q values.

use std::fs;

use anyhow::{Context, Result};
use uav_core::qnet::{PolicyFile, ensemble};

use crate::cli::EnsembleArgs;

pub fn run(args: EnsembleArgs) -> Result<()> {
    let mut members = Vec::with_capacity(args.members.len());
    for path in &args.members {
        let text =
            fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let file = PolicyFile::from_json(&text)
            .with_context(|| format!("{} is not a valid policy file", path.display()))?;
        members.push(file);
    }
    let mut merged = ensemble(&args.name, &members).context("cannot merge these policies")?;
    merged
        .meta
        .extend(crate::provenance_meta(&crate::command_line()));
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
