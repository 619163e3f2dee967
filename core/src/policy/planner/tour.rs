//! The tour through the collection points: nearest neighbour, then 2-opt, on zone-aware
//! distances.

use super::Planner;
use crate::geometry::Vec2;

impl Planner {
    /// Nearest neighbour then 2-opt over the open path start → nodes → destination (the nodes
    /// not given up).
    pub(super) fn plan_order(&mut self, start: Vec2, destination: Vec2) {
        // The nodes to visit: all but those given up (a team's mates' shares).
        let nodes: Vec<usize> = (0..self.points.len())
            .filter(|&i| !self.skipped[i])
            .collect();
        let n = nodes.len();
        // Index 0 = start, 1..=n the nodes, n + 1 the destination.
        let mut sites = Vec::with_capacity(n + 2);
        sites.push(start);
        sites.extend(nodes.iter().map(|&i| self.points[i]));
        sites.push(destination);
        let m = sites.len();
        let mut d = vec![0.0; m * m];
        for i in 0..m {
            for j in (i + 1)..m {
                let dij = self.distance(sites[i], sites[j]);
                d[i * m + j] = dij;
                d[j * m + i] = dij;
            }
        }
        let mut seq = vec![0usize];
        let mut left: Vec<usize> = (1..=n).collect();
        while !left.is_empty() {
            let at = *seq.last().expect("the sequence starts with the start");
            let (k, _) = left
                .iter()
                .enumerate()
                .fold((0, f64::INFINITY), |best, (k, &j)| {
                    if d[at * m + j] < best.1 {
                        (k, d[at * m + j])
                    } else {
                        best
                    }
                });
            seq.push(left.remove(k));
        }
        seq.push(n + 1);
        if self.cfg.two_opt {
            for _ in 0..100 {
                let mut improved = false;
                for i in 1..seq.len() - 2 {
                    for k in (i + 1)..seq.len() - 1 {
                        let (a, b, c, e) = (seq[i - 1], seq[i], seq[k], seq[k + 1]);
                        let delta = d[a * m + c] + d[b * m + e] - d[a * m + b] - d[c * m + e];
                        if delta < -1e-9 {
                            seq[i..=k].reverse();
                            improved = true;
                        }
                    }
                }
                if !improved {
                    break;
                }
            }
        }
        self.order = seq[1..seq.len() - 1]
            .iter()
            .map(|&s| nodes[s - 1])
            .collect();
    }
}
