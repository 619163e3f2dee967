//! Trajectory figures like the paper's Figs. 6-8 and 10: departure (blue) and landing (green)
//! areas, no-fly zones (grey), IoT nodes (green triangles with the dashed coverage circle), the
//! typical UAV's path (navy, a dot per step), the other UAVs' paths (red), the destination cross.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use uav_core::config::GeneratorConfig;
use uav_core::geometry::Zone;
use uav_core::trajectory::Trajectory;

use super::chart::{Chart, err, write_svg_png};

const NAVY: RGBColor = RGBColor(31, 42, 107);
const RED: RGBColor = RGBColor(192, 57, 43);
const GREEN: RGBColor = RGBColor(30, 132, 73);

/// Draws one trajectory into `area` with `title`.
pub fn draw_trajectory<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    traj: &Trajectory,
    title: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let s = &traj.scenario;
    let (lo, hi) = (s.area.min, s.area.max);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(28)
        .y_label_area_size(32)
        .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(err)?;
    let g = GeneratorConfig::default();
    for (r, c) in [
        (g.departure, RGBColor(52, 120, 246)),
        (g.landing, RGBColor(46, 160, 67)),
    ] {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(r.min.x, r.min.y), (r.max.x, r.max.y)],
                c.mix(0.25).filled(),
            )))
            .map_err(err)?;
    }
    for z in &s.no_fly_zones {
        let pts: Vec<(f64, f64)> = z.vertices().iter().map(|v| (v.x, v.y)).collect();
        match z {
            Zone::Rect(r) => {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(r.min.x, r.min.y), (r.max.x, r.max.y)],
                        RGBColor(154, 154, 154).filled(),
                    )))
                    .map_err(err)?;
            }
            Zone::Polygon(_) => {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        pts,
                        RGBColor(154, 154, 154).filled(),
                    )))
                    .map_err(err)?;
            }
        }
    }
    // Coverage circles, dashed (drawn as short arcs), clipped to the area by the chart.
    let radio = uav_core::radio::Radio::new(&Default::default(), s.altitude, s.snr_threshold_db);
    let rc = radio.coverage_radius();
    for n in &s.nodes {
        let segments = 48;
        for k in (0..segments).step_by(2) {
            let a0 = k as f64 / segments as f64 * std::f64::consts::TAU;
            let a1 = (k + 1) as f64 / segments as f64 * std::f64::consts::TAU;
            let arc: Vec<(f64, f64)> = (0..=4)
                .map(|i| {
                    let a = a0 + (a1 - a0) * i as f64 / 4.0;
                    (n.position.x + rc * a.cos(), n.position.y + rc * a.sin())
                })
                .filter(|(x, y)| *x >= lo.x && *x <= hi.x && *y >= lo.y && *y <= hi.y)
                .collect();
            if arc.len() > 1 {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        arc,
                        GREEN.mix(0.45).stroke_width(1),
                    )))
                    .map_err(err)?;
            }
        }
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (n.position.x, n.position.y),
                7,
                GREEN.filled(),
            )))
            .map_err(err)?;
    }
    // Other UAVs' paths.
    let n_others = traj.steps.first().map_or(0, |r| r.others.len());
    for j in 0..n_others {
        let path: Vec<(f64, f64)> = traj
            .steps
            .iter()
            .filter_map(|r| r.others.get(j))
            .map(|o| (o.position.x, o.position.y))
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                path.clone(),
                RED.mix(0.7).stroke_width(1),
            )))
            .map_err(err)?;
        chart
            .draw_series(
                path.iter()
                    .map(|&p| Circle::new(p, 1, RED.mix(0.7).filled())),
            )
            .map_err(err)?;
    }
    // The typical UAV's path, a dot per step.
    let path: Vec<(f64, f64)> = traj
        .steps
        .iter()
        .map(|r| (r.position.x, r.position.y))
        .collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            path.clone(),
            NAVY.stroke_width(2),
        )))
        .map_err(err)?;
    chart
        .draw_series(path.iter().map(|&p| Circle::new(p, 2, NAVY.filled())))
        .map_err(err)?;
    let d = s.uav.destination;
    chart
        .draw_series(std::iter::once(Cross::new(
            (d.x, d.y),
            6,
            NAVY.stroke_width(2),
        )))
        .map_err(err)?;
    Ok(())
}

/// Draws `panels` (trajectory, title) side by side into `out.svg` and `out.png`.
pub fn write_figure(panels: &[(Trajectory, String)], out: &Path) -> Result<(PathBuf, PathBuf)> {
    anyhow::ensure!(!panels.is_empty(), "a figure needs at least one trajectory");
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let size = (460 * panels.len() as u32, 480);
    write_svg_png(&Panels(panels), out, size)
}

/// Trajectories side by side, one panel each.
struct Panels<'a>(&'a [(Trajectory, String)]);

impl Chart for Panels<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(err)?;
        for (area, (t, title)) in root.split_evenly((1, self.0.len())).iter().zip(self.0) {
            draw_trajectory(area, t, title)?;
        }
        Ok(())
    }
}
