//! The data of a distillation run: missions flown by the teacher (round 0) or the student
//! (DAgger's later rounds), each observation recorded with the teacher's Q values (below the
//! refused actions' when the teacher is behind the shield). A team's mission gives a row per
//! airborne member and step, each from its member's view (SPEC.md, "Teams").

use anyhow::{Context, Result};
use rand::RngExt;
use uav_core::EnvConfig;
use uav_core::config::{ObservationLayout, SensingConfig};
use uav_core::observation::{Observer, SensingNoise};
use uav_core::policy::planner::team::node_owners;
use uav_core::qnet::{Scratch, argmax};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::shield::{action_mask, in_mask};
use uav_core::trajectory::Outcome;
use uav_core::world::World;

use super::{DistilConfig, NOISE_SALT, PLANNER_CLIP, Student, Teacher, student_inputs};
use uav_core::policy::{Planner, Scored};

/// Observations and the teacher's Q values, row-major: as flown in a [`Flight`]; standardised
/// and scaled in the run's aggregate. `refused` marks the rows where the teacher's shield
/// refused an action.
#[derive(Default)]
pub(super) struct Data {
    pub(super) obs: Vec<f32>,
    pub(super) q: Vec<f32>,
    pub(super) refused: Vec<bool>,
}

/// What one mission of a round gave.
pub(super) struct Flight {
    pub(super) data: Data,
    pub(super) outcome: Outcome,
    /// Decisions where the driver was the student and chose the teacher's greedy action.
    pub(super) agreed: u64,
    /// Decisions of the student.
    pub(super) decided: u64,
    /// Sum over the student's decisions of the teacher's value lost by them:
    /// max_a Q_T(s, a) − Q_T(s, a_student).
    pub(super) regret: f64,
    /// The same for a uniformly random action: max_a Q_T − mean_a Q_T.
    pub(super) random_regret: f64,
}

/// Flies one mission for data.
#[allow(clippy::too_many_arguments)]
pub(super) fn fly(
    env: &EnvConfig,
    student_sensing: &SensingConfig,
    cfg: &DistilConfig,
    teacher: &Teacher,
    student: Option<&Student>,
    k: u64,
) -> Result<Flight> {
    let mut rng = stream(cfg.seed, k);
    let scenario = generate(&cfg.generator, &mut rng).context("cannot generate a scenario")?;
    // A team's mission (`--team`): every airborne member's state is a row, labelled from
    // that member's view; one member is the paper's mission, as before.
    let mut world = World::new_team(env, &scenario).context("cannot build a world")?;
    let members = world.team().len();
    let mut actions = vec![0; members];
    let inputs = teacher.standardizer.mean.len();
    let student_inputs = student_inputs(cfg, env, student_sensing, inputs);
    let n_actions = world.actions().len();
    let mut observer = Observer::new();
    // A `team` layout (the teacher's or the student's) shows each member its own share.
    if env.sensing.layout == ObservationLayout::Team
        || student_sensing.layout == ObservationLayout::Team
    {
        observer.set_owners(node_owners(&world));
    }
    let (mut raw, mut own, mut x) = (Vec::new(), Vec::new(), Vec::new());
    let mut scratch = Scratch::default();
    let (mut qt, mut qs) = (vec![0.0f32; n_actions], vec![0.0f32; n_actions]);
    let mut data = Data::default();
    let (mut agreed, mut decided) = (0, 0);
    let (mut regret, mut random_regret) = (0.0f64, 0.0f64);
    let mut safety = Vec::new();
    // The student's sensing noise: u for the whole mission, from a stream of its own (so
    // missions without noise draw nothing and fly as before).
    let mut noise_rng = stream(cfg.seed ^ NOISE_SALT, k);
    let noise = if cfg.noise > 0.0 {
        let u = noise_rng.random_range(0.0..=cfg.noise);
        SensingNoise {
            position: u,
            velocity: u,
        }
    } else {
        SensingNoise::default()
    };
    // A planner teacher: one planner per member, each reset from its member's view.
    let mut planners: Vec<Planner> = Vec::new();
    if let Some(pc) = &cfg.planner_teacher {
        for m in 0..members {
            world.view_as(m);
            let mut p = Planner::new(pc.clone());
            Scored::reset(&mut p, &world);
            planners.push(p);
        }
        world.view_as(0);
    }
    let own_view = cfg.blind || cfg.layout.is_some() || noise.is_active() || !planners.is_empty();
    while !world.is_done() {
        for (member, chosen) in actions.iter_mut().enumerate() {
            if world.team()[member].status.arrived {
                continue;
            }
            world.view_as(member);
            if let Some(p) = planners.get_mut(member) {
                planner_labels(p.scores(&world), &mut qt, PLANNER_CLIP);
            } else {
                observer.observe_as(
                    &world,
                    &env.sensing,
                    SensingNoise::default(),
                    None,
                    &mut raw,
                );
                raw.resize(inputs, 0.0);
                x.clone_from(&raw);
                teacher.standardizer.apply(&mut x);
                teacher.net.forward(&x, &mut scratch, &mut qt);
            }
            let mut refused = false;
            if let Some(shield) = &cfg.shield {
                let mask = action_mask(&world, shield, &mut safety);
                refused = (0..n_actions).any(|i| !in_mask(mask, i));
                below_refused(&mut qt, mask, cfg.shield_gap);
            }
            // What the student sees: the teacher's observation, unless it is blind to the others,
            // senses them with noise or lays its observation out otherwise.
            let seen = if own_view {
                observer.observe_as(
                    &world,
                    student_sensing,
                    noise,
                    Some(&mut noise_rng),
                    &mut own,
                );
                own.resize(student_inputs, 0.0);
                &own
            } else {
                &raw
            };
            data.obs.extend_from_slice(seen);
            data.q.extend_from_slice(&qt);
            data.refused.push(refused);
            let greedy = match student {
                Some(s) => {
                    x.clone_from(seen);
                    s.standardizer.apply(&mut x);
                    s.net.forward(&x, &mut scratch, &mut qs);
                    let a = argmax(&qs);
                    let best = qt[argmax(&qt)];
                    decided += 1;
                    agreed += u64::from(a == argmax(&qt));
                    regret += f64::from(best - qt[a]);
                    random_regret += f64::from(best)
                        - qt.iter().map(|&v| f64::from(v)).sum::<f64>() / n_actions as f64;
                    a
                }
                None => argmax(&qt),
            };
            *chosen = if rng.random::<f64>() < cfg.epsilon {
                rng.random_range(0..n_actions)
            } else {
                greedy
            };
        }
        world.view_as(0);
        world.step_team(&actions);
    }
    Ok(Flight {
        data,
        outcome: Outcome::of(&world),
        agreed,
        decided,
        regret,
        random_regret,
    })
}

/// A planner's action scores as labels: each less the best, clipped at `-clip`, so the
/// labels' argmax is the planner's choice and the actions it rates far below (a turn off its
/// heading, a zone) sit together at the floor.
pub(super) fn planner_labels(scores: &[f32], q: &mut [f32], clip: f32) {
    let best = scores.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    for (v, &s) in q.iter_mut().zip(scores) {
        *v = (s - best).max(-clip);
    }
}

/// The teacher behind the shield: every action outside `mask` is valued at least `gap` below
/// the worst allowed one, so the values' argmax is the shield's choice (the best allowed action)
/// and the allowed actions keep their values.
pub(super) fn below_refused(q: &mut [f32], mask: u64, gap: f32) {
    let floor = q
        .iter()
        .enumerate()
        .filter(|&(i, _)| in_mask(mask, i))
        .map(|(_, &v)| v)
        .fold(f32::INFINITY, f32::min)
        - gap;
    for (i, v) in q.iter_mut().enumerate() {
        if !in_mask(mask, i) {
            *v = v.min(floor);
        }
    }
}
