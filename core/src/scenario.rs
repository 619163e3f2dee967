//! The scenario file (SPEC.md, version 1): the one JSON schema shared by the CLI, the browser
//! app (import, export, share link) and the tests; its validation, with errors that name the
//! field and the reason; and the seeded random generator that follows the paper's
//! randomisation (IV-B).

use std::fmt::Display;

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::config::{GeneratorConfig, RandomZonesConfig, default_no_fly_zones};
use crate::geometry::{Rect, Vec2, Zone};
use crate::rng::WorldRng;

/// The only scenario format version.
pub const VERSION: u32 = 1;

/// Hard limits that keep a hostile file from exhausting memory or time.
pub mod limits {
    /// Most no-fly zones.
    pub const ZONES: usize = 64;
    /// Most vertices of one polygon.
    pub const POLYGON_VERTICES: usize = 256;
    /// Most IoT nodes.
    pub const NODES: usize = 200;
    /// Most other UAVs.
    pub const OTHERS: usize = 500;
    /// Longest deadline in seconds.
    pub const DEADLINE_S: f64 = 10_000.0;
    /// Largest radius of any UAV.
    pub const RADIUS: f64 = 20.0;
    /// Largest data amount of a node.
    pub const DATA: f64 = 1e6;
    /// Largest extent of the area along an axis.
    pub const AREA: f64 = 1e6;
}

/// A mission: the map, the typical UAV, the IoT nodes and the other UAVs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Format version; must be 1.
    pub version: u32,
    /// Seed of the world's generator (other UAVs' new destinations, ORCA perturbation).
    /// Default 0.
    #[serde(default)]
    pub seed: u64,
    /// Area C. Default [0, 100] × [0, 100].
    #[serde(default = "default_area")]
    pub area: Rect,
    /// Flight altitude H_V. Default 50.
    #[serde(default = "default_altitude")]
    pub altitude: f64,
    /// Mission deadline T_t in seconds. Default 100.
    #[serde(default = "default_deadline")]
    pub deadline_s: f64,
    /// SNR threshold T_s in dB. Default -5.
    #[serde(default = "default_threshold")]
    pub snr_threshold_db: f64,
    /// No-fly zones. Default the two rectangles of SPEC.md.
    #[serde(default = "default_no_fly_zones")]
    pub no_fly_zones: Vec<Zone>,
    /// The typical UAV.
    pub uav: UavSpec,
    /// The IoT nodes.
    pub nodes: Vec<NodeSpec>,
    /// The other UAVs. Default none.
    #[serde(default)]
    pub others: Vec<OtherSpec>,
}

/// The typical UAV's mission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSpec {
    /// Start p^S.
    #[serde(with = "crate::geometry::point")]
    pub start: Vec2,
    /// Initial heading in radians; default: towards the destination.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
    /// Destination p^D.
    #[serde(with = "crate::geometry::point")]
    pub destination: Vec2,
    /// Radius r. Default 1.
    #[serde(default = "default_radius")]
    pub radius: f64,
}

/// An IoT node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    /// Ground position.
    #[serde(with = "crate::geometry::point")]
    pub position: Vec2,
    /// Data to upload, D^L_0, in data units.
    pub data: f64,
}

/// Another UAV.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OtherSpec {
    /// Start position.
    #[serde(with = "crate::geometry::point")]
    pub start: Vec2,
    /// First destination (it draws a new one on arrival).
    #[serde(with = "crate::geometry::point")]
    pub destination: Vec2,
    /// Radius r_j. Default 1.
    #[serde(default = "default_radius")]
    pub radius: f64,
    /// Preferred speed. Default 3.
    #[serde(default = "default_preferred_speed")]
    pub preferred_speed: f64,
}

fn default_area() -> Rect {
    Rect::new(Vec2::ZERO, Vec2::new(100.0, 100.0))
}
fn default_altitude() -> f64 {
    50.0
}
fn default_deadline() -> f64 {
    100.0
}
fn default_threshold() -> f64 {
    -5.0
}
fn default_radius() -> f64 {
    1.0
}
fn default_preferred_speed() -> f64 {
    3.0
}

/// Why a scenario was rejected. The message names the field and the reason.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ScenarioError {
    /// The text is not JSON.
    #[error("scenario is not valid JSON (line {line}, column {column}): {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser expected.
        message: String,
    },
    /// A field is missing, unknown, of the wrong type or has a bad value.
    #[error("{path}: {message}")]
    Field {
        /// Where, e.g. `nodes[3].data`.
        path: String,
        /// Why, e.g. `must be > 0, got -2`.
        message: String,
    },
}

impl ScenarioError {
    fn field(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Field {
            path: path.into(),
            message: message.into(),
        }
    }

    /// The field path, when the error is about a field.
    pub fn path(&self) -> Option<&str> {
        match self {
            Self::Field { path, .. } => Some(path),
            Self::Syntax { .. } => None,
        }
    }
}

impl Scenario {
    /// Parses and validates a scenario file.
    pub fn from_json(text: &str) -> Result<Self, ScenarioError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            match inner.classify() {
                serde_json::error::Category::Syntax
                | serde_json::error::Category::Eof
                | serde_json::error::Category::Io => ScenarioError::Syntax {
                    line: inner.line(),
                    column: inner.column(),
                    message: strip_position(&inner.to_string()),
                },
                serde_json::error::Category::Data => {
                    let message = strip_position(&inner.to_string());
                    // For an unknown field the path ends at the field itself: name its parent.
                    let path = if message.starts_with("unknown field") {
                        path.rfind('.').map_or(".", |i| &path[..i]).to_string()
                    } else {
                        path
                    };
                    let path = if path == "." || path.is_empty() {
                        "scenario".to_string()
                    } else {
                        path
                    };
                    ScenarioError::field(path, message)
                }
            }
        })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Serialises to pretty JSON (the file form).
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scenario always serialises")
    }

    /// Serialises to one line of JSON (the JSON-lines batch form).
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises")
    }

    /// Checks every value. Run by [`Scenario::from_json`] and by `World::new`.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.version != VERSION {
            return Err(ScenarioError::field(
                "version",
                format!("unsupported version {}, expected {VERSION}", self.version),
            ));
        }
        let a = &self.area;
        finite_point("area.min", a.min)?;
        finite_point("area.max", a.max)?;
        if a.min.x >= a.max.x || a.min.y >= a.max.y {
            return Err(ScenarioError::field(
                "area",
                format!(
                    "min {:?} must be below and left of max {:?}",
                    a.min.to_array(),
                    a.max.to_array()
                ),
            ));
        }
        if a.size().max_element() > limits::AREA {
            return Err(ScenarioError::field(
                "area",
                format!("extent {} exceeds {}", a.size().max_element(), limits::AREA),
            ));
        }
        positive("altitude", self.altitude, 1e6)?;
        positive("deadline_s", self.deadline_s, limits::DEADLINE_S)?;
        if !self.snr_threshold_db.is_finite() {
            return Err(ScenarioError::field(
                "snr_threshold_db",
                format!("must be finite, got {}", self.snr_threshold_db),
            ));
        }
        if self.no_fly_zones.len() > limits::ZONES {
            return Err(ScenarioError::field(
                "no_fly_zones",
                format!(
                    "at most {} zones, got {}",
                    limits::ZONES,
                    self.no_fly_zones.len()
                ),
            ));
        }
        for (i, z) in self.no_fly_zones.iter().enumerate() {
            if let Zone::Polygon(p) = z
                && p.vertices().len() > limits::POLYGON_VERTICES
            {
                return Err(ScenarioError::field(
                    format!("no_fly_zones[{i}].polygon"),
                    format!(
                        "at most {} vertices, got {}",
                        limits::POLYGON_VERTICES,
                        p.vertices().len()
                    ),
                ));
            }
        }

        let u = &self.uav;
        self.free_point("uav.start", u.start)?;
        self.free_point("uav.destination", u.destination)?;
        positive("uav.radius", u.radius, limits::RADIUS)?;
        if let Some(h) = u.heading
            && !h.is_finite()
        {
            return Err(ScenarioError::field(
                "uav.heading",
                format!("must be finite, got {h}"),
            ));
        }

        if self.nodes.len() > limits::NODES {
            return Err(ScenarioError::field(
                "nodes",
                format!("at most {} nodes, got {}", limits::NODES, self.nodes.len()),
            ));
        }
        // Field paths are formatted only for an error ([`FieldPath`]): validation runs for
        // every mission `World::new` flies, and eager paths were most of its cost.
        for (i, n) in self.nodes.iter().enumerate() {
            let path = FieldPath::new("nodes", i, "position");
            finite_point(path, n.position)?;
            if !self.area.contains(n.position) {
                return Err(ScenarioError::field(
                    path.to_string(),
                    format!("{:?} lies outside the area", n.position.to_array()),
                ));
            }
            positive(FieldPath::new("nodes", i, "data"), n.data, limits::DATA)?;
        }

        if self.others.len() > limits::OTHERS {
            return Err(ScenarioError::field(
                "others",
                format!(
                    "at most {} other UAVs, got {}",
                    limits::OTHERS,
                    self.others.len()
                ),
            ));
        }
        for (i, o) in self.others.iter().enumerate() {
            let path = |field| FieldPath::new("others", i, field);
            self.free_point(path("start"), o.start)?;
            self.free_point(path("destination"), o.destination)?;
            positive(path("radius"), o.radius, limits::RADIUS)?;
            if !o.preferred_speed.is_finite() || o.preferred_speed < 0.0 || o.preferred_speed > 1e3
            {
                return Err(ScenarioError::field(
                    path("preferred_speed").to_string(),
                    format!("must be in [0, 1000], got {}", o.preferred_speed),
                ));
            }
        }
        Ok(())
    }

    /// A finite point inside the area and outside every no-fly zone.
    fn free_point(&self, path: impl Display + Copy, p: Vec2) -> Result<(), ScenarioError> {
        finite_point(path, p)?;
        if !self.area.contains(p) {
            return Err(ScenarioError::field(
                path.to_string(),
                format!("{:?} lies outside the area", p.to_array()),
            ));
        }
        if let Some(i) = self.no_fly_zones.iter().position(|z| z.contains(p)) {
            return Err(ScenarioError::field(
                path.to_string(),
                format!("{:?} lies inside no_fly_zones[{i}]", p.to_array()),
            ));
        }
        Ok(())
    }

    /// Total data over all nodes.
    pub fn total_data(&self) -> f64 {
        self.nodes.iter().map(|n| n.data).sum()
    }
}

/// A field's path in a scenario file, `list[index].field`, formatted only when an error
/// names it.
#[derive(Clone, Copy, Debug)]
struct FieldPath {
    list: &'static str,
    index: usize,
    field: &'static str,
}

impl FieldPath {
    fn new(list: &'static str, index: usize, field: &'static str) -> Self {
        Self { list, index, field }
    }
}

impl Display for FieldPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}[{}].{}", self.list, self.index, self.field)
    }
}

fn finite_point(path: impl Display, p: Vec2) -> Result<(), ScenarioError> {
    if p.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::field(
            path.to_string(),
            format!("must be finite, got [{}, {}]", p.x, p.y),
        ))
    }
}

fn positive(path: impl Display, x: f64, max: f64) -> Result<(), ScenarioError> {
    if x.is_nan() {
        Err(ScenarioError::field(
            path.to_string(),
            "must be a number, got NaN",
        ))
    } else if x <= 0.0 {
        Err(ScenarioError::field(
            path.to_string(),
            format!("must be > 0, got {x}"),
        ))
    } else if x > max {
        Err(ScenarioError::field(
            path.to_string(),
            format!("must be at most {max}, got {x}"),
        ))
    } else {
        Ok(())
    }
}

/// serde_json appends " at line L column C"; the path already says where.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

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

    let n = rng.random_range(cfg.nodes.min..=cfg.nodes.max);
    let nodes = (0..n)
        .map(|_| NodeSpec {
            position: uniform_in(rng, &cfg.area),
            data: uniform(rng, cfg.data.min, cfg.data.max),
        })
        .collect();

    let j = rng.random_range(cfg.others.min..=cfg.others.max);
    let others = generate_others(cfg, start, j as usize, rng)?;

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
/// starts clear of `typical_start` and of each other.
pub fn generate_others(
    cfg: &GeneratorConfig,
    typical_start: Vec2,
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
                && (p - typical_start).length() >= cfg.clear_start_radius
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

/// A test fixture: a mission over the 100 × 100 area with no zones, nodes or other UAVs, the
/// UAV at `start` (heading towards `destination`, the generator's default) with radius 1.
#[cfg(test)]
pub(crate) fn open_scenario(start: Vec2, destination: Vec2) -> Scenario {
    Scenario {
        version: VERSION,
        seed: 1,
        area: Rect::new(Vec2::ZERO, Vec2::splat(100.0)),
        altitude: 50.0,
        deadline_s: 100.0,
        snr_threshold_db: -5.0,
        no_fly_zones: vec![],
        uav: UavSpec {
            start,
            heading: None,
            destination,
            radius: 1.0,
        },
        nodes: vec![],
        others: vec![],
    }
}

#[cfg(test)]
mod tests;
