//! Training curves like the paper's Fig. 5: accumulated reward per episode, success rate per
//! 100 episodes and data collection rate per episode, for one run or several side by side.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{Chart, write_svg_png};
use crate::train::metrics;

/// One run's curves.
struct Curves {
    label: String,
    episode: Vec<f64>,
    reward: Vec<f64>,
    success: Vec<f64>,
    data: Vec<f64>,
}

fn load(path: &Path) -> Result<Curves> {
    let csv = if path.is_dir() {
        path.join("metrics.csv")
    } else {
        path.to_path_buf()
    };
    let (header, rows) = metrics::read(&csv)?;
    let col = |name: &str| -> Result<usize> {
        header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("{} has no `{name}` column", csv.display()))
    };
    let (e, r, s, d) = (
        col("episode")?,
        col("reward")?,
        col("success")?,
        col("data_ratio")?,
    );
    let label = if path.is_dir() {
        path.file_name()
            .map_or("run".into(), |n| n.to_string_lossy().to_string())
    } else {
        csv.display().to_string()
    };
    Ok(Curves {
        label,
        episode: rows.iter().map(|x| x[e]).collect(),
        reward: rows.iter().map(|x| x[r]).collect(),
        success: rows.iter().map(|x| x[s]).collect(),
        data: rows.iter().map(|x| x[d]).collect(),
    })
}

/// Trailing moving average over `window` values.
pub fn moving_average(v: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let mut out = Vec::with_capacity(v.len());
    let mut sum = 0.0;
    for i in 0..v.len() {
        sum += v[i];
        if i >= w {
            sum -= v[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

/// Draws the curves of `runs` to `out.svg` and `out.png` (default `RUN/curves`).
pub fn training_curves(
    runs: &[PathBuf],
    out: Option<&Path>,
    window: usize,
) -> Result<(PathBuf, PathBuf)> {
    let curves: Vec<Curves> = runs.iter().map(|p| load(p)).collect::<Result<_>>()?;
    anyhow::ensure!(
        curves.iter().any(|c| !c.episode.is_empty()),
        "the metrics hold no episodes yet"
    );
    let base = match out {
        Some(p) => p.to_path_buf(),
        None => {
            let first = &runs[0];
            if first.is_dir() {
                first.join("curves")
            } else {
                first.with_extension("")
            }
        }
    };
    write_svg_png(
        &CurvesChart {
            curves: &curves,
            window,
        },
        &base,
        (1500, 450),
    )
}

/// The three panels of Fig. 5 for some runs.
struct CurvesChart<'a> {
    curves: &'a [Curves],
    window: usize,
}

impl Chart for CurvesChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw(root, self.curves, self.window)
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[Curves],
    window: usize,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let panels = root.split_evenly((1, 3));
    let palette = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
    ];
    let episodes = curves
        .iter()
        .map(|c| c.episode.last().copied().unwrap_or(0.0))
        .fold(1.0, f64::max);
    /// (title, axis label, the column, scale).
    type Series = (&'static str, &'static str, fn(&Curves) -> &Vec<f64>, f64);
    let series: [Series; 3] = [
        (
            "(a) Accumulated reward per episode",
            "reward",
            |c| &c.reward,
            1.0,
        ),
        (
            "(b) Success rate per 100 episodes (%)",
            "SR (%)",
            |c| &c.success,
            100.0,
        ),
        (
            "(c) Data collection rate per episode (%)",
            "DR (%)",
            |c| &c.data,
            100.0,
        ),
    ];
    for (panel, (title, ylabel, get, scale)) in panels.iter().zip(series) {
        let smoothed: Vec<Vec<f64>> = curves
            .iter()
            .map(|c| {
                moving_average(
                    get(c),
                    if scale == 1.0 {
                        window
                    } else {
                        100.min(window.max(1))
                    },
                )
                .iter()
                .map(|v| v * scale)
                .collect()
            })
            .collect();
        let (mut lo, mut hi) = smoothed
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if scale != 1.0 {
            lo = 0.0;
            hi = 100.0;
        } else if (hi - lo).abs() < 1e-9 {
            hi = lo + 1.0;
        }
        let mut chart = ChartBuilder::on(panel)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..episodes, lo..hi)
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc(ylabel)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        for (k, (c, ys)) in curves.iter().zip(&smoothed).enumerate() {
            let color = palette[k % palette.len()];
            chart
                .draw_series(LineSeries::new(
                    c.episode.iter().copied().zip(ys.iter().copied()),
                    color.stroke_width(2),
                ))
                .map_err(|e| anyhow::anyhow!("{e:?}"))?
                .label(c.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        if curves.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 12))
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_is_trailing() {
        assert_eq!(
            moving_average(&[1.0, 2.0, 3.0, 4.0], 2),
            vec![1.0, 1.5, 2.5, 3.5]
        );
        assert_eq!(moving_average(&[], 5), Vec::<f64>::new());
    }
}
