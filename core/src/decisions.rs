//! A fixed workload of decisions, for benchmarks on every target: the worlds a policy met
//! flying some missions, replayed one decision each. Nothing here reads a clock: the front
//! ends time it (`cargo bench -p uav-core --bench step`, the wasm benchmarks under Node and
//! in headless Chromium, the app's panel) and the checksums show every target decided alike.

use crate::config::EnvConfig;
use crate::policy::Policy;
use crate::qnet::{QPolicy, argmax};
use crate::scenario::Scenario;
use crate::world::{World, WorldError};

/// The worlds before each decision of some missions.
#[derive(Clone, Debug)]
pub struct DecisionWorkload {
    states: Vec<World>,
}

impl DecisionWorkload {
    /// Flies `scenarios` in turn (from the first again once all are flown) in the world of
    /// `env` with `policy`, keeping the world before every decision, until `count` are kept.
    /// Stops early only if a whole round of missions adds none (missions over at the start).
    pub fn record(
        env: &EnvConfig,
        scenarios: &[Scenario],
        policy: &mut dyn Policy,
        count: usize,
    ) -> Result<Self, WorldError> {
        let starts = scenarios
            .iter()
            .map(|s| World::new(env, s))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self::record_from(&starts, policy, count))
    }

    /// As [`DecisionWorkload::record`], from worlds at the start of their missions.
    pub fn record_from(starts: &[World], policy: &mut dyn Policy, count: usize) -> Self {
        let mut states = Vec::with_capacity(count);
        'rounds: while states.len() < count {
            let before = states.len();
            for start in starts {
                let mut world = start.clone();
                policy.reset(&world);
                while !world.is_done() {
                    if states.len() == count {
                        break 'rounds;
                    }
                    states.push(world.clone());
                    let a = policy.act(&world);
                    world.step(a);
                }
            }
            if states.len() == before {
                break;
            }
        }
        Self { states }
    }

    /// The recorded worlds.
    pub fn states(&self) -> &[World] {
        &self.states
    }

    /// Number of decisions.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// One decision of `policy` on each world: observation, forward pass (for a learned
    /// policy) and choice. Returns a checksum of the actions chosen.
    pub fn decide(&self, policy: &mut dyn Policy) -> u64 {
        self.states
            .iter()
            .fold(0, |sum, w| checksum(sum, policy.act(w)))
    }

    /// The standardised observation of each world for `policy`, concatenated into `out`:
    /// the first half of [`DecisionWorkload::decide`] for a learned policy.
    pub fn observe(&self, policy: &mut QPolicy, out: &mut Vec<f32>) {
        out.clear();
        for w in &self.states {
            out.extend_from_slice(policy.observe(w));
        }
    }

    /// The forward pass and argmax on each observation of `observations` (as written by
    /// [`DecisionWorkload::observe`]): the second half. Returns the same checksum as
    /// [`DecisionWorkload::decide`] when the observations are this workload's.
    pub fn forward(&self, policy: &mut QPolicy, observations: &[f32]) -> u64 {
        let len = policy.net().inputs();
        observations
            .chunks_exact(len)
            .fold(0, |sum, x| checksum(sum, argmax(policy.q_of(x))))
    }
}

fn checksum(sum: u64, action: usize) -> u64 {
    sum.wrapping_mul(1_000_003).wrapping_add(action as u64 + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{GeneratorConfig, Range};
    use crate::policy::Waypoints;
    use crate::rng::stream;
    use crate::scenario::generate;

    fn scenarios(n: u64) -> Vec<Scenario> {
        let g = GeneratorConfig {
            others: Range::new(20, 20),
            ..GeneratorConfig::default()
        };
        (0..n)
            .map(|i| generate(&g, &mut stream(3, i)).unwrap())
            .collect()
    }

    #[test]
    fn records_exactly_the_decisions_asked_for_across_missions() {
        let env = EnvConfig::default();
        let s = scenarios(2);
        let w = DecisionWorkload::record(&env, &s, &mut Waypoints::default(), 700).unwrap();
        assert_eq!(w.len(), 700);
        // More than one mission's worth: the first world of the second mission is in it.
        let first_of_second = World::new(&env, &s[1]).unwrap();
        assert!(
            w.states()
                .iter()
                .any(|x| x.steps() == 0 && x.uav().position == first_of_second.uav().position)
        );
        // Replaying gives what flying gave: the recorded worlds follow each other.
        let mut again = Waypoints::default();
        let a = w.decide(&mut again);
        assert_eq!(a, w.decide(&mut Waypoints::default()));
        assert_ne!(a, 0);
    }

    #[test]
    fn an_empty_list_of_missions_records_nothing() {
        let w = DecisionWorkload::record(&EnvConfig::default(), &[], &mut Waypoints::default(), 10)
            .unwrap();
        assert!(w.is_empty());
    }
}
