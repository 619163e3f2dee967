//! Plane geometry: vectors, rectangles, polygons, no-fly zones, the closest approach of two
//! moving discs and ray casts. All in f64; only `sqrt` (exact in IEEE 754) and `libm` are used,
//! so results are identical on every target.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

mod units;
pub use units::units;

/// A 2-D vector (positions in area units, velocities in units per second).
pub type Vec2 = glam::DVec2;

/// `det(a, b) = a.x·b.y − a.y·b.x`, the z-component of the cross product.
#[inline]
pub fn det(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Unit vector at angle `theta` (radians), through `libm` for portability: the bits of
/// `(libm::cos(θ), libm::sin(θ))` (tested), with one argument reduction for both
/// (`libm::sincos` runs the same kernels). Below |θ| = 2⁻²⁶ `sin` returns θ itself where
/// `sincos` evaluates its polynomial, so there the two are called apart.
#[inline]
pub fn unit(theta: f64) -> Vec2 {
    if theta.abs() < SINCOS_AGREES_FROM {
        return Vec2::new(libm::cos(theta), libm::sin(theta));
    }
    let (s, c) = libm::sincos(theta);
    Vec2::new(c, s)
}

/// 2⁻²⁶: from here up `libm::sincos` gives the bits of `libm::sin` and `libm::cos`.
const SINCOS_AGREES_FROM: f64 = 1.0 / 67_108_864.0;

/// Angle of `v` in (-π, π], through `libm`.
#[inline]
pub fn angle_of(v: Vec2) -> f64 {
    libm::atan2(v.y, v.x)
}

/// Wraps an angle to (-π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * PI;
    let mut r = a - two_pi * libm::floor((a + PI) / two_pi);
    // r is in [-π, π); map -π to π so the interval is (-π, π].
    if r <= -PI {
        r += two_pi;
    }
    r
}

/// Rotates `v` into a frame whose x-axis has angle `theta` (the paper's coordinate transition:
/// x̃ = x cos θ + y sin θ, ỹ = y cos θ − x sin θ), given `cos θ` and `sin θ`.
#[inline]
pub fn to_frame(v: Vec2, cos_t: f64, sin_t: f64) -> Vec2 {
    Vec2::new(v.x * cos_t + v.y * sin_t, v.y * cos_t - v.x * sin_t)
}

/// Squared distance from `p` to the segment `a`–`b`.
pub fn dist_sq_point_segment(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    let ab = b - a;
    let len_sq = ab.length_squared();
    if len_sq == 0.0 {
        return (p - a).length_squared();
    }
    let r = (p - a).dot(ab) / len_sq;
    if r < 0.0 {
        (p - a).length_squared()
    } else if r > 1.0 {
        (p - b).length_squared()
    } else {
        (p - (a + r * ab)).length_squared()
    }
}

/// Closest approach of two points moving linearly: relative position `rel_pos` at time 0,
/// constant relative velocity `rel_vel`, over `[0, duration]`. Returns `(distance, time)`.
pub fn closest_approach(rel_pos: Vec2, rel_vel: Vec2, duration: f64) -> (f64, f64) {
    let w2 = rel_vel.length_squared();
    let t = if w2 > 0.0 {
        (-rel_pos.dot(rel_vel) / w2).clamp(0.0, duration.max(0.0))
    } else {
        0.0
    };
    ((rel_pos + t * rel_vel).length(), t)
}

/// Smallest distance over `[0, duration]` between a point moving at `other_vel` (relative
/// position `rel_pos` at time 0) and one flying at `own_vel` until `stop_at` and hovering
/// from then on: the typical UAV's step when it arrives part way (the world's clearance, the
/// shield's).
pub fn closest_approach_stopping(
    rel_pos: Vec2,
    other_vel: Vec2,
    own_vel: Vec2,
    stop_at: f64,
    duration: f64,
) -> f64 {
    let split = stop_at.clamp(0.0, duration);
    let (mut d, _) = closest_approach(rel_pos, other_vel - own_vel, split);
    if split < duration {
        let rel_split = rel_pos + (other_vel - own_vel) * split;
        let (hovering, _) = closest_approach(rel_split, other_vel, duration - split);
        d = d.min(hovering);
    }
    d
}

/// Smallest distance over `[0, duration]` between two points that each move at a velocity
/// until a stop time and hover from then on, `(velocity, stop_at)` for `a` and `b`, with
/// `rel_pos` b's position less a's at time 0: two team mates' step ([`closest_approach_stopping`]
/// is the case where one never stops).
pub fn closest_approach_both_stopping(
    rel_pos: Vec2,
    a: (Vec2, f64),
    b: (Vec2, f64),
    duration: f64,
) -> f64 {
    let ((va, stop_a), (vb, stop_b)) = (a, b);
    let first = stop_a.min(stop_b).clamp(0.0, duration);
    let second = stop_a.max(stop_b).clamp(0.0, duration);
    let (mut d, _) = closest_approach(rel_pos, vb - va, first);
    let mut rel = rel_pos + (vb - va) * first;
    if first < second {
        // One hovers, the other moves on.
        let rel_vel = if stop_a <= stop_b { vb } else { -va };
        d = d.min(closest_approach(rel, rel_vel, second - first).0);
        rel += rel_vel * (second - first);
    }
    if second < duration {
        d = d.min(rel.length());
    }
    d
}

/// First time in `[0, duration]` at which `p0 + t·v` is within `radius` of `target`, if any.
pub fn first_time_within(
    p0: Vec2,
    v: Vec2,
    target: Vec2,
    radius: f64,
    duration: f64,
) -> Option<f64> {
    let d = p0 - target;
    let c = d.length_squared() - radius * radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    let a = v.length_squared();
    if a == 0.0 {
        return None;
    }
    let b = d.dot(v);
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    // Smaller root of a t² + 2 b t + c = 0.
    let t = (-b - disc.sqrt()) / a;
    (t >= 0.0 && t <= duration).then_some(t)
}

/// Distance along the ray `origin + t·dir` (`dir` a unit vector) to the segment `a`–`b`.
pub fn ray_segment(origin: Vec2, dir: Vec2, a: Vec2, b: Vec2) -> Option<f64> {
    let e = b - a;
    let denom = det(dir, e);
    if denom.abs() < 1e-12 {
        return None;
    }
    let ao = a - origin;
    let t = det(ao, e) / denom;
    let s = det(ao, dir) / denom;
    (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
}

/// Serde for a point as the JSON array `[x, y]`, with errors that say what was wrong (an array
/// of the wrong length is a data error naming the field, not a syntax error).
pub mod point {
    use super::Vec2;
    use serde::de::{Error, IgnoredAny, SeqAccess, Visitor};
    use serde::{Deserializer, Serialize, Serializer};

    /// Writes `[x, y]`.
    pub fn serialize<S: Serializer>(v: &Vec2, s: S) -> Result<S::Ok, S::Error> {
        [v.x, v.y].serialize(s)
    }

    /// Reads `[x, y]`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec2, D::Error> {
        d.deserialize_seq(PointVisitor)
    }

    struct PointVisitor;

    impl<'de> Visitor<'de> for PointVisitor {
        type Value = Vec2;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a point [x, y]")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec2, A::Error> {
            let x: f64 = seq
                .next_element()?
                .ok_or_else(|| A::Error::invalid_length(0, &self))?;
            let y: f64 = seq
                .next_element()?
                .ok_or_else(|| A::Error::invalid_length(1, &self))?;
            let mut n = 2;
            while seq.next_element::<IgnoredAny>()?.is_some() {
                n += 1;
            }
            if n > 2 {
                return Err(A::Error::invalid_length(n, &self));
            }
            Ok(Vec2::new(x, y))
        }
    }
}

/// A point that (de)serialises as `[x, y]` through [`point`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point(#[serde(with = "point")] pub Vec2);

/// An axis-aligned rectangle `[min.x, max.x] × [min.y, max.y]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    /// Lower-left corner.
    #[serde(with = "point")]
    pub min: Vec2,
    /// Upper-right corner.
    #[serde(with = "point")]
    pub max: Vec2,
}

impl Rect {
    /// A rectangle from its corners.
    pub const fn new(min: Vec2, max: Vec2) -> Self {
        Self { min, max }
    }

    /// Whether `p` lies in the closed rectangle.
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Width and height.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// Corners in counter-clockwise order, starting at `min`.
    pub fn corners(&self) -> [Vec2; 4] {
        [
            self.min,
            Vec2::new(self.max.x, self.min.y),
            self.max,
            Vec2::new(self.min.x, self.max.y),
        ]
    }

    /// Distance from an inside point along the unit ray `dir` to the rectangle's boundary; 0 if
    /// the point is outside.
    pub fn exit_distance(&self, origin: Vec2, dir: Vec2) -> f64 {
        if !self.contains(origin) {
            return 0.0;
        }
        let mut t = f64::INFINITY;
        if dir.x > 0.0 {
            t = t.min((self.max.x - origin.x) / dir.x);
        } else if dir.x < 0.0 {
            t = t.min((self.min.x - origin.x) / dir.x);
        }
        if dir.y > 0.0 {
            t = t.min((self.max.y - origin.y) / dir.y);
        } else if dir.y < 0.0 {
            t = t.min((self.min.y - origin.y) / dir.y);
        }
        t
    }
}

/// A simple polygon whose vertices run counter-clockwise (the constructor fixes the order).
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Vec<Vec2>,
}

/// Why a list of points is not a usable polygon.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    /// A coordinate is NaN or infinite.
    #[error("vertex {0} is not finite")]
    NotFinite(usize),
    /// The vertices enclose no area.
    #[error("encloses no area (collinear or repeated vertices)")]
    Degenerate,
    /// Two edges cross.
    #[error("edges {0} and {1} cross (the polygon must be simple)")]
    SelfIntersecting(usize, usize),
}

impl Polygon {
    /// Builds a simple polygon, reversing clockwise input to counter-clockwise.
    pub fn new(mut vertices: Vec<Vec2>) -> Result<Self, PolygonError> {
        let n = vertices.len();
        if n < 3 {
            return Err(PolygonError::TooFewVertices(n));
        }
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(PolygonError::NotFinite(i));
        }
        for i in 0..n {
            for j in (i + 1)..n {
                // Adjacent edges share a vertex; skip them.
                if j == i + 1 || (i == 0 && j == n - 1) {
                    continue;
                }
                if segments_cross(
                    vertices[i],
                    vertices[(i + 1) % n],
                    vertices[j],
                    vertices[(j + 1) % n],
                ) {
                    return Err(PolygonError::SelfIntersecting(i, j));
                }
            }
        }
        let area = signed_area(&vertices);
        if area.abs() < 1e-9 {
            return Err(PolygonError::Degenerate);
        }
        if area < 0.0 {
            vertices.reverse();
        }
        Ok(Self { vertices })
    }

    /// Vertices in counter-clockwise order.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// Whether `p` lies inside (crossing-number test).
    pub fn contains(&self, p: Vec2) -> bool {
        let v = &self.vertices;
        let mut inside = false;
        let mut j = v.len() - 1;
        for i in 0..v.len() {
            let (a, b) = (v[i], v[j]);
            if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
                inside = !inside;
            }
            j = i;
        }
        inside
    }
}

fn signed_area(v: &[Vec2]) -> f64 {
    let n = v.len();
    (0..n).map(|i| det(v[i], v[(i + 1) % n])).sum::<f64>() / 2.0
}

fn segments_cross(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let d1 = det(b - a, c - a);
    let d2 = det(b - a, d - a);
    let d3 = det(d - c, a - c);
    let d4 = det(d - c, b - c);
    ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
}

/// A no-fly zone: an axis-aligned rectangle or a simple polygon.
///
/// Its JSON form is the scenario file's: `{"min": [x, y], "max": [x, y]}` or
/// `{"polygon": [[x, y], ...]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ZoneSpec", into = "ZoneSpec")]
pub enum Zone {
    /// An axis-aligned rectangle.
    Rect(Rect),
    /// A simple polygon.
    Polygon(Polygon),
}

impl Zone {
    /// Whether `p` lies inside the zone.
    pub fn contains(&self, p: Vec2) -> bool {
        match self {
            Zone::Rect(r) => r.contains(p),
            Zone::Polygon(poly) => poly.contains(p),
        }
    }

    /// Boundary vertices in counter-clockwise order.
    pub fn vertices(&self) -> Vec<Vec2> {
        match self {
            Zone::Rect(r) => r.corners().to_vec(),
            Zone::Polygon(p) => p.vertices().to_vec(),
        }
    }

    /// Distance along the unit ray `dir` from `origin` to the zone's boundary (0 inside).
    pub fn ray_distance(&self, origin: Vec2, dir: Vec2) -> Option<f64> {
        if self.contains(origin) {
            return Some(0.0);
        }
        // The boundary without allocating (this runs for every ray of every observation).
        let corners;
        let v: &[Vec2] = match self {
            Zone::Rect(r) => {
                corners = r.corners();
                &corners
            }
            Zone::Polygon(p) => p.vertices(),
        };
        // Edge by edge in order, the last closing the boundary (no `% n`: an integer division
        // an edge where the closure is not inlined).
        v.iter()
            .zip(v.iter().skip(1).chain(v.first()))
            .filter_map(|(&a, &b)| ray_segment(origin, dir, a, b))
            .reduce(f64::min)
    }

    /// Bounding box.
    pub fn bounds(&self) -> Rect {
        match self {
            Zone::Rect(r) => *r,
            Zone::Polygon(p) => {
                let v = p.vertices();
                let min = v.iter().fold(Vec2::splat(f64::INFINITY), |m, p| m.min(*p));
                let max = v
                    .iter()
                    .fold(Vec2::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
                Rect::new(min, max)
            }
        }
    }

    /// The zone translated by `offset`.
    pub fn translated(&self, offset: Vec2) -> Zone {
        match self {
            Zone::Rect(r) => Zone::Rect(Rect::new(r.min + offset, r.max + offset)),
            Zone::Polygon(p) => Zone::Polygon(Polygon {
                vertices: p.vertices.iter().map(|v| *v + offset).collect(),
            }),
        }
    }
}

/// Wire form of a [`Zone`]: exactly one of `min`+`max` or `polygon`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZoneSpec {
    /// Lower-left corner of a rectangle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<Point>,
    /// Upper-right corner of a rectangle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<Point>,
    /// Vertices of a polygon.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<Point>>,
}

impl TryFrom<ZoneSpec> for Zone {
    type Error = String;
    fn try_from(spec: ZoneSpec) -> Result<Self, String> {
        match (spec.min, spec.max, spec.polygon) {
            (Some(Point(min)), Some(Point(max)), None) => {
                if !min.is_finite() || !max.is_finite() {
                    return Err("min/max: corners must be finite".into());
                }
                if min.x >= max.x || min.y >= max.y {
                    return Err(format!(
                        "min/max: min {:?} must be below and left of max {:?}",
                        min.to_array(),
                        max.to_array()
                    ));
                }
                Ok(Zone::Rect(Rect::new(min, max)))
            }
            (None, None, Some(points)) => Polygon::new(points.into_iter().map(|p| p.0).collect())
                .map(Zone::Polygon)
                .map_err(|e| format!("polygon: {e}")),
            (None, None, None) => {
                Err("give either `min` and `max` (a rectangle) or `polygon`".into())
            }
            (Some(_), None, None) | (None, Some(_), None) => {
                Err("a rectangle needs both `min` and `max`".into())
            }
            _ => Err("give either `min` and `max` or `polygon`, not both".into()),
        }
    }
}

impl From<Zone> for ZoneSpec {
    fn from(zone: Zone) -> Self {
        match zone {
            Zone::Rect(r) => ZoneSpec {
                min: Some(Point(r.min)),
                max: Some(Point(r.max)),
                polygon: None,
            },
            Zone::Polygon(p) => ZoneSpec {
                min: None,
                max: None,
                polygon: Some(p.vertices.iter().map(|v| Point(*v)).collect()),
            },
        }
    }
}

#[cfg(test)]
mod tests;
