//! The one SVG + PNG writer of every chart (training curves, trajectory figures, Fig. 9): a
//! [`Chart`] draws itself into any plotters backend and [`write_svg_png`] runs it twice.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A chart that draws itself, background included, into any plotters backend.
pub trait Chart {
    /// Draws into `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Writes `chart` at `size` pixels as `base.svg` and `base.png`; returns both paths.
pub fn write_svg_png(
    chart: &impl Chart,
    base: &Path,
    size: (u32, u32),
) -> Result<(PathBuf, PathBuf)> {
    let (svg, png) = (base.with_extension("svg"), base.with_extension("png"));
    // Text layout needs font metrics, for the SVG too.
    register_font()?;
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        chart.draw(&root)?;
        root.present()
            .with_context(|| format!("cannot write {}", svg.display()))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        chart.draw(&root)?;
        root.present()
            .with_context(|| format!("cannot write {}", png.display()))?;
    }
    Ok((svg, png))
}

/// A plotters error as an anyhow error.
pub fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow::anyhow!("{e:?}")
}

/// System fonts tried for text in PNG files (SVG text needs none).
const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

/// Registers a sans-serif font for the bitmap backend (once).
pub fn register_font() -> Result<()> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        for p in FONT_PATHS {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                return plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| format!("{p} is not a usable font"));
            }
        }
        Err("no font found for PNG text; install Debian's fonts-dejavu-core (scripts/setup.sh does)".into())
    })
    .clone()
    .map_err(|e| anyhow::anyhow!(e))
}
