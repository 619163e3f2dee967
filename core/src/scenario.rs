//! The scenario file (SPEC.md, version 1): the one JSON schema shared by the CLI, the browser
//! app (import, export, share link) and the tests; its validation, with errors that name the
//! field and the reason; and the seeded random generator that follows the paper's
//! randomisation (IV-B).
//!
//! The types and the JSON form are here; the checks are in `scenario/validation.rs`
//! ([`Scenario::validate`]), the generator in `scenario/generator.rs` ([`generate`]).

use serde::{Deserialize, Serialize};

use crate::geometry::{Rect, Vec2, Zone};

mod file;
mod generator;
pub mod share;
mod validation;

pub use generator::{
    GenerateError, generate, generate_others, random_zones, sample_where, uniform, uniform_in,
};

/// The only scenario format version.
pub const VERSION: u32 = 1;

/// Hard limits that keep a hostile file from exhausting memory or time.
pub mod limits {
    /// Most no-fly zones.
    pub const ZONES: usize = 64;
    /// Most vertices of one polygon.
    pub const POLYGON_VERTICES: usize = 256;
    /// Most IoT nodes.
    pub const NODES: usize = crate::config::MAX_NODES;
    /// Most other UAVs.
    pub const OTHERS: usize = crate::config::MAX_OTHERS;
    /// Longest deadline in seconds.
    pub const DEADLINE_S: f64 = 10_000.0;
    /// Largest radius of any UAV.
    pub const RADIUS: f64 = 20.0;
    /// Largest data amount of a node.
    pub const DATA: f64 = 1e6;
    /// Largest extent of the area along an axis.
    pub const AREA: f64 = 1e6;
    /// Longest scenario text in bytes (a scenario at every other limit, pretty-printed, is
    /// smaller): a longer one is refused before it is parsed.
    pub const TEXT_BYTES: usize = 4 << 20;
}

/// A mission: the map, the typical UAV (and its team mates, if a team flies), the IoT nodes
/// and the other UAVs. Its file form is [`file::ScenarioFile`]: the team as `uav` (one UAV, the
/// paper's mission) or `uavs` (one to [`crate::radio::MAX_TEAM`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "file::ScenarioFile", into = "file::ScenarioFile")]
pub struct Scenario {
    /// Format version; must be 1.
    pub version: u32,
    /// Seed of the world's generator (other UAVs' new destinations, ORCA perturbation).
    /// Default 0.
    pub seed: u64,
    /// Area C. Default [0, 100] × [0, 100].
    pub area: Rect,
    /// Flight altitude H_V. Default 50.
    pub altitude: f64,
    /// Mission deadline T_t in seconds. Default 100.
    pub deadline_s: f64,
    /// SNR threshold T_s in dB. Default -5.
    pub snr_threshold_db: f64,
    /// No-fly zones. Default the two rectangles of SPEC.md.
    pub no_fly_zones: Vec<Zone>,
    /// The typical UAV: the team's first member.
    pub uav: UavSpec,
    /// Its team mates, members 2 to K (SPEC.md, "Teams"). None by default: the paper's one
    /// harvesting UAV.
    pub mates: Vec<UavSpec>,
    /// The IoT nodes.
    pub nodes: Vec<NodeSpec>,
    /// The other UAVs. Default none.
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
            path: crate::clip::clip(&path.into()),
            message: crate::clip::clip(&message.into()),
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
        if text.len() > limits::TEXT_BYTES {
            return Err(ScenarioError::field(
                "scenario",
                format!(
                    "is {} bytes long, more than the {} a scenario may have",
                    text.len(),
                    limits::TEXT_BYTES
                ),
            ));
        }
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
                    message: crate::clip::clip(&strip_position(&inner.to_string())),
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

    /// The team's members in order: the typical UAV, then its mates.
    pub fn members(&self) -> impl Iterator<Item = &UavSpec> + '_ {
        std::iter::once(&self.uav).chain(&self.mates)
    }

    /// Member `i` of the team (0: the typical UAV).
    ///
    /// # Panics
    /// If `i` is not below [`Scenario::team_size`].
    pub fn member(&self, i: usize) -> &UavSpec {
        if i == 0 {
            &self.uav
        } else {
            &self.mates[i - 1]
        }
    }

    /// The team's size K (1: the paper's mission).
    pub fn team_size(&self) -> usize {
        1 + self.mates.len()
    }

    /// Total data over all nodes.
    pub fn total_data(&self) -> f64 {
        self.nodes.iter().map(|n| n.data).sum()
    }
}

/// serde_json appends " at line L column C"; the path already says where.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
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
        mates: vec![],
        nodes: vec![],
        others: vec![],
    }
}

#[cfg(test)]
mod tests;
