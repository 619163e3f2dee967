//! `trainer-cli scenario`: generate random scenarios or check files.

use std::io::Write;

use anyhow::{Context, Result, bail};
use uav_core::rng::stream;
use uav_core::scenario::generate;

use crate::cli::ScenarioArgs;
use crate::io;

pub fn run(args: ScenarioArgs) -> Result<()> {
    if !args.check.is_empty() {
        return check(&args);
    }
    if let Some(dir) = &args.paper_figures {
        return paper_figures(dir);
    }
    let generator = args.generator.to_config(args.setting.into())?;
    let mut out = io::writer(None)?;
    for i in 0..args.count {
        let s = generate(&generator, &mut stream(args.seed, i))
            .context("cannot generate a scenario")?;
        if args.count == 1 {
            writeln!(out, "{}", s.to_json_pretty())?;
        } else {
            writeln!(out, "{}", s.to_json_line())?;
        }
    }
    out.flush()?;
    Ok(())
}

fn check(args: &ScenarioArgs) -> Result<()> {
    let mut bad = 0;
    for path in &args.check {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        // A file whose first non-blank character opens an object and that holds several lines
        // of objects is a batch; otherwise one scenario.
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
        let is_batch = lines.len() > 1
            && lines
                .iter()
                .all(|l| l.trim_start().starts_with('{') && l.trim_end().ends_with('}'));
        let result = if is_batch {
            io::read_batch(path).map(|b| b.len())
        } else {
            io::read_scenario(path).map(|_| 1)
        };
        match result {
            Ok(n) => println!(
                "{}: ok ({n} scenario{})",
                path.display(),
                if n == 1 { "" } else { "s" }
            ),
            Err(e) => {
                bad += 1;
                println!("{}: {e:#}", path.display());
            }
        }
    }
    if bad > 0 {
        bail!("{bad} of {} files have problems", args.check.len());
    }
    Ok(())
}

/// Writes the figures' missions and their index into `dir`.
fn paper_figures(dir: &std::path::Path) -> Result<()> {
    use crate::report::paper_figures::{
        SHIPPED_SEED, index, paper_figures, team_index, team_presets,
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let figures = paper_figures(SHIPPED_SEED)?;
    let teams = team_presets(SHIPPED_SEED)?;
    for p in figures.iter().flat_map(|f| &f.panels).chain(&teams) {
        let path = dir.join(format!("{}.json", p.id));
        std::fs::write(&path, p.scenario.to_json_pretty() + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let mut entries = index(&figures);
    entries.extend(team_index(&teams));
    let text = serde_json::to_string_pretty(&serde_json::json!({ "scenarios": entries }))?;
    let path = dir.join("index.json");
    std::fs::write(&path, text + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    println!(
        "wrote {} scenarios and index.json to {}",
        entries.len(),
        dir.display()
    );
    Ok(())
}
