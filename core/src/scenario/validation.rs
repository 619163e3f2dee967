//! A scenario's validation ([`Scenario::validate`]): every value checked, the error naming the
//! field and the reason.

use std::fmt::Display;

use super::{Scenario, ScenarioError, VERSION, limits};
use crate::geometry::{Vec2, Zone};

impl Scenario {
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

        let k = self.team_size();
        if k > crate::radio::MAX_TEAM {
            return Err(ScenarioError::field(
                "uavs",
                format!("at most {} UAVs in a team, got {k}", crate::radio::MAX_TEAM),
            ));
        }
        let team = k > 1;
        for (i, u) in self.members().enumerate() {
            let path = |field| MemberPath {
                team,
                index: i,
                field,
            };
            self.free_point(path("start"), u.start)?;
            self.free_point(path("destination"), u.destination)?;
            positive(path("radius"), u.radius, limits::RADIUS)?;
            if let Some(h) = u.heading
                && !h.is_finite()
            {
                return Err(ScenarioError::field(
                    path("heading").to_string(),
                    format!("must be finite, got {h}"),
                ));
            }
        }
        // Team mates start apart (touching at the start would be a collision before the
        // first step).
        for j in 1..k {
            let b = self.member(j);
            for i in 0..j {
                let a = self.member(i);
                let d = (b.start - a.start).length();
                if d <= a.radius + b.radius {
                    return Err(ScenarioError::field(
                        format!("uavs[{j}].start"),
                        format!(
                            "{:?} is {d:.2} from uavs[{i}]'s start, within their radii's sum {}",
                            b.start.to_array(),
                            a.radius + b.radius
                        ),
                    ));
                }
            }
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

/// A team member's field: `uav.field` for the paper's one UAV, `uavs[i].field` in a team.
#[derive(Clone, Copy, Debug)]
struct MemberPath {
    team: bool,
    index: usize,
    field: &'static str,
}

impl Display for MemberPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.team {
            write!(f, "uavs[{}].{}", self.index, self.field)
        } else {
            write!(f, "uav.{}", self.field)
        }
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
