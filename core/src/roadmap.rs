//! A visibility roadmap around the no-fly zones for the other UAVs' preferred velocities.
//!
//! ORCA is local: an agent whose straight line to its goal crosses a polygon stops at the
//! polygon's face and stays there (the RVO2 library does exactly this; its own examples pair
//! ORCA with a roadmap for that reason). The roadmap's nodes sit just outside the zones'
//! convex corners; an other UAV follows the shortest visible path of nodes to its destination,
//! and ORCA still does all the avoiding. Built once per world (zones are static); a path is
//! planned only when a destination is drawn.

use crate::geometry::{Rect, Vec2, Zone, dist_sq_point_segment};
use crate::orca::surely_beyond;
use crate::scratch::Scratch;

/// Roadmap nodes outside the zones' convex corners and their mutual visibility.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Roadmap {
    polygons: Vec<Vec<Vec2>>,
    /// Each polygon's bounding box (min, max): segments far from it skip its edges.
    boxes: Vec<(Vec2, Vec2)>,
    nodes: Vec<Vec2>,
    /// visible[i * n + j]: node i sees node j.
    visible: Vec<bool>,
    clearance: f64,
}

impl Roadmap {
    /// Builds the roadmap for `zones` inside `area`; nodes keep `clearance` from both edges
    /// of their corner, and a path is visible when it keeps 0.9 × `clearance` from every zone.
    pub fn new(zones: &[Zone], area: &Rect, clearance: f64) -> Self {
        let polygons: Vec<Vec<Vec2>> = zones.iter().map(|z| z.vertices()).collect();
        let mut nodes = Vec::new();
        for poly in &polygons {
            let n = poly.len();
            for i in 0..n {
                let (prev, v, next) = (poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]);
                let u_in = (v - prev).normalize();
                let u_out = (next - v).normalize();
                // Counter-clockwise: convex where the turn is to the left.
                if crate::geometry::det(u_in, u_out) <= 0.0 {
                    continue;
                }
                let bisector = (u_in - u_out).normalize();
                // Distance along the bisector that keeps `clearance` from both edges.
                let half_sin = (u_in.perp_dot(bisector)).abs().max(1.0 / 3.0);
                let p = v + bisector * (clearance / half_sin);
                if area.contains(p) && !zones.iter().any(|z| z.contains(p)) {
                    nodes.push(p);
                }
            }
        }
        let boxes = polygons
            .iter()
            .map(|poly| {
                let far = Vec2::splat(f64::INFINITY);
                poly.iter()
                    .fold((far, -far), |(lo, hi), &v| (lo.min(v), hi.max(v)))
            })
            .collect();
        let mut map = Self {
            boxes,
            polygons,
            nodes,
            visible: Vec::new(),
            clearance,
        };
        let n = map.nodes.len();
        map.visible = vec![false; n * n];
        for i in 0..n {
            for j in (i + 1)..n {
                let v = map.is_visible(map.nodes[i], map.nodes[j]);
                map.visible[i * n + j] = v;
                map.visible[j * n + i] = v;
            }
        }
        map
    }

    /// The roadmap's nodes.
    pub fn nodes(&self) -> &[Vec2] {
        &self.nodes
    }

    /// Distance from `p` to the nearest zone boundary (∞ without zones).
    pub fn distance_to_zones(&self, p: Vec2) -> f64 {
        let mut d2 = f64::INFINITY;
        for poly in &self.polygons {
            let n = poly.len();
            for i in 0..n {
                d2 = d2.min(dist_sq_point_segment(poly[i], poly[(i + 1) % n], p));
            }
        }
        d2.sqrt()
    }

    /// Whether the segment a–b keeps 0.9 × clearance from every zone.
    pub fn is_visible(&self, a: Vec2, b: Vec2) -> bool {
        self.is_visible_with(a, b, self.path_clearance())
    }

    /// Whether the segment a–b keeps `clearance` from every zone.
    pub fn is_visible_with(&self, a: Vec2, b: Vec2, clearance: f64) -> bool {
        let c2 = clearance * clearance;
        let (lo, hi) = (a.min(b), a.max(b));
        self.polygons
            .iter()
            .zip(&self.boxes)
            .all(|(poly, (min, max))| {
                // Boxes apart by more than the clearance: every edge is far enough.
                let gap = (*min - hi).max(lo - *max).max(Vec2::ZERO);
                if surely_beyond(gap.length_squared(), c2) {
                    return true;
                }
                let n = poly.len();
                (0..n).all(|i| segment_dist_sq(a, b, poly[i], poly[(i + 1) % n]) >= c2)
            })
    }

    /// The shortest path from `from` to `goal` through visible nodes, as the list of points to
    /// fly to (ending with `goal`). When the goal is directly visible, or no path exists, the
    /// list is just `[goal]`.
    pub fn plan(&self, from: Vec2, goal: Vec2) -> Vec<Vec2> {
        self.plan_with(from, goal, self.path_clearance())
    }

    /// [`Roadmap::plan`], where the first leg (from `from`) needs to keep only
    /// `first_clearance` from the zones: a flier that has come closer to a zone than the
    /// roadmap's clearance still finds its way out along the roadmap.
    pub fn plan_with(&self, from: Vec2, goal: Vec2, first_clearance: f64) -> Vec<Vec2> {
        let mut path = Vec::new();
        self.plan_into(
            from,
            goal,
            first_clearance,
            &mut PlanScratch::default(),
            &mut path,
        );
        path
    }

    /// The clearance a path's legs keep from the zones, 0.9 × the nodes' ([`Roadmap::new`]):
    /// what [`Roadmap::plan`] asks of the first leg too.
    pub fn path_clearance(&self) -> f64 {
        0.9 * self.clearance
    }

    /// [`Roadmap::plan_with`] into `path` (cleared first), with the search's buffers in
    /// `scratch`: the same path, without allocating once the buffers have grown.
    pub fn plan_into(
        &self,
        from: Vec2,
        goal: Vec2,
        first_clearance: f64,
        scratch: &mut PlanScratch,
        path: &mut Vec<Vec2>,
    ) {
        path.clear();
        if self.nodes.is_empty() || self.is_visible_with(from, goal, first_clearance) {
            path.push(goal);
            return;
        }
        let n = self.nodes.len();
        // Dijkstra from the goal over the nodes (n is small: O(n²)).
        let PlanScratch { dist, next, done } = scratch;
        dist.clear();
        dist.extend(self.nodes.iter().map(|&v| {
            if self.is_visible(v, goal) {
                (goal - v).length()
            } else {
                f64::INFINITY
            }
        }));
        next.clear();
        next.resize(n, None);
        done.clear();
        done.resize(n, false);
        for _ in 0..n {
            let Some(u) = (0..n)
                .filter(|&i| !done[i] && dist[i].is_finite())
                .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
            else {
                break;
            };
            done[u] = true;
            for v in 0..n {
                if !done[v] && self.visible[u * n + v] {
                    let d = dist[u] + (self.nodes[u] - self.nodes[v]).length();
                    if d < dist[v] {
                        dist[v] = d;
                        next[v] = Some(u);
                    }
                }
            }
        }
        let Some(mut i) = self.first_node(from, dist, first_clearance) else {
            path.push(goal);
            return;
        };
        path.push(self.nodes[i]);
        while let Some(j) = next[i] {
            path.push(self.nodes[j]);
            i = j;
        }
        path.push(goal);
    }

    /// The node to fly to first from `from`, given each node's distance `dist` to the goal
    /// along the roadmap: the cheapest path (`|from − node| + dist`, by `total_cmp`) among the
    /// finite nodes that `from` sees keeping `clearance`, ties to the lowest index. A node that
    /// costs no less than the best seen so far cannot be it, so its visibility (most of a
    /// plan's cost) is not tested.
    fn first_node(&self, from: Vec2, dist: &[f64], clearance: f64) -> Option<usize> {
        let mut first: Option<(usize, f64)> = None;
        for (i, (&node, &d)) in self.nodes.iter().zip(dist).enumerate() {
            if !d.is_finite() {
                continue;
            }
            let cost = (from - node).length() + d;
            let cheaper = first.is_none_or(|(_, best)| cost.total_cmp(&best).is_lt());
            if cheaper && self.is_visible_with(from, node, clearance) {
                first = Some((i, cost));
            }
        }
        first.map(|(i, _)| i)
    }
}

/// The buffers of a [`Roadmap::plan_into`] search, kept from one plan to the next.
#[derive(Clone, Debug, Default)]
pub struct PlanScratch {
    /// Each node's distance to the goal along the roadmap.
    dist: Scratch<f64>,
    /// Each node's next node towards the goal.
    next: Scratch<Option<usize>>,
    /// The nodes settled.
    done: Scratch<bool>,
}

/// Length of the polyline from `from` through `path`.
pub fn path_length(from: Vec2, path: &[Vec2]) -> f64 {
    let mut at = from;
    let mut len = 0.0;
    for p in path {
        len += (*p - at).length();
        at = *p;
    }
    len
}

/// Squared distance between segments a–b and c–d.
fn segment_dist_sq(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    let cross = |o: Vec2, p: Vec2, q: Vec2| crate::geometry::det(p - o, q - o);
    let (d1, d2, d3, d4) = (
        cross(a, b, c),
        cross(a, b, d),
        cross(c, d, a),
        cross(c, d, b),
    );
    if ((d1 > 0.0) != (d2 > 0.0))
        && ((d3 > 0.0) != (d4 > 0.0))
        && d1 != 0.0
        && d2 != 0.0
        && d3 != 0.0
        && d4 != 0.0
    {
        return 0.0;
    }
    dist_sq_point_segment(c, d, a)
        .min(dist_sq_point_segment(c, d, b))
        .min(dist_sq_point_segment(a, b, c))
        .min(dist_sq_point_segment(a, b, d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::default_no_fly_zones;

    fn area() -> Rect {
        Rect::new(Vec2::ZERO, Vec2::splat(100.0))
    }

    #[test]
    fn nodes_sit_outside_convex_corners() {
        let map = Roadmap::new(&default_no_fly_zones(), &area(), 2.5);
        assert_eq!(map.nodes().len(), 8);
        // The corner (30, 55) of the first zone gets a node at (27.5, 52.5).
        assert!(
            map.nodes()
                .iter()
                .any(|p| (*p - Vec2::new(27.5, 52.5)).length() < 1e-9)
        );
    }

    #[test]
    fn a_direct_path_needs_no_detour() {
        let map = Roadmap::new(&default_no_fly_zones(), &area(), 2.5);
        assert_eq!(
            map.plan(Vec2::new(5.0, 5.0), Vec2::new(95.0, 95.0)),
            vec![Vec2::new(95.0, 95.0)]
        );
    }

    #[test]
    fn a_blocked_path_goes_around_the_zone() {
        let map = Roadmap::new(&default_no_fly_zones(), &area(), 2.5);
        // From left of the first zone to its right, straight through it.
        let path = map.plan(Vec2::new(20.0, 65.0), Vec2::new(55.0, 65.0));
        assert!(path.len() == 3, "{path:?}");
        assert_eq!(*path.last().unwrap(), Vec2::new(55.0, 65.0));
        let mut at = Vec2::new(20.0, 65.0);
        for p in &path {
            assert!(map.is_visible(at, *p), "{at} → {p}");
            at = *p;
        }
        // Either over the top (y = 77.5) or under the bottom (y = 52.5), whichever is shorter:
        // the start and goal are at y = 65, 10 from the top and 10 from the bottom; equal.
        assert!(path[0].y == 77.5 || path[0].y == 52.5);
    }

    #[test]
    fn segment_distance_cases() {
        let o = Vec2::ZERO;
        assert_eq!(
            segment_dist_sq(
                o,
                Vec2::new(2.0, 0.0),
                Vec2::new(1.0, -1.0),
                Vec2::new(1.0, 1.0)
            ),
            0.0
        );
        assert!(
            (segment_dist_sq(
                o,
                Vec2::new(2.0, 0.0),
                Vec2::new(0.0, 3.0),
                Vec2::new(2.0, 3.0)
            ) - 9.0)
                .abs()
                < 1e-12
        );
        assert!(
            (segment_dist_sq(
                o,
                Vec2::new(1.0, 0.0),
                Vec2::new(2.0, 1.0),
                Vec2::new(2.0, 5.0)
            ) - 2.0)
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn the_first_node_is_the_cheapest_visible_one_ties_to_the_lowest_index() {
        // Against the plain rule (test every finite node's visibility, then the minimum by
        // `total_cmp`, the first of equals), from random points with random distances to the
        // goal, some infinite, some pairs made to cost the same.
        use rand::RngExt;
        let map = Roadmap::new(&default_no_fly_zones(), &area(), 2.5);
        let n = map.nodes().len();
        let mut rng = crate::rng::stream(8, 0);
        let (mut ties, mut found) = (0, 0);
        for case in 0..5000 {
            let from = Vec2::new(rng.random_range(0.0..100.0), rng.random_range(0.0..100.0));
            let clearance: f64 = rng.random_range(0.0..4.0);
            let mut dist: Vec<f64> = (0..n)
                .map(|_| match rng.random_range(0..5) {
                    0 => f64::INFINITY,
                    _ => rng.random_range(0.0..150.0),
                })
                .collect();
            if case % 2 == 0 {
                // Two nodes whose paths cost the same x, less than most (where the rounding
                // allows).
                let i = rng.random_range(0..n);
                let j = (i + rng.random_range(1..n)) % n;
                let far = (from - map.nodes[i])
                    .length()
                    .max((from - map.nodes[j]).length());
                let x = far + rng.random_range(0.0..5.0);
                dist[i] = x - (from - map.nodes[i]).length();
                dist[j] = x - (from - map.nodes[j]).length();
            }
            let cost = |i: usize| (from - map.nodes[i]).length() + dist[i];
            let want = (0..n)
                .filter(|&i| {
                    dist[i].is_finite() && map.is_visible_with(from, map.nodes[i], clearance)
                })
                .min_by(|&a, &b| cost(a).total_cmp(&cost(b)));
            assert_eq!(map.first_node(from, &dist, clearance), want, "case {case}");
            found += usize::from(want.is_some());
            if let Some(w) = want {
                ties += usize::from((0..n).any(|i| {
                    i != w
                        && dist[i].is_finite()
                        && cost(i) == cost(w)
                        && map.is_visible_with(from, map.nodes[i], clearance)
                }));
            }
        }
        assert!(found > 2500, "only {found} cases with a first node");
        assert!(ties > 200, "only {ties} ties");
    }

    #[test]
    fn plans_into_reused_buffers_match_fresh_ones() {
        // One scratch and one path kept across queries and across two maps of different sizes
        // (stale distances, links and settled flags of a larger map must not leak into a
        // smaller one's search) give the paths of fresh buffers.
        use rand::RngExt;
        let mut zones = default_no_fly_zones();
        let small = Roadmap::new(&zones, &area(), 2.5);
        zones.push(Zone::Rect(Rect::new(
            Vec2::new(10.0, 25.0),
            Vec2::new(25.0, 35.0),
        )));
        zones.push(Zone::Rect(Rect::new(
            Vec2::new(55.0, 70.0),
            Vec2::new(80.0, 80.0),
        )));
        let large = Roadmap::new(&zones, &area(), 2.5);
        assert!(large.nodes().len() > small.nodes().len());
        let mut rng = crate::rng::stream(9, 0);
        let (mut scratch, mut path) = (PlanScratch::default(), vec![Vec2::splat(-1.0); 7]);
        let mut detours = 0;
        for case in 0..4000 {
            let map = if rng.random_range(0..2) == 0 {
                &small
            } else {
                &large
            };
            let mut point =
                || Vec2::new(rng.random_range(0.0..100.0), rng.random_range(0.0..100.0));
            let (from, goal) = (point(), point());
            let first: f64 = rng.random_range(0.0..3.0);
            map.plan_into(from, goal, first, &mut scratch, &mut path);
            assert_eq!(path, map.plan_with(from, goal, first), "case {case}");
            assert_eq!(path.last(), Some(&goal));
            detours += usize::from(path.len() > 1);
        }
        assert!(detours > 500, "only {detours} detours");
    }

    #[test]
    fn skipping_far_zones_sees_what_every_edge_would() {
        // The bounding-box test must never change a visibility: compare edge by edge.
        use rand::RngExt;
        let map = Roadmap::new(&default_no_fly_zones(), &area(), 3.0);
        let mut rng = crate::rng::stream(6, 0);
        for _ in 0..5000 {
            let mut point =
                || Vec2::new(rng.random_range(0.0..100.0), rng.random_range(0.0..100.0));
            let (a, b) = (point(), point());
            let c: f64 = rng.random_range(0.0..6.0);
            let want = map.polygons.iter().all(|poly| {
                let n = poly.len();
                (0..n).all(|i| segment_dist_sq(a, b, poly[i], poly[(i + 1) % n]) >= c * c)
            });
            assert_eq!(map.is_visible_with(a, b, c), want, "{a} → {b} keeping {c}");
        }
    }
}
