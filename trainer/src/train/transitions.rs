//! Episodes into transitions: n-step windows (DQfD's 1-step and n-step with `td_both`), and
//! the demonstration memory flown by the planner.

use std::collections::VecDeque;

use anyhow::Result;
use uav_core::observation::observation_len;
use uav_core::rng::{derive_seed, stream};
use uav_core::scenario::generate;
use uav_core::world::{StepOutcome, World};

use super::actor::Actor;
use super::config::TrainConfig;
use super::link::LearnerLink;
use super::replay::Replay;

/// Stream offsets of the demonstration missions and their deadlines.
const SEED_DEMO: u64 = 0x5;
/// Stream offset of the training episodes' random deadlines.
pub const SEED_DEADLINE: u64 = 0x6;

/// Records step (s, a, out, s') of an episode, with the actions allowed in s' (`next_mask`):
/// into `window`, and into `replay` each n-step transition the step completes (with
/// `td_both`, each 1-step one too).
#[allow(clippy::too_many_arguments)]
pub fn record(
    replay: &mut Replay,
    window: &mut VecDeque<(Vec<f32>, usize, f64)>,
    s: &[f32],
    a: usize,
    out: &StepOutcome,
    s_next: &[f32],
    next_mask: u64,
    cfg: &TrainConfig,
) {
    window.push_back((s.to_vec(), a, out.reward));
    if cfg.td_both && cfg.n_step > 1 {
        replay.push(
            s,
            a,
            out.reward as f32,
            s_next,
            out.terminal,
            out.truncated,
            cfg.gamma as f32,
            next_mask,
        );
    }
    if out.done {
        // Flush: every window start gets the rest of the episode.
        while !window.is_empty() {
            push_window(
                replay,
                window,
                s_next,
                next_mask,
                out.terminal,
                out.truncated,
                cfg.gamma,
            );
            window.pop_front();
        }
    } else if window.len() == cfg.n_step {
        push_window(replay, window, s_next, next_mask, false, false, cfg.gamma);
        window.pop_front();
    }
}

/// The demonstration memory: the planner (behind the shield) flies `demonstrations.episodes`
/// training-distribution missions of their own seeds; every step is recorded as the agent's
/// are, the planner's action as the demonstrated one.
pub fn demonstrations<L: LearnerLink>(cfg: &TrainConfig, ctx: &mut Actor<L>) -> Result<Replay> {
    let obs_len = observation_len(&cfg.env);
    let d = &cfg.demonstrations;
    // About 80 steps a mission (more with td_both).
    let per = if cfg.td_both && cfg.n_step > 1 { 2 } else { 1 };
    let mut memory = Replay::new((d.episodes as usize * 120 * per).max(1), obs_len);
    // The demonstrations are the hovering planner's (what the shipped teachers learned from).
    let planner = uav_core::policy::PolicyChoice::planner_hover();
    let mut s = Vec::with_capacity(obs_len);
    let mut s_next = Vec::with_capacity(obs_len);
    for i in 0..d.episodes {
        let mut scenario = generate(
            &cfg.generator,
            &mut stream(derive_seed(cfg.seed, SEED_DEMO), i),
        )?;
        if let Some([lo, hi]) = cfg.deadline_range {
            scenario.deadline_s = uav_core::scenario::uniform(
                &mut stream(derive_seed(cfg.seed, SEED_DEMO ^ SEED_DEADLINE), i),
                lo,
                hi,
            );
        }
        let mut w = World::new(&cfg.env, &scenario)?;
        let mut policy = planner.build();
        policy.reset(&w);
        let mut window = VecDeque::with_capacity(cfg.n_step);
        ctx.observe(&w, &mut s);
        while !w.is_done() {
            let a = policy.act(&w);
            let out = w.step(a);
            ctx.observe(&w, &mut s_next);
            let next_mask = ctx.mask(&w);
            record(
                &mut memory,
                &mut window,
                &s,
                a,
                &out,
                &s_next,
                next_mask,
                cfg,
            );
            std::mem::swap(&mut s, &mut s_next);
        }
    }
    Ok(memory)
}

/// Stores the n-step transition that starts at the window's front: the discounted rewards of
/// the window, then a bootstrap from `s_next` discounted by γ^len.
fn push_window(
    replay: &mut Replay,
    window: &VecDeque<(Vec<f32>, usize, f64)>,
    s_next: &[f32],
    next_mask: u64,
    terminal: bool,
    truncated: bool,
    gamma: f64,
) {
    let (s0, a0, _) = &window[0];
    let mut ret = 0.0;
    let mut g = 1.0;
    for (_, _, r) in window {
        ret += g * r;
        g *= gamma;
    }
    replay.push(
        s0, *a0, ret as f32, s_next, terminal, truncated, g as f32, next_mask,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::replay::Batch;

    #[test]
    fn n_step_windows_discount_and_flush() {
        let mut replay = Replay::new(16, 1);
        let mut window: VecDeque<(Vec<f32>, usize, f64)> = VecDeque::new();
        for (k, r) in [1.0, 2.0, 4.0].iter().enumerate() {
            window.push_back((vec![k as f32], k, *r));
        }
        // 3-step return from state 0: 1 + 0.5·2 + 0.25·4 = 3, bootstrap discount 0.125.
        push_window(&mut replay, &window, &[9.0], u64::MAX, false, false, 0.5);
        let mut b = Batch::default();
        let mut rng = <uav_core::rng::WorldRng as uav_core::rng::SeedableRng>::seed_from_u64(1);
        replay.sample(1, &mut rng, &mut b);
        assert_eq!(
            (
                b.states[0],
                b.actions[0],
                b.rewards[0],
                b.next_states[0],
                b.discount[0]
            ),
            (0.0, 0, 3.0, 9.0, 0.125)
        );
    }
}
