//! Reading scenario files and batches, writing outputs.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result};
use uav_core::Scenario;

/// Reads a text file of at most `max` bytes (`what` names it in the refusal): a longer one,
/// or an endless one such as `/dev/zero`, is refused after `max + 1` bytes, never read whole.
pub fn read_text(path: &Path, max: usize, what: &str) -> Result<String> {
    use std::io::Read as _;
    let file = fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(max as u64 + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    anyhow::ensure!(
        bytes.len() <= max,
        "{} is longer than the {max} bytes a {what} may have",
        path.display()
    );
    String::from_utf8(bytes).with_context(|| format!("{} is not UTF-8 text", path.display()))
}

/// Reads and validates one scenario file.
pub fn read_scenario(path: &Path) -> Result<Scenario> {
    let text = read_text(path, uav_core::scenario::limits::TEXT_BYTES, "scenario")?;
    Scenario::from_json(&text)
        .with_context(|| format!("{} is not a valid scenario", path.display()))
}

/// Reads a JSON-lines batch; blank lines are skipped, and an error names its line.
pub fn read_batch(path: &Path) -> Result<Vec<Scenario>> {
    let text =
        fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_batch(&text, &path.display().to_string())
}

/// Parses a JSON-lines batch read from `source` (named in the errors with the line).
pub fn parse_batch(text: &str, source: &str) -> Result<Vec<Scenario>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let s = Scenario::from_json(line).with_context(|| format!("{source} line {}", i + 1))?;
        out.push(s);
    }
    anyhow::ensure!(!out.is_empty(), "{source} holds no scenarios");
    Ok(out)
}

/// A buffered writer to `path`, or to standard output.
pub fn writer(path: Option<&Path>) -> Result<Box<dyn Write>> {
    Ok(match path {
        Some(p) => Box::new(BufWriter::new(
            fs::File::create(p).with_context(|| format!("cannot create {}", p.display()))?,
        )),
        None => Box::new(BufWriter::new(std::io::stdout().lock())),
    })
}
