//! Static polygon obstacles in RVO2's representation: every vertex knows its successor, its
//! predecessor, the unit direction to its successor and whether it is convex. Polygons run
//! counter-clockwise, so the free space lies to the right of each edge.

use super::{dist_sq_to_box, surely_beyond};
use crate::geometry::{Vec2, det, dist_sq_point_segment};

/// One obstacle vertex (and the edge that starts at it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleVertex {
    /// Position of the vertex.
    pub point: Vec2,
    /// Unit direction from this vertex to the next.
    pub unit_dir: Vec2,
    /// Whether the polygon is convex at this vertex.
    pub is_convex: bool,
    /// Index of the next vertex of the same polygon.
    pub next: usize,
    /// Index of the previous vertex of the same polygon.
    pub prev: usize,
}

/// A set of polygon obstacles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Obstacles {
    vertices: Vec<ObstacleVertex>,
    /// Per polygon: its vertices' index range and bounding box (min, max), so that a query
    /// skips the polygons out of range without looking at their edges.
    polygons: Vec<(std::ops::Range<usize>, Vec2, Vec2)>,
}

/// RVO2's `leftOf(a, b, c)`: positive when `c` lies to the left of the line a→b.
#[inline]
pub fn left_of(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    det(a - c, b - a)
}

impl Obstacles {
    /// No obstacles.
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds the set from polygons given counter-clockwise.
    pub fn from_polygons<'a>(polygons: impl IntoIterator<Item = &'a [Vec2]>) -> Self {
        let mut set = Self::new();
        for p in polygons {
            set.add_polygon(p);
        }
        set
    }

    /// Adds a polygon (counter-clockwise vertices; two vertices make a line segment), as
    /// RVO2's `addObstacle` does.
    pub fn add_polygon(&mut self, vertices: &[Vec2]) {
        let n = vertices.len();
        if n < 2 {
            return;
        }
        let base = self.vertices.len();
        let (min, max) = vertices
            .iter()
            .fold((vertices[0], vertices[0]), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        self.polygons.push((base..base + n, min, max));
        for i in 0..n {
            let next = if i == n - 1 { 0 } else { i + 1 };
            let prev = if i == 0 { n - 1 } else { i - 1 };
            let is_convex = n == 2 || left_of(vertices[prev], vertices[i], vertices[next]) >= 0.0;
            self.vertices.push(ObstacleVertex {
                point: vertices[i],
                unit_dir: (vertices[next] - vertices[i]).normalize(),
                is_convex,
                next: base + next,
                prev: base + prev,
            });
        }
    }

    /// All vertices.
    pub fn vertices(&self) -> &[ObstacleVertex] {
        &self.vertices
    }

    /// Vertex `i`.
    pub fn vertex(&self, i: usize) -> &ObstacleVertex {
        &self.vertices[i]
    }

    /// Whether there are no obstacles.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The obstacle edges (by starting vertex) that an agent at `position` must consider:
    /// within `range_sq` and seen from their outer side, sorted by squared distance (stable),
    /// as RVO2's obstacle k-d tree query returns them.
    pub fn neighbors(&self, position: Vec2, range_sq: f64, out: &mut Vec<(f64, usize)>) {
        out.clear();
        for (range, min, max) in &self.polygons {
            if surely_beyond(dist_sq_to_box(position, *min, *max), range_sq) {
                continue;
            }
            for i in range.clone() {
                self.neighbor_edge(i, position, range_sq, out);
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
    }

    /// Adds edge `i` to `out` if [`Obstacles::neighbors`] would list it.
    #[inline]
    fn neighbor_edge(&self, i: usize, position: Vec2, range_sq: f64, out: &mut Vec<(f64, usize)>) {
        let v = &self.vertices[i];
        let next = self.vertices[v.next].point;
        let agent_left_of_line = left_of(v.point, next, position);
        if agent_left_of_line >= 0.0 {
            // The agent is inside (or on) this edge's side: RVO2 skips it.
            return;
        }
        let dist_sq_line =
            agent_left_of_line * agent_left_of_line / (next - v.point).length_squared();
        if dist_sq_line >= range_sq {
            return;
        }
        let dist_sq = dist_sq_point_segment(v.point, next, position);
        if dist_sq < range_sq {
            out.push((dist_sq, i));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_vertices_are_convex_and_linked() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let obs = Obstacles::from_polygons([&sq[..]]);
        assert!(obs.vertices().iter().all(|v| v.is_convex));
        assert_eq!(obs.vertex(3).next, 0);
        assert_eq!(obs.vertex(0).prev, 3);
        assert_eq!(obs.vertex(0).unit_dir, Vec2::X);
    }

    #[test]
    fn neighbours_are_outer_edges_in_range_sorted_by_distance() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let obs = Obstacles::from_polygons([&sq[..]]);
        let mut out = Vec::new();
        // Below the square only the bottom edge (0) faces the agent; the agent lies on the
        // inner side of the other three edges' lines, so they are skipped.
        obs.neighbors(Vec2::new(0.5, -2.0), 16.0, &mut out);
        assert_eq!(out.iter().map(|n| n.1).collect::<Vec<_>>(), vec![0]);
        assert!((out[0].0 - 4.0).abs() < 1e-12);
        // Diagonally outside the corner (1, 0): bottom and right edge, both 2 away (the
        // corner), ties kept in index order.
        obs.neighbors(Vec2::new(2.0, -1.0), 100.0, &mut out);
        assert_eq!(out, vec![(2.0, 0), (2.0, 1)]);
        // Beside the right edge only that edge faces the agent.
        obs.neighbors(Vec2::new(2.0, 0.5), 100.0, &mut out);
        assert_eq!(out, vec![(1.0, 1)]);
        // Out of range: nothing.
        obs.neighbors(Vec2::new(0.5, -20.0), 16.0, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn concave_vertex_is_detected() {
        // An L shape, counter-clockwise; the inner corner (1, 1) is concave.
        let l = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        let obs = Obstacles::from_polygons([&l[..]]);
        let convex: Vec<bool> = obs.vertices().iter().map(|v| v.is_convex).collect();
        assert_eq!(convex, vec![true, true, true, false, true, true]);
    }
}
