//! The seeded random generator that follows the paper's randomisation (IV-B): the typical
//! UAV's start and destination, the nodes, the other UAVs and (optionally) random no-fly zones.

use std::fmt::Display;

use rand::RngExt;

use super::{NodeSpec, OtherSpec, Scenario, UavSpec, VERSION};
use crate::config::{GeneratorConfig, RandomZonesConfig};
use crate::geometry::{Rect, Vec2, Zone};
use crate::rng::WorldRng;

/// Why the generator could not place everything.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenerateError {
    /// Rejection sampling gave up.
    #[error("could not place {what} after {attempts} attempts (the map is too crowded)")]
    Crowded {
        /// What was being placed.
        what: String,
        /// Attempts made.
        attempts: usize,
    },
    /// A range is empty or inverted.
    #[error("generator.{field}: min {min} is above max {max}")]
    BadRange {
        /// The range's field.
        field: &'static str,
        /// Its min.
        min: f64,
        /// Its max.
        max: f64,
    },
    /// A setting the generator cannot use.
    #[error("generator.{field}: {message}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// Why.
        message: String,
    },
}

const ATTEMPTS: usize = 10_000;

/// Draws a scenario as the paper randomises each episode: start in S, destination in D, N
/// nodes anywhere in C with D^L_0 data each, J other UAVs starting and heading anywhere in C
/// outside the no-fly zones, clear of the typical UAV's start and of each other.
pub fn generate(cfg: &GeneratorConfig, rng: &mut WorldRng) -> Result<Scenario, GenerateError> {
    check_range("nodes", cfg.nodes.min as f64, cfg.nodes.max as f64)?;
    check_range("team", cfg.team.min as f64, cfg.team.max as f64)?;
    if cfg.team.min < 1 || cfg.team.max as usize > crate::radio::MAX_TEAM {
        return Err(GenerateError::Invalid {
            field: "team",
            message: format!(
                "a team has 1 to {} UAVs, got {}..={}",
                crate::radio::MAX_TEAM,
                cfg.team.min,
                cfg.team.max
            ),
        });
    }
    check_range("others", cfg.others.min as f64, cfg.others.max as f64)?;
    check_range("data", cfg.data.min, cfg.data.max)?;
    check_range("other_radius", cfg.other_radius.min, cfg.other_radius.max)?;
    check_range(
        "preferred_speed",
        cfg.preferred_speed.min,
        cfg.preferred_speed.max,
    )?;

    let seed: u64 = rng.random();
    // A random map replaces the fixed one for everything drawn after it.
    let drawn;
    let cfg = match &cfg.random_zones {
        Some(rz) => {
            drawn = GeneratorConfig {
                no_fly_zones: random_zones(cfg, rz, rng)?,
                random_zones: None,
                ..cfg.clone()
            };
            &drawn
        }
        None => cfg,
    };
    let free = |p: Vec2| !cfg.no_fly_zones.iter().any(|z| z.contains(p));
    let start = sample_where(rng, &cfg.departure, "the typical UAV's start", free)?;
    let destination = sample_where(rng, &cfg.landing, "the typical UAV's destination", free)?;
    // A team's mates (nothing is drawn for a team of one: the paper's missions are unchanged).
    let k = if cfg.team.min == cfg.team.max {
        cfg.team.min
    } else {
        rng.random_range(cfg.team.min..=cfg.team.max)
    };
    let apart = 3.0 * cfg.uav_radius;
    let mut starts = vec![start];
    let mut destinations = vec![destination];
    for i in 1..k as usize {
        let s = sample_where(
            rng,
            &cfg.departure,
            format_args!("team mate {i}'s start"),
            |p| free(p) && starts.iter().all(|q| (p - *q).length() >= apart),
        )?;
        let d = sample_where(
            rng,
            &cfg.landing,
            format_args!("team mate {i}'s destination"),
            |p| free(p) && destinations.iter().all(|q| (p - *q).length() >= apart),
        )?;
        starts.push(s);
        destinations.push(d);
    }
    let mates = starts[1..]
        .iter()
        .zip(&destinations[1..])
        .map(|(&start, &destination)| UavSpec {
            start,
            heading: None,
            destination,
            radius: cfg.uav_radius,
        })
        .collect();

    let n = rng.random_range(cfg.nodes.min..=cfg.nodes.max);
    let nodes = (0..n)
        .map(|_| NodeSpec {
            position: uniform_in(rng, &cfg.area),
            data: uniform(rng, cfg.data.min, cfg.data.max),
        })
        .collect();

    let j = rng.random_range(cfg.others.min..=cfg.others.max);
    let others = generate_others(cfg, &starts, j as usize, rng)?;

    Ok(Scenario {
        version: VERSION,
        seed,
        area: cfg.area,
        altitude: cfg.altitude,
        deadline_s: cfg.deadline_s,
        snr_threshold_db: cfg.snr_threshold_db,
        no_fly_zones: cfg.no_fly_zones.clone(),
        uav: UavSpec {
            start,
            heading: None,
            destination,
            radius: cfg.uav_radius,
        },
        mates,
        nodes,
        others,
    })
}

/// Draws the rectangular no-fly zones of a random map: `rz.count` of them inside the area,
/// each at least `rz.gap` from the others and from the departure and landing areas.
pub fn random_zones(
    cfg: &GeneratorConfig,
    rz: &RandomZonesConfig,
    rng: &mut WorldRng,
) -> Result<Vec<Zone>, GenerateError> {
    check_range(
        "random_zones.count",
        rz.count.min as f64,
        rz.count.max as f64,
    )?;
    check_range("random_zones.side", rz.side.min, rz.side.max)?;
    let size = cfg.area.size();
    if !(rz.side.min > 0.0 && rz.side.max < size.x.min(size.y)) {
        return Err(GenerateError::Invalid {
            field: "random_zones.side",
            message: format!(
                "sides must lie in (0, {}) (the area's smaller side), got {}..{}",
                size.x.min(size.y),
                rz.side.min,
                rz.side.max
            ),
        });
    }
    if !(rz.gap >= 0.0 && rz.gap.is_finite()) {
        return Err(GenerateError::Invalid {
            field: "random_zones.gap",
            message: format!("must be a finite number >= 0, got {}", rz.gap),
        });
    }
    let n = rng.random_range(rz.count.min..=rz.count.max);
    let mut zones: Vec<Rect> = Vec::with_capacity(n as usize);
    // Whether two rectangles, one grown by the gap, overlap.
    let near = |a: &Rect, b: &Rect| {
        a.min.x < b.max.x + rz.gap
            && b.min.x < a.max.x + rz.gap
            && a.min.y < b.max.y + rz.gap
            && b.min.y < a.max.y + rz.gap
    };
    for k in 0..n {
        let mut placed = None;
        for _ in 0..ATTEMPTS {
            let w = uniform(rng, rz.side.min, rz.side.max);
            let h = uniform(rng, rz.side.min, rz.side.max);
            let min = uniform_in(
                rng,
                &Rect::new(cfg.area.min, cfg.area.max - Vec2::new(w, h)),
            );
            let r = Rect::new(min, min + Vec2::new(w, h));
            if !near(&r, &cfg.departure)
                && !near(&r, &cfg.landing)
                && !zones.iter().any(|z| near(&r, z))
            {
                placed = Some(r);
                break;
            }
        }
        zones.push(placed.ok_or_else(|| GenerateError::Crowded {
            what: format!("random no-fly zone {k}"),
            attempts: ATTEMPTS,
        })?);
    }
    Ok(zones.into_iter().map(Zone::Rect).collect())
}

/// Draws `count` other UAVs as [`generate`] does: radius and preferred speed from the
/// config's ranges, start and first destination anywhere in the area outside the no-fly zones,
/// starts clear of every team member's start (`team_starts`) and of each other.
pub fn generate_others(
    cfg: &GeneratorConfig,
    team_starts: &[Vec2],
    count: usize,
    rng: &mut WorldRng,
) -> Result<Vec<OtherSpec>, GenerateError> {
    let free = |p: Vec2| !cfg.no_fly_zones.iter().any(|z| z.contains(p));
    let mut others: Vec<OtherSpec> = Vec::with_capacity(count);
    for k in 0..count {
        let radius = uniform(rng, cfg.other_radius.min, cfg.other_radius.max);
        let preferred_speed = uniform(rng, cfg.preferred_speed.min, cfg.preferred_speed.max);
        let placed = &others;
        let start_k = sample_where(rng, &cfg.area, format_args!("other UAV {k}"), |p| {
            free(p)
                && team_starts
                    .iter()
                    .all(|s| (p - *s).length() >= cfg.clear_start_radius)
                && placed
                    .iter()
                    .all(|o| (p - o.start).length() >= o.radius + radius + cfg.separation_margin)
        })?;
        let destination_k = sample_where(
            rng,
            &cfg.area,
            format_args!("other UAV {k}'s destination"),
            free,
        )?;
        others.push(OtherSpec {
            start: start_k,
            destination: destination_k,
            radius,
            preferred_speed,
        });
    }
    Ok(others)
}

fn check_range(field: &'static str, min: f64, max: f64) -> Result<(), GenerateError> {
    if min.is_finite() && max.is_finite() && min <= max {
        Ok(())
    } else {
        Err(GenerateError::BadRange { field, min, max })
    }
}

/// Uniform in [min, max] (exactly `min` when the range is a point).
pub fn uniform(rng: &mut WorldRng, min: f64, max: f64) -> f64 {
    if min == max {
        min
    } else {
        rng.random_range(min..=max)
    }
}

/// Uniform in a rectangle.
pub fn uniform_in(rng: &mut WorldRng, r: &Rect) -> Vec2 {
    Vec2::new(
        uniform(rng, r.min.x, r.max.x),
        uniform(rng, r.min.y, r.max.y),
    )
}

/// Rejection-samples a point of `r` that satisfies `ok`; `what` names it in the error (formatted
/// only then).
pub fn sample_where(
    rng: &mut WorldRng,
    r: &Rect,
    what: impl Display,
    ok: impl Fn(Vec2) -> bool,
) -> Result<Vec2, GenerateError> {
    for _ in 0..ATTEMPTS {
        let p = uniform_in(rng, r);
        if ok(p) {
            return Ok(p);
        }
    }
    Err(GenerateError::Crowded {
        what: what.to_string(),
        attempts: ATTEMPTS,
    })
}
