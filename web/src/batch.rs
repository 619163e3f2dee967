//! "Run 100 random missions" in the page: episodes run in slices between animation frames
//! (each slice stops once its time budget is spent), so the page never freezes.

use uav_core::config::{GeneratorConfig, OthersConfig};
use uav_core::metrics::{Summary, Tally};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::world::World;

use crate::mission::PolicyChoice;

/// A batch evaluation in progress.
pub struct Batch {
    choice: PolicyChoice,
    others: OthersConfig,
    generator: GeneratorConfig,
    seed: u64,
    total: u64,
    done: u64,
    tally: Tally,
    /// The first error met, if any (the batch stops there).
    pub error: Option<String>,
}

impl Batch {
    /// `total` random missions of `generator` seeded `seed`, flown by `choice` in the world of
    /// `others`.
    pub fn new(
        choice: PolicyChoice,
        others: OthersConfig,
        generator: GeneratorConfig,
        seed: u64,
        total: u64,
    ) -> Self {
        Self {
            choice,
            others,
            generator,
            seed,
            total,
            done: 0,
            tally: Tally::default(),
            error: None,
        }
    }

    /// Episodes finished.
    pub fn done(&self) -> u64 {
        self.done
    }

    /// Episodes in all.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Whether every episode has run (or an error stopped the batch).
    pub fn finished(&self) -> bool {
        self.done >= self.total || self.error.is_some()
    }

    /// The metrics so far.
    pub fn summary(&self) -> Summary {
        self.tally.summary()
    }

    /// Runs whole episodes until `budget_ms` of `now()` has passed (at least one).
    pub fn run_slice(&mut self, budget_ms: f64, now: &dyn Fn() -> f64) {
        let start = now();
        while !self.finished() {
            if let Err(e) = self.run_one() {
                self.error = Some(e);
                break;
            }
            if now() - start >= budget_ms {
                break;
            }
        }
    }

    fn run_one(&mut self) -> Result<(), String> {
        let s = generate(&self.generator, &mut stream(self.seed, self.done))
            .map_err(|e| e.to_string())?;
        let env = self.choice.env(None, &self.others);
        let mut world = World::new_team(&env, &s).map_err(|e| e.to_string())?;
        let mut policies: Vec<_> = (0..s.team_size()).map(|_| self.choice.build()).collect();
        let o = uav_core::trajectory::run_team_with(&mut world, &mut policies, |_| {});
        self.tally
            .add_bounded(&o, uav_core::bound::mission_bound(&env, &s).seconds());
        self.done += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::policy::PolicyKind;

    #[test]
    fn slices_add_up_to_the_whole_batch() {
        let mut b = Batch::new(
            PolicyChoice::plain(PolicyKind::Straight),
            OthersConfig::default(),
            GeneratorConfig::default(),
            1,
            25,
        );
        // A fake clock that advances 1 ms per read: each slice runs a few episodes.
        let clock = std::cell::Cell::new(0.0);
        let tick = || {
            clock.set(clock.get() + 1.0);
            clock.get()
        };
        let mut slices = 0;
        while !b.finished() {
            b.run_slice(3.0, &tick);
            slices += 1;
            assert!(slices <= 25);
        }
        assert!(slices > 1 && slices < 25, "{slices} slices");
        assert_eq!(b.done(), 25);
        assert_eq!(b.summary().episodes, 25);
        assert!(b.error.is_none());
    }
}
