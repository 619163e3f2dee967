//! The per-episode metrics CSV (`runs/NAME/metrics.csv`) and the validation CSV (`eval.csv`).

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result};

/// The header of `metrics.csv`.
pub const HEADER: &str = "episode,steps,reward,success,arrived,collided_uav,collided_zone,timed_out,data_ratio,mission_time_s,loss,epsilon,updates,env_steps,elapsed_s";

/// The header of `eval.csv`.
pub const EVAL_HEADER: &str = "episode,episodes,sr,dr,cr,zone_rate,timeout_rate,mission_time_s";

pub use skyharvest_trainer::train::reinforce::EpisodeRow;

/// Appends rows to a CSV whose first column is the episode.
pub struct CsvLog {
    out: BufWriter<File>,
}

impl CsvLog {
    /// Opens `path`, keeping the rows of an existing file whose episode is below
    /// `keep_before` (a resumed run drops the rows written after its checkpoint).
    pub fn open(path: &Path, header: &str, keep_before: u64) -> Result<Self> {
        let mut lines: Vec<String> = Vec::new();
        if path.exists() {
            let f = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
            let all: Vec<String> = BufReader::new(f).lines().collect::<std::io::Result<_>>()?;
            lines = all
                .into_iter()
                .enumerate()
                .filter(|(i, l)| {
                    *i == 0
                        || l.split(',')
                            .next()
                            .and_then(|x| x.parse::<u64>().ok())
                            .is_some_and(|ep| ep < keep_before)
                })
                .map(|(_, l)| l)
                .collect();
        }
        let mut out = BufWriter::new(
            OpenOptions::new()
                .create(true)
                .write(true)
                .truncate(true)
                .open(path)
                .with_context(|| format!("cannot write {}", path.display()))?,
        );
        if lines.is_empty() {
            writeln!(out, "{header}")?;
        } else {
            for l in &lines {
                writeln!(out, "{l}")?;
            }
        }
        out.flush()?;
        Ok(Self { out })
    }

    /// Appends a line and flushes.
    pub fn row(&mut self, line: &str) -> Result<()> {
        writeln!(self.out, "{line}")?;
        self.out.flush()?;
        Ok(())
    }
}

/// Reads `metrics.csv` back (for plots and tests): every column as f64.
pub fn read(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let (header, rows) = read_cells(path)?;
    let rows = rows
        .into_iter()
        .map(|row| {
            row.iter()
                .map(|x| x.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    Ok((header, rows))
}

/// Reads a CSV log back as written: its header and every row's cells as text (a row with
/// another number of cells than the header is refused, naming its line).
pub fn read_cells(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .with_context(|| format!("{}: empty CSV", path.display()))?
        .split(',')
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, l) in lines.enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        let row: Vec<String> = l.split(',').map(str::to_string).collect();
        anyhow::ensure!(
            row.len() == header.len(),
            "{} line {}: {} columns, expected {}",
            path.display(),
            i + 2,
            row.len(),
            header.len()
        );
        rows.push(row);
    }
    Ok((header, rows))
}
