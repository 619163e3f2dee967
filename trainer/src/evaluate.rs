//! Many episodes on all cores, deterministically: episode i flies the scenario drawn from the
//! stream (seed, i), and outcomes are tallied in episode order, so the result does not depend
//! on the thread count. Each thread flies [`LOCKSTEP`] episodes side by side
//! ([`uav_core::lockstep`]): a learned policy decides them in one batched forward pass a step,
//! with the outcomes each episode has flown alone. A team's mission (SPEC.md, "Teams") is
//! flown on its own, one policy per member, each deciding from its member's view.

use anyhow::{Context, Result};
use rayon::prelude::*;
use uav_core::EnvConfig;
use uav_core::bound::mission_bound;
use uav_core::config::GeneratorConfig;
use uav_core::lockstep::Lockstep;
use uav_core::metrics::{Summary, Tally, TeamSummary, TeamTally};
use uav_core::policy::{Policy, PolicyChoice};
use uav_core::rng::stream;
use uav_core::scenario::{Scenario, generate};
use uav_core::trajectory::{MemberOutcome, Outcome, evaluate_team};

/// Where the episodes' scenarios come from.
pub enum Source<'a> {
    /// `episodes` random scenarios of a generator and seed.
    Random {
        /// The generator.
        generator: &'a GeneratorConfig,
        /// The seed.
        seed: u64,
        /// How many.
        episodes: u64,
    },
    /// A fixed list.
    Batch(&'a [Scenario]),
}

impl Source<'_> {
    /// Number of episodes.
    pub fn len(&self) -> u64 {
        match self {
            Source::Random { episodes, .. } => *episodes,
            Source::Batch(b) => b.len() as u64,
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn scenario(&self, i: u64) -> Result<Scenario> {
        match self {
            Source::Random {
                generator, seed, ..
            } => generate(generator, &mut stream(*seed, i)).context("cannot generate a scenario"),
            Source::Batch(b) => Ok(b[i as usize].clone()),
        }
    }
}

/// Told how many more episodes have been flown (a progress bar's `inc`; `&|_| {}` for none),
/// from whichever thread flew them.
pub type Tick<'a> = dyn Fn(u64) + Sync + 'a;

/// Episodes one thread flies side by side.
pub const LOCKSTEP: u64 = 16;

/// Flies every episode of `source` with a fresh policy from `make(i)` (the episode index, for
/// per-episode seeds such as sensing noise; one per member of a team), ticking `tick`.
pub fn outcomes(
    source: &Source,
    env: &EnvConfig,
    make: &(dyn Fn(u64) -> Box<dyn Policy + Send> + Sync),
    tick: &Tick<'_>,
) -> Result<Vec<Outcome>> {
    Ok(flown(source, env, make, tick)?
        .into_iter()
        .map(|f| f.outcome)
        .collect())
}

/// One flown episode: its outcome, its members' (empty for one UAV) and its mission's lower
/// bound on its time (in s), taken from the scenario while it is at hand.
struct Flown {
    outcome: Outcome,
    members: Vec<MemberOutcome>,
    bound_s: f64,
}

fn flown(
    source: &Source,
    env: &EnvConfig,
    make: &(dyn Fn(u64) -> Box<dyn Policy + Send> + Sync),
    tick: &Tick<'_>,
) -> Result<Vec<Flown>> {
    let chunks: Vec<Vec<Flown>> = (0..chunks(source))
        .into_par_iter()
        .map_init(Lockstep::new, |lockstep, c| {
            let out = fly_chunk(source, env, make, lockstep, c)?;
            tick(out.len() as u64);
            Ok(out)
        })
        .collect::<Result<_>>()?;
    Ok(chunks.into_iter().flatten().collect())
}

/// A policy's episodes of a source flown a few chunks at a time ([`chunk_outcomes`]), for a
/// caller that must return between them (a validation the browser's worker advances), tallied
/// in episode order: the outcomes [`summary`] gives.
pub struct ChunkedRun {
    choice: PolicyChoice,
    tally: Tally,
    next: u64,
    chunks: u64,
    lockstep: Lockstep,
}

impl ChunkedRun {
    /// A run of fresh policies of `choice` on `source`'s episodes, none flown yet.
    pub fn new(choice: PolicyChoice, source: &Source) -> Self {
        Self {
            choice,
            tally: Tally::default(),
            next: 0,
            chunks: chunks(source),
            lockstep: Lockstep::new(),
        }
    }

    /// Flies up to `budget` (at least one) more chunks of `source` (the run's) in `env`;
    /// whether every chunk is now flown.
    pub fn fly(&mut self, source: &Source, env: &EnvConfig, budget: u64) -> Result<bool> {
        let end = self.next.saturating_add(budget.max(1)).min(self.chunks);
        for c in self.next..end {
            let make = |_| self.choice.build();
            for o in chunk_outcomes(source, env, &make, &mut self.lockstep, c)? {
                self.tally.add(&o);
            }
        }
        self.next = end;
        Ok(end == self.chunks)
    }

    /// Chunks flown and in all.
    pub fn progress(&self) -> (u64, u64) {
        (self.next, self.chunks)
    }

    /// The policy flown.
    pub fn choice(&self) -> &PolicyChoice {
        &self.choice
    }

    /// The figures of the episodes flown.
    pub fn summary(&self) -> Summary {
        self.tally.summary()
    }
}

/// How many chunks of [`LOCKSTEP`] episodes `source` flies in.
pub fn chunks(source: &Source) -> u64 {
    source.len().div_ceil(LOCKSTEP)
}

/// The outcomes of chunk `c` of `source` (its episodes `c * LOCKSTEP ..`), flown side by side
/// on the calling thread: [`outcomes`] a chunk at a time, for a caller that must return
/// between chunks (the browser's worker), with the same outcomes.
pub fn chunk_outcomes(
    source: &Source,
    env: &EnvConfig,
    make: &(dyn Fn(u64) -> Box<dyn Policy + Send> + Sync),
    lockstep: &mut Lockstep,
    c: u64,
) -> Result<Vec<Outcome>> {
    Ok(fly_chunk(source, env, make, lockstep, c)?
        .into_iter()
        .map(|f| f.outcome)
        .collect())
}

fn fly_chunk(
    source: &Source,
    env: &EnvConfig,
    make: &(dyn Fn(u64) -> Box<dyn Policy + Send> + Sync),
    lockstep: &mut Lockstep,
    c: u64,
) -> Result<Vec<Flown>> {
    let n = source.len();
    let episodes = c * LOCKSTEP..((c + 1) * LOCKSTEP).min(n);
    let scenarios = episodes
        .clone()
        .map(|i| source.scenario(i).with_context(|| format!("episode {i}")))
        .collect::<Result<Vec<_>>>()?;
    if scenarios.iter().all(|s| s.team_size() == 1) {
        let mut policies: Vec<_> = episodes.clone().map(make).collect();
        lockstep
            .evaluate(env, &scenarios, &mut policies)
            .into_iter()
            .zip(episodes)
            .zip(&scenarios)
            .map(|((o, i), s)| {
                Ok(Flown {
                    outcome: o.with_context(|| format!("episode {i}"))?,
                    members: Vec::new(),
                    bound_s: mission_bound(env, s).seconds(),
                })
            })
            .collect()
    } else {
        episodes
            .zip(&scenarios)
            .map(|(i, s)| {
                let mut policies: Vec<_> = (0..s.team_size()).map(|_| make(i)).collect();
                let (outcome, members) =
                    evaluate_team(env, s, &mut policies).with_context(|| format!("episode {i}"))?;
                Ok(Flown {
                    outcome,
                    members,
                    bound_s: mission_bound(env, s).seconds(),
                })
            })
            .collect()
    }
}

/// [`outcomes`] tallied, with each mission's lower bound.
pub fn summary(
    source: &Source,
    env: &EnvConfig,
    make: &(dyn Fn(u64) -> Box<dyn Policy + Send> + Sync),
    tick: &Tick<'_>,
) -> Result<Summary> {
    Ok(team_summary(source, env, make, tick)?.0)
}

/// [`summary`] with the team's own rates ([`TeamSummary`]; for one UAV's missions, a team of
/// one: no team-mate collisions, all of the data its own).
pub fn team_summary(
    source: &Source,
    env: &EnvConfig,
    make: &(dyn Fn(u64) -> Box<dyn Policy + Send> + Sync),
    tick: &Tick<'_>,
) -> Result<(Summary, TeamSummary)> {
    let mut tally = Tally::default();
    let mut team = TeamTally::default();
    for f in flown(source, env, make, tick)? {
        tally.add_bounded(&f.outcome, f.bound_s);
        team.add(&f.outcome, &f.members);
    }
    Ok((tally.summary(), team.summary()))
}
