//! A safety shield over a learned policy (beyond the paper; off unless asked for).
//!
//! Before each decision the shield drops the actions whose straight-line motion over the next
//! step would bring the typical UAV within `margin` of a UAV it senses (within the sensing
//! radius, extrapolated at its current velocity) or end inside a no-fly zone or outside the
//! area; the policy's best remaining action is taken. When every action is unsafe it takes the
//! one with the largest clearance. A team mate (SPEC.md, "Teams") counts only for the actions
//! that close in on it, so that members that start within the margin of each other fly apart. It uses only what the typical UAV senses, never the other
//! UAVs' intentions, and it never breaks the kinematic limits because it only chooses among the
//! action set.
//!
//! The per-action tests themselves (zone entry, clearance) are [`crate::lookahead`]'s; this
//! module holds the shield's settings, its choice among the actions, the action masks for
//! training behind it, and the wrapper [`Shielded`], which sits above the policies it wraps.

use serde::{Deserialize, Serialize};

use crate::actions::ActionIndex;
use crate::lookahead::{ActionSafety, assess};
use crate::policy::{Explanation, Policy, Scored};
use crate::qnet::QPolicy;
use crate::world::World;

/// The shield's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShieldConfig {
    /// Smallest allowed gap between the discs of the typical UAV and a sensed UAV over the
    /// next step. Default 2 (chosen on the validation seed: 1, 2, 3, 4, 5 tried).
    pub margin: f64,
}

impl Default for ShieldConfig {
    fn default() -> Self {
        Self { margin: 2.0 }
    }
}

/// Why a [`ShieldConfig`] is refused.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ShieldConfigError {
    /// The margin is negative or not finite.
    #[error("margin: must be a finite number >= 0, got {0}")]
    Margin(f64),
}

impl ShieldConfig {
    /// Checks the settings, naming the field that is wrong.
    pub fn validate(&self) -> Result<(), ShieldConfigError> {
        if self.margin.is_finite() && self.margin >= 0.0 {
            Ok(())
        } else {
            Err(ShieldConfigError::Margin(self.margin))
        }
    }
}

// `ActionSafety` is the lookahead's facts; which of them the shield allows is the shield's.
impl ActionSafety {
    /// Whether the shield allows the action.
    pub fn allowed(&self, cfg: &ShieldConfig) -> bool {
        !self.enters_zone && self.closing_clearance > cfg.margin
    }
}

/// The shield's choice given the policy's scores (higher is better) and the actions' safety:
/// the best-scored allowed action, else the action with the largest clearance that stays out
/// of zones, else the one with the largest clearance. Ties go to the lower index.
pub fn choose(scores: &[f32], safety: &[ActionSafety], cfg: &ShieldConfig) -> ActionIndex {
    let mut best: Option<(f32, usize)> = None;
    for (i, (s, a)) in scores.iter().zip(safety).enumerate() {
        if a.allowed(cfg) && best.is_none_or(|(b, _)| *s > b) {
            best = Some((*s, i));
        }
    }
    match best {
        Some((_, i)) => i,
        None => fallback(safety),
    }
}

/// The action the shield takes when it allows none: the one with the largest clearance that
/// stays out of zones, else the one with the largest clearance (ties: the lower index; the
/// clearance it tests, [`ActionSafety::closing_clearance`]).
pub fn fallback(safety: &[ActionSafety]) -> ActionIndex {
    let mut fallback = (true, f64::NEG_INFINITY, 0usize);
    for (i, a) in safety.iter().enumerate() {
        let key = (a.enters_zone, a.closing_clearance);
        let better = (!key.0 && fallback.0) || (key.0 == fallback.0 && key.1 > fallback.1);
        if better {
            fallback = (key.0, key.1, i);
        }
    }
    fallback.2
}

/// Every action (a mask with all bits set).
pub const ALL_ACTIONS: u64 = u64::MAX;

/// The actions the shield could take in `world`, as a bit mask (bit i: action i): the allowed
/// ones, or, when it allows none, its fallback alone. Training behind the shield bootstraps and
/// explores over this set (`trainer-cli train --shield-mask`). Action sets have at most 64
/// actions (checked when a config is validated).
pub fn action_mask(world: &World, cfg: &ShieldConfig, safety: &mut Vec<ActionSafety>) -> u64 {
    assess(world, safety);
    let allowed = safety
        .iter()
        .enumerate()
        .filter(|(_, a)| a.allowed(cfg))
        .fold(0u64, |m, (i, _)| m | 1 << i);
    if allowed == 0 {
        1 << fallback(safety)
    } else {
        allowed
    }
}

/// Whether action `i` is in `mask` (actions from 64 on are in every mask).
pub fn in_mask(mask: u64, i: ActionIndex) -> bool {
    i >= 64 || mask & (1 << i) != 0
}

/// The index of the largest value among the actions in `mask` (the first on ties; NaN never
/// wins); with [`ALL_ACTIONS`] the same as [`crate::qnet::argmax`]. An empty mask gives 0.
pub fn argmax_masked(q: &[f32], mask: u64) -> ActionIndex {
    let mut best: Option<usize> = None;
    for (i, &v) in q.iter().enumerate() {
        if !in_mask(mask, i) {
            continue;
        }
        match best {
            None => best = Some(i),
            Some(b) if v > q[b] || q[b].is_nan() => best = Some(i),
            _ => {}
        }
    }
    best.unwrap_or(0)
}

/// A scored policy behind the shield (by default a learned one).
#[derive(Clone, Debug)]
pub struct Shielded<P: Scored = QPolicy> {
    inner: P,
    cfg: ShieldConfig,
    name: String,
    safety: Vec<ActionSafety>,
    overrides: u64,
}

impl<P: Scored> Shielded<P> {
    /// `inner` behind a shield with `cfg`.
    pub fn new(inner: P, cfg: ShieldConfig) -> Self {
        let name = format!("{}+shield", inner.name());
        Self {
            inner,
            cfg,
            name,
            safety: Vec::new(),
            overrides: 0,
        }
    }

    /// How many decisions differed from the unshielded policy's since construction.
    pub fn overrides(&self) -> u64 {
        self.overrides
    }
}

/// The shield's choice given a policy's `scores` for `world` (`safety` is scratch space);
/// counts in `overrides` a choice that differs from the scores' argmax.
fn veto(
    world: &World,
    scores: &[f32],
    safety: &mut Vec<ActionSafety>,
    cfg: &ShieldConfig,
    overrides: &mut u64,
) -> ActionIndex {
    assess(world, safety);
    let chosen = choose(scores, safety, cfg);
    if chosen != crate::qnet::argmax(scores) {
        *overrides += 1;
    }
    chosen
}

impl<P: Scored + Clone> Policy for Shielded<P> {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, world: &World) {
        self.inner.reset(world);
    }

    fn act(&mut self, world: &World) -> ActionIndex {
        let scores = self.inner.scores(world);
        veto(
            world,
            scores,
            &mut self.safety,
            &self.cfg,
            &mut self.overrides,
        )
    }

    fn q_decision(&mut self) -> Option<&mut QPolicy> {
        self.inner.as_q_policy()
    }

    fn act_on_q(&mut self, world: &World, q: &[f32]) -> ActionIndex {
        let Some(inner) = self.inner.as_q_policy() else {
            return self.act(world);
        };
        // As `act`: the scores are the Q values of the observation just made.
        let scores = inner.keep_q(q);
        veto(
            world,
            scores,
            &mut self.safety,
            &self.cfg,
            &mut self.overrides,
        )
    }

    fn explain(&self, world: &World) -> Option<Explanation> {
        let mut inner = self.inner.clone();
        let scores = inner.scores(world).to_vec();
        let mut safety = Vec::new();
        assess(world, &mut safety);
        let (target, path) = inner.plan(world).unzip();
        Some(Explanation {
            chosen: choose(&scores, &safety, &self.cfg),
            vetoed: safety.iter().map(|a| !a.allowed(&self.cfg)).collect(),
            scores,
            target,
            path: path.unwrap_or_default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn safe(clearance: f64) -> ActionSafety {
        ActionSafety {
            clearance,
            closing_clearance: clearance,
            enters_zone: false,
        }
    }

    #[test]
    fn a_margin_must_be_finite_and_not_negative() {
        assert_eq!(ShieldConfig::default().validate(), Ok(()));
        assert_eq!(ShieldConfig { margin: 0.0 }.validate(), Ok(()));
        for margin in [-0.5, f64::INFINITY] {
            assert_eq!(
                ShieldConfig { margin }.validate(),
                Err(ShieldConfigError::Margin(margin))
            );
        }
        let e = ShieldConfig { margin: f64::NAN }.validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "margin: must be a finite number >= 0, got NaN"
        );
    }

    #[test]
    fn the_best_allowed_action_wins() {
        let cfg = ShieldConfig::default();
        let scores = [5.0, 3.0, 4.0];
        // The top-scored action would come within 0.5 of a UAV: the next best allowed one.
        assert_eq!(
            choose(&scores, &[safe(0.5), safe(2.0), safe(f64::INFINITY)], &cfg),
            2
        );
        // Everything clear: plain argmax.
        assert_eq!(choose(&scores, &[safe(9.0), safe(9.0), safe(9.0)], &cfg), 0);
    }

    #[test]
    fn zones_are_avoided_and_the_fallback_keeps_the_most_room() {
        let cfg = ShieldConfig::default();
        let zone = ActionSafety {
            clearance: 5.0,
            closing_clearance: 5.0,
            enters_zone: true,
        };
        assert_eq!(choose(&[9.0, 1.0], &[zone, safe(3.0)], &cfg), 1);
        // Nothing allowed: the largest clearance outside zones, even if another scores higher.
        assert_eq!(
            choose(&[9.0, 1.0, 2.0], &[safe(0.2), safe(0.1), zone], &cfg),
            0
        );
        // Everything in zones: the largest clearance.
        let z = |c| ActionSafety {
            clearance: c,
            closing_clearance: c,
            enters_zone: true,
        };
        assert_eq!(choose(&[1.0, 2.0], &[z(4.0), z(1.0)], &cfg), 0);
    }

    #[test]
    fn the_mask_holds_what_the_shield_could_take() {
        // On real worlds, the best masked action is the shield's choice, and an all-ones mask
        // is plain argmax.
        use crate::config::{EnvConfig, GeneratorConfig, Range};
        use rand::RngExt;
        let cfg = ShieldConfig::default();
        let g = GeneratorConfig {
            others: Range::new(20, 20),
            ..GeneratorConfig::default()
        };
        let mut rng = crate::rng::stream(8, 1);
        let mut safety = Vec::new();
        let mut narrowed = 0;
        for i in 0..20 {
            let s = crate::scenario::generate(&g, &mut crate::rng::stream(8, i)).unwrap();
            let mut w = World::new(&EnvConfig::default(), &s).unwrap();
            while !w.is_done() {
                let mask = action_mask(&w, &cfg, &mut safety);
                assert_ne!(mask, 0);
                narrowed += usize::from(mask.count_ones() < 35);
                let q: Vec<f32> = (0..35).map(|_| rng.random_range(-1.0..1.0)).collect();
                let chosen = choose(&q, &safety, &cfg);
                assert_eq!(argmax_masked(&q, mask), chosen);
                assert_eq!(argmax_masked(&q, ALL_ACTIONS), crate::qnet::argmax(&q));
                w.step(chosen);
            }
        }
        assert!(narrowed > 100, "the shield narrowed only {narrowed} masks");
    }
}
