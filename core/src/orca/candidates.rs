//! Agent-neighbour candidates shared by the ORCA sub-steps of one world step.
//!
//! Within a step every agent stays within a known reach of where the step began (its speed
//! bound times the step's length). Two agents farther apart at the first sub-step than the
//! neighbour distance plus both reaches can be in no sub-step's neighbour list, so the
//! candidates are listed once per step (in index order, as the full scan visits them) and every
//! sub-step runs RVO2's own test on them alone: the same neighbours in the same order, hence
//! the same velocities bit for bit. A sub-step whose agents are not all within their reach
//! falls back to the full scan, so the result never depends on the reach being right.
//! (Obstacle edges are not listed: their query already skips far polygons by bounding box, and
//! listing edges per step cost more than it saved.)

use super::{AgentState, OrcaParams, surely_beyond};
use crate::geometry::Vec2;
use crate::scratch::Scratch;

/// Each moving agent's candidate agent neighbours for the sub-steps of one step (see the
/// module's documentation). Reusable: [`NeighborCandidates::plan`] overwrites it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NeighborCandidates {
    /// Every agent's position when the candidates were listed.
    origins: Scratch<Vec2>,
    /// Every agent's reach, squared.
    reach_sq: Scratch<f64>,
    /// Moving agents planned for.
    moving: usize,
    /// 64-bit words per row of `close`.
    words: usize,
    /// Per moving agent, `words` words: bit `j` set where agent `j` is a candidate.
    close: Scratch<u64>,
}

impl NeighborCandidates {
    /// No candidates: [`NeighborCandidates::covers`] holds for no agents but an empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Lists the candidates of `agents[..moving]` for sub-steps in which agent `i` stays within
    /// `reach[i]` of its position in `agents` (one reach per agent, moving or not).
    pub fn plan(
        &mut self,
        agents: &[AgentState],
        moving: usize,
        reach: &[f64],
        params: &OrcaParams,
    ) {
        debug_assert_eq!(reach.len(), agents.len());
        let n = agents.len();
        let moving = moving.min(n);
        self.origins.clear();
        self.origins.extend(agents.iter().map(|a| a.position));
        self.reach_sq.clear();
        self.reach_sq.extend(reach.iter().map(|r| r * r));
        self.moving = moving;
        self.words = n.div_ceil(64);
        self.close.clear();
        self.close.resize(moving * self.words, 0);
        if params.max_neighbors == 0 {
            return;
        }
        let words = self.words;
        // Each pair once (the test is symmetric), into both rows where both move.
        for i in 0..moving {
            let (pi, ri) = (self.origins[i], reach[i] + params.neighbor_dist);
            for (j, (&pj, &rj)) in self.origins.iter().zip(reach).enumerate().skip(i + 1) {
                let limit = ri + rj;
                let dist_sq = (pi - pj).length_squared();
                if !surely_beyond(dist_sq, limit * limit) {
                    self.close[i * words + j / 64] |= 1 << (j % 64);
                    if j < moving {
                        self.close[j * words + i / 64] |= 1 << (i % 64);
                    }
                }
            }
        }
    }

    /// Whether the candidates hold for `agents`: as many as were planned, each within its reach
    /// of where it was.
    pub fn covers(&self, agents: &[AgentState]) -> bool {
        agents.len() == self.origins.len()
            && agents
                .iter()
                .zip(&self.origins)
                .zip(&self.reach_sq)
                .all(|((a, &o), &r2)| (a.position - o).length_squared() <= r2)
    }

    /// Number of moving agents planned for.
    pub fn moving(&self) -> usize {
        self.moving
    }

    /// Moving agent `i`'s candidate neighbours, in index order.
    pub fn agents_of(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        let row = &self.close[i * self.words..(i + 1) * self.words];
        row.iter().enumerate().flat_map(|(w, &bits)| {
            let mut bits = bits;
            std::iter::from_fn(move || {
                (bits != 0).then(|| {
                    let j = w * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    j
                })
            })
        })
    }
}
