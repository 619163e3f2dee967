//! Many missions flown side by side, one step of each in turn, so that the Q-network
//! policies among them (alone or behind the shield) decide in one batched forward pass a step
//! ([`crate::qnet::QNet::forward_batch`]) instead of one pass each. Every mission's outcome
//! is the one [`crate::trajectory::evaluate`] gives it alone (tested): worlds, policies and
//! their generators are separate, the batched pass gives each row the bits of the single one,
//! and the batch only changes the order in which independent missions are advanced.

use crate::config::EnvConfig;
use crate::policy::Policy;
use crate::qnet::{BatchScratch, QNet};
use crate::scenario::Scenario;
use crate::trajectory::Outcome;
use crate::world::{World, WorldError};

/// Reusable buffers of [`evaluate_lockstep`].
#[derive(Debug, Default)]
pub struct Lockstep {
    xs: Vec<f32>,
    qs: Vec<f32>,
    rows: Vec<usize>,
    scratch: BatchScratch,
}

impl Lockstep {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Flies `scenarios[i]` with `policies[i]` for every `i`, all in lockstep, and returns
    /// each mission's outcome (or why its world could not be built), in order. The policies
    /// whose decision rests on a Q network ([`Policy::q_decision`]) sharing the first one's
    /// weights observe, get their Q values from one batched pass and finish their decision
    /// ([`Policy::act_on_q`]: the argmax, or the shield's choice); any other policy decides
    /// alone, as it would in [`crate::trajectory::evaluate`].
    ///
    /// # Panics
    /// If the two slices differ in length.
    pub fn evaluate<P: Policy>(
        &mut self,
        cfg: &EnvConfig,
        scenarios: &[Scenario],
        policies: &mut [P],
    ) -> Vec<Result<Outcome, WorldError>> {
        assert_eq!(
            scenarios.len(),
            policies.len(),
            "one policy for every scenario"
        );
        let mut worlds: Vec<Result<World, WorldError>> =
            scenarios.iter().map(|s| World::new(cfg, s)).collect();
        for (w, p) in worlds.iter().zip(policies.iter_mut()) {
            if let Ok(w) = w {
                p.reset(w);
            }
        }
        loop {
            self.xs.clear();
            self.rows.clear();
            let mut net: Option<QNet> = None;
            let mut flying = false;
            for (i, (w, p)) in worlds.iter_mut().zip(policies.iter_mut()).enumerate() {
                let Ok(w) = w else { continue };
                if w.is_done() {
                    continue;
                }
                flying = true;
                match p.q_decision() {
                    Some(q) if net.as_ref().is_none_or(|n| n.same_weights(q.net())) => {
                        if net.is_none() {
                            net = Some(q.net().clone());
                        }
                        self.xs.extend_from_slice(q.observe(w));
                        self.rows.push(i);
                    }
                    _ => {
                        let a = p.act(w);
                        w.step(a);
                    }
                }
            }
            if !flying {
                break;
            }
            if let Some(net) = net {
                let m = net.outputs();
                self.qs.resize(self.rows.len() * m, 0.0);
                net.forward_batch(&self.xs, &mut self.scratch, &mut self.qs);
                for (&i, q) in self.rows.iter().zip(self.qs.chunks_exact(m)) {
                    if let Ok(w) = &mut worlds[i] {
                        let a = policies[i].act_on_q(w, q);
                        w.step(a);
                    }
                }
            }
        }
        worlds
            .into_iter()
            .map(|w| w.map(|w| Outcome::of(&w)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{GeneratorConfig, Range};
    use crate::observation::SensingNoise;
    use crate::policy::Waypoints;
    use crate::qnet::{PolicyFile, QPolicy};
    use crate::rng::stream;
    use crate::scenario::generate;
    use crate::shield::{ShieldConfig, Shielded};
    use crate::trajectory::evaluate;

    fn shipped() -> QPolicy {
        let file = PolicyFile::from_json(include_str!("../../docs/training/d3qn-s1/policy.json"))
            .expect("the shipped policy loads");
        QPolicy::from_file(&file).unwrap()
    }

    fn scenarios(n: u64) -> Vec<Scenario> {
        let g = GeneratorConfig {
            others: Range::new(2, 20),
            ..GeneratorConfig::default()
        };
        (0..n)
            .map(|i| generate(&g, &mut stream(77, i)).unwrap())
            .collect()
    }

    #[test]
    fn lockstep_outcomes_are_those_of_missions_flown_alone() {
        // Noisy sensing too: each policy's own generator must draw as it would alone.
        let base = shipped();
        let env = base.env().clone();
        let scen = scenarios(24);
        let make = |i: u64| {
            base.clone().with_noise(
                SensingNoise {
                    position: 0.5,
                    velocity: 0.2,
                },
                i,
            )
        };
        let alone: Vec<Outcome> = scen
            .iter()
            .zip(0..)
            .map(|(s, i)| evaluate(&env, s, &mut make(i)).unwrap())
            .collect();
        let shielded = |i: u64| Shielded::new(make(i), ShieldConfig::default());
        let mut policies: Vec<Box<dyn Policy>> = (0..24u64)
            .map(|i| -> Box<dyn Policy> {
                // A few rule-based policies mixed in decide alone, beside the batch; a few
                // shielded ones join it.
                match i % 5 {
                    4 => Box::new(Waypoints::default()),
                    3 => Box::new(shielded(i)),
                    _ => Box::new(make(i)),
                }
            })
            .collect();
        let together = Lockstep::new().evaluate(&env, &scen, &mut policies);
        let mut shield_changed = 0;
        for (i, (t, a)) in together.iter().zip(&alone).enumerate() {
            let t = t.as_ref().unwrap();
            match i % 5 {
                4 => {
                    let w = evaluate(&env, &scen[i], &mut Waypoints::default()).unwrap();
                    assert_eq!(*t, w, "mission {i} (waypoints)");
                }
                3 => {
                    let s = evaluate(&env, &scen[i], &mut shielded(i as u64)).unwrap();
                    assert_eq!(*t, s, "mission {i} (shielded)");
                    shield_changed += usize::from(*t != *a);
                }
                _ => assert_eq!(t, a, "mission {i}"),
            }
        }
        // The shielded ones are not the plain policy under another name.
        assert!(
            shield_changed >= 2,
            "the shield changed {shield_changed} of 5 missions"
        );
        // The missions differ, so equal outcomes are not an accident of identical missions.
        assert!(alone.windows(2).any(|w| w[0] != w[1]));
    }

    #[test]
    fn a_scenario_that_cannot_be_flown_fails_alone() {
        let base = shipped();
        let env = base.env().clone();
        let mut scen = scenarios(3);
        scen[1].nodes[0].data = f64::NAN;
        let mut policies = vec![base.clone(), base.clone(), base];
        let out = Lockstep::new().evaluate(&env, &scen, &mut policies);
        assert!(out[0].is_ok() && out[2].is_ok());
        assert!(out[1].is_err());
    }
}
