//! A team's metrics beyond the paper's (SPEC.md, "Teams"): the collision rate split into
//! team-mate collisions and collisions with the other UAVs, and each member's share of the
//! data. The team's SR, DR, CR and mission time (the last landing) are [`super::Tally`]'s.

use serde::{Deserialize, Serialize};

use super::wilson;
use crate::radio::MAX_TEAM;
use crate::trajectory::{MemberOutcome, Outcome};

/// Running counts of team missions; merge tallies from parallel workers with
/// [`TeamTally::merge`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TeamTally {
    /// Episodes counted.
    pub episodes: u64,
    /// Episodes in which two members touched.
    pub mate_collisions: u64,
    /// Episodes in which a member touched another UAV.
    pub other_collisions: u64,
    /// Σ team size.
    pub members: u64,
    /// Per member index: Σ its share of the data the team collected, over the episodes with
    /// that member in which the team collected any.
    pub share_sum: [f64; MAX_TEAM],
    /// Per member index: the episodes counted in `share_sum`.
    pub share_episodes: [u64; MAX_TEAM],
}

impl TeamTally {
    /// Counts one mission: its outcome and its members' (none or one for a single UAV, whose
    /// share is then all of the data).
    pub fn add(&mut self, o: &Outcome, members: &[MemberOutcome]) {
        self.episodes += 1;
        self.mate_collisions += o.collided_mate as u64;
        self.other_collisions += o.collided_uav as u64;
        self.members += members.len().max(1) as u64;
        if members.len() <= 1 {
            if o.collected > 0.0 {
                self.share_sum[0] += 1.0;
                self.share_episodes[0] += 1;
            }
            return;
        }
        let total: f64 = members.iter().map(|m| m.collected).sum();
        if total > 0.0 {
            for (i, m) in members.iter().enumerate().take(MAX_TEAM) {
                self.share_sum[i] += m.collected / total;
                self.share_episodes[i] += 1;
            }
        }
    }

    /// Adds another tally's counts.
    pub fn merge(&mut self, other: &TeamTally) {
        self.episodes += other.episodes;
        self.mate_collisions += other.mate_collisions;
        self.other_collisions += other.other_collisions;
        self.members += other.members;
        for i in 0..MAX_TEAM {
            self.share_sum[i] += other.share_sum[i];
            self.share_episodes[i] += other.share_episodes[i];
        }
    }

    /// The rates.
    pub fn summary(&self) -> TeamSummary {
        let n = self.episodes;
        let rate = |k: u64| if n > 0 { k as f64 / n as f64 } else { 0.0 };
        let member_share = self
            .share_sum
            .iter()
            .zip(&self.share_episodes)
            .take_while(|(_, k)| **k > 0)
            .map(|(s, k)| s / *k as f64)
            .collect();
        TeamSummary {
            mean_team_size: if n > 0 {
                self.members as f64 / n as f64
            } else {
                f64::NAN
            },
            cr_mate: rate(self.mate_collisions),
            cr_mate_ci: wilson(self.mate_collisions, n),
            cr_other: rate(self.other_collisions),
            cr_other_ci: wilson(self.other_collisions, n),
            member_share,
        }
    }
}

/// A team's rates over a set of missions (fractions in [0, 1]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TeamSummary {
    /// Mean number of members.
    pub mean_team_size: f64,
    /// Share of missions in which two members touched.
    pub cr_mate: f64,
    /// Its 95 % Wilson interval.
    pub cr_mate_ci: (f64, f64),
    /// Share of missions in which a member touched another UAV.
    pub cr_other: f64,
    /// Its 95 % Wilson interval.
    pub cr_other_ci: (f64, f64),
    /// Each member's mean share of the data its team collected, the typical UAV's first; a
    /// member index is averaged over the missions that had it and collected any data.
    pub member_share: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn member(collected: f64, mate: bool) -> MemberOutcome {
        MemberOutcome {
            collected,
            collided_mate: mate,
            ..MemberOutcome::default()
        }
    }

    #[test]
    fn collisions_are_split_and_shares_are_averaged_per_member_index() {
        let mut t = TeamTally::default();
        // Two members, 3 and 1 units: shares 0.75, 0.25; a team-mate collision.
        let o = Outcome {
            collided_mate: true,
            collected: 4.0,
            total: 4.0,
            ..Outcome::default()
        };
        t.add(&o, &[member(3.0, true), member(1.0, true)]);
        // Three members, 1, 1, 2 units, a collision with another UAV.
        let o = Outcome {
            collided_uav: true,
            collected: 4.0,
            total: 4.0,
            ..Outcome::default()
        };
        let mut u = TeamTally::default();
        u.add(
            &o,
            &[member(1.0, false), member(1.0, false), member(2.0, false)],
        );
        // Nothing collected: no shares counted.
        u.add(
            &Outcome::default(),
            &[member(0.0, false), member(0.0, false)],
        );
        t.merge(&u);
        let s = t.summary();
        assert_eq!(s.mean_team_size, 7.0 / 3.0);
        assert_eq!((s.cr_mate, s.cr_other), (1.0 / 3.0, 1.0 / 3.0));
        assert_eq!(s.member_share, vec![0.5, 0.25, 0.5]);
        assert_eq!(s.cr_mate_ci, wilson(1, 3));
        // One UAV holds all it collects.
        let mut one = TeamTally::default();
        one.add(
            &Outcome {
                collected: 1.0,
                ..Outcome::default()
            },
            &[],
        );
        assert_eq!(one.summary().member_share, vec![1.0]);
    }
}
