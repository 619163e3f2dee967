//! The team planner's split of the nodes among the members (SPEC.md, "Teams": plans made
//! before take-off from the scenario, which every member knows, are allowed). Every member
//! computes the same split from the same facts, so they agree without talking, and each flies
//! the planner on its own share ([`PlannerConfig::split`]).
//!
//! A member's cost for a share is the hovering planner's estimate of its mission: its tour
//! from its start through the share's collection points to its destination (nearest
//! neighbour, then 2-opt, on zone-aware distances) at full speed, plus the share's data at the
//! best rate. The split starts from the sweep of a depot's vehicle routing (the nodes in the
//! order of their bearing from the members' mean start, cut into K runs of about equal data,
//! given to the members in the order of the bearings of their flights' midpoints), then moves single nodes and swaps
//! pairs between the member with the longest mission and the others while that shortens the
//! longest mission (ties: the total).

use super::{Planner, PlannerConfig};
use crate::geometry::{Vec2, angle_of};
use crate::world::World;

/// How many rounds of moves and swaps the split tries at most.
const MAX_ROUNDS: usize = 200;

/// The facts a split is computed from, indexed as sites: the members' starts (0..K), their
/// destinations (K..2K), the nodes' collection points (2K..2K + N).
struct Sites {
    k: usize,
    n: usize,
    /// Zone-aware distances between sites, row-major.
    d: Vec<f64>,
    /// Each node's data at the best rate, in s.
    link_s: Vec<f64>,
    speed: f64,
}

impl Sites {
    fn dist(&self, a: usize, b: usize) -> f64 {
        self.d[a * (2 * self.k + self.n) + b]
    }

    /// Member `m`'s estimated mission with the nodes `share` (node indices): the tour's
    /// length at full speed plus the data at the best rate.
    fn cost(&self, m: usize, share: &[usize]) -> f64 {
        let (start, dest) = (m, self.k + m);
        let site = |i: usize| 2 * self.k + i;
        let mut seq = Vec::with_capacity(share.len() + 2);
        seq.push(start);
        let mut left: Vec<usize> = share.iter().map(|&i| site(i)).collect();
        while !left.is_empty() {
            let at = *seq.last().expect("the tour starts at the start");
            let (k, _) = left
                .iter()
                .enumerate()
                .fold((0, f64::INFINITY), |best, (k, &j)| {
                    let dj = self.dist(at, j);
                    if dj < best.1 { (k, dj) } else { best }
                });
            seq.push(left.swap_remove(k));
        }
        seq.push(dest);
        for _ in 0..50 {
            let mut improved = false;
            for i in 1..seq.len().saturating_sub(2) {
                for j in (i + 1)..seq.len() - 1 {
                    let (a, b, c, e) = (seq[i - 1], seq[i], seq[j], seq[j + 1]);
                    let delta =
                        self.dist(a, c) + self.dist(b, e) - self.dist(a, b) - self.dist(c, e);
                    if delta < -1e-9 {
                        seq[i..=j].reverse();
                        improved = true;
                    }
                }
            }
            if !improved {
                break;
            }
        }
        let length: f64 = seq.windows(2).map(|w| self.dist(w[0], w[1])).sum();
        length / self.speed + share.iter().map(|&i| self.link_s[i]).sum::<f64>()
    }
}

/// The longest mission and the total of `costs`, the split's objective (lower is better).
fn objective(costs: &[f64]) -> (f64, f64) {
    (
        costs.iter().copied().fold(0.0, f64::max),
        costs.iter().sum(),
    )
}

fn better(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 < b.0 - 1e-9 || (a.0 <= b.0 + 1e-9 && a.1 < b.1 - 1e-9)
}

/// A changed split: its objective, each node's member and each member's cost.
type Candidate = ((f64, f64), Vec<usize>, Vec<f64>);

/// The member each node is given to, from the nodes' data at the start.
fn split(sites: &Sites, starts: &[Vec2], dests: &[Vec2], nodes: &[Vec2]) -> Vec<usize> {
    let (k, n) = (sites.k, sites.n);
    // The sweep: nodes and members by bearing from the mean start, nodes cut into K runs of
    // about equal data.
    let depot = starts.iter().fold(Vec2::ZERO, |s, p| s + *p) / k as f64;
    let bearing = |p: Vec2| angle_of(p - depot);
    let mut by_bearing: Vec<usize> = (0..n).collect();
    by_bearing.sort_by(|&a, &b| {
        bearing(nodes[a])
            .total_cmp(&bearing(nodes[b]))
            .then(a.cmp(&b))
    });
    let mut members: Vec<usize> = (0..k).collect();
    let aim = |m: usize| bearing(0.5 * (starts[m] + dests[m]));
    members.sort_by(|&a, &b| aim(a).total_cmp(&aim(b)).then(a.cmp(&b)));
    let total: f64 = sites.link_s.iter().sum();
    let mut owner = vec![0; n];
    let mut acc = 0.0;
    for &i in &by_bearing {
        let run = if total > 0.0 {
            ((acc + 0.5 * sites.link_s[i]) / total * k as f64) as usize
        } else {
            0
        };
        owner[i] = members[run.min(k - 1)];
        acc += sites.link_s[i];
    }
    // Moves and swaps out of the longest mission.
    let shares = |owner: &[usize]| -> Vec<Vec<usize>> {
        let mut s = vec![Vec::new(); k];
        for (i, &m) in owner.iter().enumerate() {
            s[m].push(i);
        }
        s
    };
    let mut costs: Vec<f64> = shares(&owner)
        .iter()
        .enumerate()
        .map(|(m, s)| sites.cost(m, s))
        .collect();
    for _ in 0..MAX_ROUNDS {
        let current = objective(&costs);
        let worst = (0..k)
            .max_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(b.cmp(&a)))
            .expect("a team has a member");
        // The best change found: its objective, owners and costs.
        let mut best: Option<Candidate> = None;
        let mine: Vec<usize> = (0..n).filter(|&i| owner[i] == worst).collect();
        let mut consider = |owner_try: Vec<usize>, changed: [usize; 2]| {
            let s = shares(&owner_try);
            let mut c = costs.clone();
            for m in changed {
                c[m] = sites.cost(m, &s[m]);
            }
            let o = objective(&c);
            if better(o, best.as_ref().map_or(current, |b| b.0)) {
                best = Some((o, owner_try, c));
            }
        };
        for &i in &mine {
            for m in (0..k).filter(|&m| m != worst) {
                let mut o = owner.clone();
                o[i] = m;
                consider(o, [worst, m]);
                for j in (0..n).filter(|&j| owner[j] == m) {
                    let mut o = owner.clone();
                    o[i] = m;
                    o[j] = worst;
                    consider(o, [worst, m]);
                }
            }
        }
        match best {
            Some((_, o, c)) => {
                owner = o;
                costs = c;
            }
            None => break,
        }
    }
    owner
}

impl Planner {
    /// The member each node goes to in `world`'s team (every member computes the same), from
    /// the collection points (`self.centres`) and the roadmap already built at reset.
    pub(super) fn team_split(&self, world: &World) -> Vec<usize> {
        let team = world.team();
        let k = team.len();
        let n = world.nodes().len();
        let starts: Vec<Vec2> = team.iter().map(|m| m.uav.position).collect();
        let dests: Vec<Vec2> = team.iter().map(|m| m.uav.destination).collect();
        let mut points = starts.clone();
        points.extend_from_slice(&dests);
        points.extend_from_slice(&self.centres);
        let m = points.len();
        let mut d = vec![0.0; m * m];
        for i in 0..m {
            for j in (i + 1)..m {
                let dij = self.distance(points[i], points[j]);
                d[i * m + j] = dij;
                d[j * m + i] = dij;
            }
        }
        let rate = world.radio().rate(0.0);
        let sites = Sites {
            k,
            n,
            d,
            link_s: world
                .nodes()
                .iter()
                .map(|node| {
                    if rate > 0.0 {
                        node.remaining / rate
                    } else {
                        0.0
                    }
                })
                .collect(),
            speed: team[0].uav.max_speed,
        };
        split(&sites, &starts, &dests, world.node_positions())
    }
}

/// The member each of `world`'s nodes goes to under the team planner's split (what
/// `planner-team` flies; the same for every member), computed from the world as it is (call it
/// at take-off); `None` for a team of one or a mission without nodes.
pub fn node_owners(world: &World) -> Option<Vec<usize>> {
    let cfg = PlannerConfig::team();
    if !splits(&cfg, world) {
        return None;
    }
    let mut planner = Planner::new(cfg);
    planner.prepare_map(world);
    Some(planner.team_split(world))
}

/// Whether `cfg` splits a team's nodes (and the team has more than one member).
pub(super) fn splits(cfg: &PlannerConfig, world: &World) -> bool {
    cfg.split && world.team().len() > 1 && !world.nodes().is_empty()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sites on a line of free space: distances are Euclidean.
    fn sites(starts: &[Vec2], dests: &[Vec2], nodes: &[Vec2], link_s: &[f64]) -> Sites {
        let mut points = starts.to_vec();
        points.extend_from_slice(dests);
        points.extend_from_slice(nodes);
        let m = points.len();
        let mut d = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                d[i * m + j] = (points[i] - points[j]).length();
            }
        }
        Sites {
            k: starts.len(),
            n: nodes.len(),
            d,
            link_s: link_s.to_vec(),
            speed: 5.0,
        }
    }

    /// `node_owners` is the split `planner-team` flies: each member skips exactly the nodes
    /// it does not own; a team of one has no split.
    #[test]
    fn node_owners_are_the_team_planners_split() {
        use crate::config::{EnvConfig, GeneratorConfig, Range};
        use crate::policy::Scored;
        let g = GeneratorConfig {
            team: Range::new(3, 3),
            nodes: Range::new(15, 15),
            ..GeneratorConfig::default()
        };
        let s = crate::scenario::generate(&g, &mut crate::rng::stream(5, 0)).unwrap();
        let mut world = World::new_team(&EnvConfig::default(), &s).unwrap();
        let owners = node_owners(&world).expect("a team of three splits");
        assert_eq!(owners.len(), 15);
        assert!((0..3).all(|m| owners.contains(&m)), "{owners:?}");
        for m in 0..3 {
            world.view_as(m);
            let mut p = Planner::new(PlannerConfig::team());
            Scored::reset(&mut p, &world);
            let mine: Vec<bool> = owners.iter().map(|&o| o == m).collect();
            let kept: Vec<bool> = p.skipped.iter().map(|&s| !s).collect();
            assert_eq!(kept, mine, "member {m}");
        }
        let one = GeneratorConfig::default();
        let s = crate::scenario::generate(&one, &mut crate::rng::stream(5, 1)).unwrap();
        assert_eq!(
            node_owners(&World::new_team(&EnvConfig::default(), &s).unwrap()),
            None
        );
    }

    #[test]
    fn a_members_cost_is_its_tour_at_full_speed_plus_its_links() {
        // Start (0, 0), destination (100, 0), nodes at (30, 40) and (70, 40): 50 + 40 + 50.
        let s = sites(
            &[Vec2::new(0.0, 0.0)],
            &[Vec2::new(100.0, 0.0)],
            &[Vec2::new(70.0, 40.0), Vec2::new(30.0, 40.0)],
            &[2.0, 3.0],
        );
        assert!((s.cost(0, &[0, 1]) - (140.0 / 5.0 + 5.0)).abs() < 1e-9);
        assert!((s.cost(0, &[]) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn two_members_take_a_side_each_and_the_split_is_balanced() {
        // Two members from (0, 50) to (100, 50); three nodes north, three south.
        let starts = [Vec2::new(0.0, 48.0), Vec2::new(0.0, 52.0)];
        let dests = [Vec2::new(100.0, 48.0), Vec2::new(100.0, 52.0)];
        let nodes: Vec<Vec2> = [20.0, 50.0, 80.0]
            .iter()
            .flat_map(|&x| [Vec2::new(x, 90.0), Vec2::new(x, 10.0)])
            .collect();
        let s = sites(&starts, &dests, &nodes, &[4.0; 6]);
        let owner = split(&s, &starts, &dests, &nodes);
        // One member has the north (y = 90), the other the south.
        let north: Vec<usize> = (0..6)
            .filter(|&i| nodes[i].y > 50.0)
            .map(|i| owner[i])
            .collect();
        let south: Vec<usize> = (0..6)
            .filter(|&i| nodes[i].y < 50.0)
            .map(|i| owner[i])
            .collect();
        assert!(north.iter().all(|&m| m == north[0]), "{owner:?}");
        assert!(south.iter().all(|&m| m == south[0]), "{owner:?}");
        assert_ne!(north[0], south[0]);
        // Better than any member flying everything.
        let shares: Vec<Vec<usize>> = (0..2)
            .map(|m| (0..6).filter(|&i| owner[i] == m).collect())
            .collect();
        let longest = objective(&[s.cost(0, &shares[0]), s.cost(1, &shares[1])]).0;
        let all: Vec<usize> = (0..6).collect();
        assert!(
            longest < 0.7 * s.cost(0, &all),
            "{longest} vs {}",
            s.cost(0, &all)
        );
    }

    #[test]
    fn moves_and_swaps_never_lengthen_the_longest_mission() {
        // The sweep's split against the split after the moves, on scattered nodes.
        let starts = [
            Vec2::new(5.0, 5.0),
            Vec2::new(9.0, 5.0),
            Vec2::new(5.0, 9.0),
        ];
        let dests = [
            Vec2::new(95.0, 95.0),
            Vec2::new(91.0, 95.0),
            Vec2::new(95.0, 91.0),
        ];
        let mut rng = crate::rng::stream(3, 0);
        use rand::RngExt;
        let nodes: Vec<Vec2> = (0..15)
            .map(|_| Vec2::new(rng.random_range(10.0..90.0), rng.random_range(10.0..90.0)))
            .collect();
        let link: Vec<f64> = (0..15).map(|_| rng.random_range(1.0..5.0)).collect();
        let s = sites(&starts, &dests, &nodes, &link);
        let owner = split(&s, &starts, &dests, &nodes);
        let cost = |owner: &[usize]| {
            let c: Vec<f64> = (0..3)
                .map(|m| s.cost(m, &(0..15).filter(|&i| owner[i] == m).collect::<Vec<_>>()))
                .collect();
            objective(&c)
        };
        // No single move out of the longest mission shortens it further.
        let (longest, _) = cost(&owner);
        for i in 0..15 {
            for m in 0..3 {
                let mut o = owner.clone();
                o[i] = m;
                assert!(cost(&o).0 >= longest - 1e-9, "moving node {i} to {m} helps");
            }
        }
        // Everyone has work, and the split is well balanced.
        assert!((0..3).all(|m| owner.contains(&m)), "{owner:?}");
        let all: Vec<usize> = (0..15).collect();
        assert!(
            longest < 0.6 * s.cost(0, &all),
            "{longest} vs {}",
            s.cost(0, &all)
        );
    }
}
