//! How the tables print numbers: one cell formatter for every "value [95 % CI] (paper)" cell,
//! and the Markdown + CSV writer every table goes through.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use uav_core::metrics::Summary;

/// A rate as the tables print it: a percentage with one decimal, "—" when undefined.
pub fn pct(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else {
        format!("{:.1}", 100.0 * x)
    }
}

/// Which rate of a summary a cell shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rate {
    /// Success rate, with its Wilson interval.
    Sr,
    /// Data rate over successful missions.
    Dr,
    /// SR × DR.
    Dsr,
    /// Collision rate, with its Wilson interval.
    Cr,
}

impl Rate {
    fn of(self, s: &Summary) -> f64 {
        match self {
            Rate::Sr => s.sr,
            Rate::Dr => s.dr,
            Rate::Dsr => s.dsr,
            Rate::Cr => s.cr,
        }
    }

    fn interval(self, s: &Summary) -> Option<(f64, f64)> {
        match self {
            Rate::Sr => Some(s.sr_ci),
            Rate::Cr => Some(s.cr_ci),
            Rate::Dr | Rate::Dsr => None,
        }
    }
}

/// One cell: the rate in %, its 95 % Wilson interval (SR and CR) and the paper's value in
/// parentheses when there is one, e.g. `44.1 [42.8, 45.5] (94.1)` or `76.7 (99.8)`.
pub fn cell(s: &Summary, rate: Rate, paper: Option<f64>) -> String {
    let mut out = pct(rate.of(s));
    if let Some((lo, hi)) = rate.interval(s) {
        let _ = write!(out, " [{:.1}, {:.1}]", 100.0 * lo, 100.0 * hi);
    }
    if let Some(p) = paper {
        let _ = write!(out, " ({p})");
    }
    out
}

/// The note written where a table needs a policy that is not in the policies folder.
pub fn missing(name: &str) -> String {
    format!("*Policy `{name}` is not in the policies folder: not evaluated.*\n\n")
}

/// Writes a table as Markdown (returned) and CSV (`out/NAME.csv`).
pub fn emit(
    out: &Path,
    name: &str,
    header: &[String],
    rows: &[Vec<String>],
    csv_rows: &[Vec<String>],
    csv_header: &[&str],
) -> Result<String> {
    let mut md = String::new();
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(
        md,
        "|{}|",
        header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for r in rows {
        let _ = writeln!(md, "| {} |", r.join(" | "));
    }
    let mut csv = csv_header.join(",") + "\n";
    for r in csv_rows {
        csv += &(r.join(",") + "\n");
    }
    std::fs::write(out.join(format!("{name}.csv")), csv)?;
    std::fs::write(out.join(format!("{name}.md")), &md)?;
    Ok(md)
}

/// The paper's figures for one cell, in % (NaN where the paper gives none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperCell {
    /// Success rate.
    pub sr: f64,
    /// Data rate.
    pub dr: f64,
    /// Collision rate.
    pub cr: f64,
}

impl PaperCell {
    /// A cell the paper has no figure for.
    pub const NONE: Self = Self {
        sr: f64::NAN,
        dr: f64::NAN,
        cr: f64::NAN,
    };

    /// A cell where the paper gives only the collision rate.
    pub const fn cr(cr: f64) -> Self {
        Self { cr, ..Self::NONE }
    }
}

/// A cell's mean ratio of mission time to the missions' lower bound (`1.96x`; `—` when no
/// mission landed).
pub fn ratio(s: &Summary) -> String {
    if s.bound_ratio.is_finite() {
        format!("{:.2}x", s.bound_ratio)
    } else {
        "—".into()
    }
}

/// One CSV row of a cell: the table, the row, the episodes, SR and CR with their intervals,
/// DR, DSR, the mission time, the missions' mean lower bound on it and the mean ratio of
/// mission time to it ([`uav_core::bound`]), and the paper's SR, CR and DR (NaN where it has
/// none).
pub fn csv_row(table: &str, row: &str, s: &Summary, paper: PaperCell) -> Vec<String> {
    vec![
        table.into(),
        row.into(),
        s.episodes.to_string(),
        format!("{:.4}", s.sr),
        format!("{:.4}", s.sr_ci.0),
        format!("{:.4}", s.sr_ci.1),
        format!("{:.4}", s.dr),
        format!("{:.4}", s.dsr),
        format!("{:.4}", s.cr),
        format!("{:.4}", s.cr_ci.0),
        format!("{:.4}", s.cr_ci.1),
        format!("{:.3}", s.mission_time_s),
        format!("{:.3}", s.lower_bound_s),
        format!("{:.4}", s.bound_ratio),
        format!("{}", paper.sr),
        format!("{}", paper.cr),
        format!("{}", paper.dr),
    ]
}

/// The header of every table's CSV file.
pub const CSV_HEADER: [&str; 17] = [
    "table",
    "row",
    "episodes",
    "sr",
    "sr_lo",
    "sr_hi",
    "dr",
    "dsr",
    "cr",
    "cr_lo",
    "cr_hi",
    "mission_time_s",
    "lower_bound_s",
    "bound_ratio",
    "paper_sr_pct",
    "paper_cr_pct",
    "paper_dr_pct",
];

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::metrics::Tally;

    #[test]
    fn a_csv_row_fills_every_column_with_the_papers_figures_by_name() {
        let s = Tally::default().summary();
        let column = |row: &[String], name: &str| {
            let k = CSV_HEADER.iter().position(|h| *h == name).unwrap();
            row[k].clone()
        };
        let full = PaperCell {
            sr: 94.1,
            dr: 99.8,
            cr: 3.5,
        };
        let row = csv_row("algorithms", "D3QN", &s, full);
        assert_eq!(row.len(), CSV_HEADER.len());
        assert_eq!(column(&row, "paper_sr_pct"), "94.1");
        assert_eq!(column(&row, "paper_dr_pct"), "99.8");
        assert_eq!(column(&row, "paper_cr_pct"), "3.5");
        let cr_only = csv_row("baselines", "waypoints J=20", &s, PaperCell::cr(26.4));
        assert_eq!(column(&cr_only, "paper_cr_pct"), "26.4");
        assert_eq!(column(&cr_only, "paper_sr_pct"), "NaN");
        assert_eq!(column(&cr_only, "paper_dr_pct"), "NaN");
    }
}
