//! `trainer-cli distil` (beyond the paper): one network of the paper's shape trained to decide
//! as a teacher policy does, typically an ensemble ([`uav_core::qnet::ensemble`]) whose
//! decisions cost several networks' inference.
//!
//! Policy distillation (Rusu et al., ICLR 2016) with DAgger's data aggregation (Ross, Gordon
//! and Bagnell, AISTATS 2011): round 0 flies missions with the teacher, records each observation
//! with the teacher's Q values and fits the student to them (regression on every action's
//! value); every later round flies new missions with the *student* (so the data holds the
//! states the student's own mistakes lead to), labels them with the teacher again, adds them
//! to the data and goes on fitting. A share ε of the actions is random in every round. Missions
//! are drawn from `stream(seed, k)` with a running index `k`, so no two rounds fly the same
//! scenario and the validation seed is never touched by the data; the run is deterministic
//! (missions are collected in parallel but stored in order, and the student is trained on one
//! thread).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result};
use rand::RngExt;
use rayon::prelude::*;
use uav_core::EnvConfig;
use uav_core::config::{GeneratorConfig, ObservationLayout, SensingConfig, Setting};
use uav_core::metrics::{Summary, Tally};
use uav_core::observation::{Observer, SensingNoise, observation_len};
use uav_core::policy::PolicyChoice;
use uav_core::qnet::{FORMAT, FORMAT_VERSION, PolicyFile, QNet, Scratch, Standardizer, argmax};
use uav_core::rng::{SeedableRng, WorldRng, stream};
use uav_core::scenario::generate;
use uav_core::shield::{ShieldConfig, action_mask, in_mask};
use uav_core::trajectory::Outcome;
use uav_core::world::World;

use crate::evaluate::{Source, summary};
use crate::train::export::VALIDATION_SEED;
use crate::train::learner::{Learner, LearnerConfig, Loss};
use crate::train::net::QNetwork;
use crate::train::stats::from_sums;

/// A distillation run's settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DistilConfig {
    /// Name of the student (its policy file's `name`).
    pub name: String,
    /// Seed of the missions flown for data and of the student's initial weights. Default 11
    /// (neither the test seed 2 nor a validation seed).
    pub seed: u64,
    /// The missions flown for data (the teacher's training distribution, usually).
    pub generator: GeneratorConfig,
    /// Rounds of data collection: round 0 flown by the teacher, the others by the student.
    /// Default 5.
    pub rounds: u32,
    /// Missions flown in each round. Default 1 000.
    pub missions: u64,
    /// Share of random actions while collecting. Default 0.05.
    pub epsilon: f64,
    /// Passes over the data gathered so far after each round. Default 3.
    pub epochs: u32,
    /// Minibatch size. Default 256.
    pub batch: usize,
    /// Adam learning rate. Default 3e-4.
    pub lr: f64,
    /// Hidden widths of the student. Default the paper's [256, 256].
    pub hidden: Vec<usize>,
    /// Greedy validation missions after each round (the trainer's validation seed). Default
    /// 300.
    pub validate: u64,
    /// Distil the teacher as it flies behind this shield (its refused actions labelled below
    /// its allowed ones) into a student meant to fly without it. Default none.
    pub shield: Option<ShieldConfig>,
    /// How far below the worst allowed action a refused one is labelled (Q units). Default 5.
    pub shield_gap: f32,
    /// A student that does not sense the other UAVs (their slots empty, the collision term
    /// α2 0 in its file, as `train --no-collision-avoidance` does): the teacher's decisions as
    /// far as they can be told without seeing anyone, i.e. its paths without its avoidance.
    /// Default false.
    pub blind: bool,
    /// Weight of the ranking loss (the values centred per observation, each in units of its
    /// own spread in round 0's data) beside the loss on the values. Default 1.
    pub ranking: f64,
    /// The setting recorded in the student's file, when it is not the teacher's (the data
    /// missions' deadline is the generator's, set to match by the caller). The student keeps
    /// its teacher's rewards in its file: they are what it imitates. Default none (the
    /// teacher's).
    pub setting: Option<Setting>,
    /// How many times an observation where the teacher's shield refused an action (a UAV or a
    /// zone close) counts in each pass over the data, against once for the others: the student
    /// sees the shield's boundary more often. Default 1 (every observation once).
    pub refused_weight: u32,
    /// The student sees noisy observations of the other UAVs (SPEC's sensing noise on their
    /// positions and velocities alike, u drawn per mission uniformly in [0, this]) while the
    /// teacher labels each state from the clean one: a student that acts on noisy sensing as
    /// the teacher does on the truth (Table V). Default 0 (no noise).
    pub noise: f64,
    /// The student's observation layout, when it is not the teacher's (e.g. `guarded-all`,
    /// which shows it every UAV the teacher's shield checks). Default none (the teacher's).
    pub layout: Option<ObservationLayout>,
}

impl DistilConfig {
    /// The defaults above for a student `name` and a generator.
    pub fn new(name: &str, generator: GeneratorConfig) -> Self {
        Self {
            name: name.to_string(),
            seed: 11,
            generator,
            rounds: 5,
            missions: 1000,
            epsilon: 0.05,
            epochs: 3,
            batch: 256,
            lr: 3e-4,
            hidden: vec![256, 256],
            validate: 300,
            ranking: 1.0,
            shield: None,
            shield_gap: DEFAULT_SHIELD_GAP,
            blind: false,
            setting: None,
            refused_weight: 1,
            noise: 0.0,
            layout: None,
        }
    }

    /// Checks the settings, naming the field that is wrong.
    pub fn validate(&self) -> Result<()> {
        anyhow::ensure!(self.rounds >= 1, "rounds: need at least 1");
        anyhow::ensure!(self.missions >= 1, "missions: need at least 1 a round");
        anyhow::ensure!(
            (0.0..=1.0).contains(&self.epsilon),
            "epsilon: must be in [0, 1], got {}",
            self.epsilon
        );
        anyhow::ensure!(self.epochs >= 1, "epochs: need at least 1");
        anyhow::ensure!(
            self.noise.is_finite() && self.noise >= 0.0,
            "noise: must be a finite u >= 0, got {}",
            self.noise
        );
        anyhow::ensure!(
            self.refused_weight >= 1,
            "refused_weight: need at least 1 (every observation counts once or more)"
        );
        if let Some(shield) = &self.shield {
            shield
                .validate()
                .map_err(|e| anyhow::anyhow!("shield.{e}"))?;
        }
        anyhow::ensure!(
            self.shield_gap.is_finite() && self.shield_gap > 0.0,
            "shield_gap: must be positive, got {}",
            self.shield_gap
        );
        anyhow::ensure!(
            self.ranking.is_finite() && self.ranking >= 0.0,
            "ranking: must be >= 0, got {}",
            self.ranking
        );
        anyhow::ensure!(self.batch >= 2, "batch: need at least 2 (BatchNorm)");
        anyhow::ensure!(
            self.lr.is_finite() && self.lr > 0.0,
            "lr: must be positive, got {}",
            self.lr
        );
        anyhow::ensure!(
            !self.hidden.is_empty() && self.hidden.iter().all(|&h| h > 0),
            "hidden: need at least one layer, every width > 0"
        );
        Ok(())
    }
}

/// The teacher: a network and how it sees the world.
struct Teacher {
    net: QNet,
    standardizer: Standardizer,
}

/// The student as it flies between rounds.
struct Student {
    net: QNet,
    standardizer: Standardizer,
}

/// Observations and the teacher's Q values, row-major: as flown in a [`Flight`]; standardised
/// and scaled in the run's aggregate. `refused` marks the rows where the teacher's shield
/// refused an action.
#[derive(Default)]
struct Data {
    obs: Vec<f32>,
    q: Vec<f32>,
    refused: Vec<bool>,
}

/// What one mission of a round gave.
struct Flight {
    data: Data,
    outcome: Outcome,
    /// Decisions where the driver was the student and chose the teacher's greedy action.
    agreed: u64,
    /// Decisions of the student.
    decided: u64,
    /// Sum over the student's decisions of the teacher's value lost by them:
    /// max_a Q_T(s, a) − Q_T(s, a_student).
    regret: f64,
    /// The same for a uniformly random action: max_a Q_T − mean_a Q_T.
    random_regret: f64,
}

/// One round's figures (a row of `distil.csv`).
#[derive(Clone, Debug)]
pub struct RoundReport {
    /// Round index.
    pub round: u32,
    /// `teacher` or `student`.
    pub driver: &'static str,
    /// Observations added this round.
    pub added: usize,
    /// Observations in the data after it.
    pub total: usize,
    /// SR of the missions flown for data (with ε-random actions).
    pub collect_sr: f64,
    /// Share of the student's decisions (while collecting) equal to the teacher's greedy
    /// action; NaN in round 0.
    pub agreement: f64,
    /// Mean teacher value the student's decisions lost (max_a Q_T − Q_T of its action) while
    /// collecting; NaN in round 0.
    pub regret: f64,
    /// The same for uniformly random actions in the same states.
    pub random_regret: f64,
    /// Mean loss of the round's last epoch.
    pub loss: f64,
    /// Greedy validation of the student after the round.
    pub val_sr: f64,
    /// Its DR.
    pub val_dr: f64,
    /// Its CR.
    pub val_cr: f64,
    /// Its zone-entry rate.
    pub val_zone: f64,
}

impl RoundReport {
    /// The header of `distil.csv`.
    pub const CSV_HEADER: &'static str = "round,driver,added,total,collect_sr,agreement,regret,random_regret,loss,val_sr,val_dr,val_cr,val_zone";

    /// This report as a row of `distil.csv`.
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.6},{:.4},{:.4},{:.4},{:.4}",
            self.round,
            self.driver,
            self.added,
            self.total,
            self.collect_sr,
            self.agreement,
            self.regret,
            self.random_regret,
            self.loss,
            self.val_sr,
            self.val_dr,
            self.val_cr,
            self.val_zone
        )
    }
}

/// Flies one mission for data.
#[allow(clippy::too_many_arguments)]
fn fly(
    env: &EnvConfig,
    student_sensing: &SensingConfig,
    cfg: &DistilConfig,
    teacher: &Teacher,
    student: Option<&Student>,
    k: u64,
) -> Result<Flight> {
    let mut rng = stream(cfg.seed, k);
    let scenario = generate(&cfg.generator, &mut rng).context("cannot generate a scenario")?;
    let mut world = World::new(env, &scenario).context("cannot build a world")?;
    let inputs = teacher.standardizer.mean.len();
    let student_inputs = student_inputs(cfg, env, student_sensing, inputs);
    let n_actions = world.actions().len();
    let mut observer = Observer::new();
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
    let own_view = cfg.blind || cfg.layout.is_some() || noise.is_active();
    while !world.is_done() {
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
        let action = if rng.random::<f64>() < cfg.epsilon {
            rng.random_range(0..n_actions)
        } else {
            greedy
        };
        world.step(action);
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

/// [`DistilConfig::shield_gap`]'s default (Q units).
pub const DEFAULT_SHIELD_GAP: f32 = 5.0;

/// Mixed into the run's seed for the student's sensing-noise streams.
const NOISE_SALT: u64 = 0x5e45_0a15;

/// The teacher behind the shield: every action outside `mask` is valued at least `gap` below
/// the worst allowed one, so the values' argmax is the shield's choice (the best allowed action)
/// and the allowed actions keep their values.
fn below_refused(q: &mut [f32], mask: u64, gap: f32) {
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

/// μ and σ of the observations in `obs` (rows of `inputs`).
fn standardizer_of(obs: &[f32], inputs: usize) -> Standardizer {
    let mut sum = vec![0.0f64; inputs];
    let mut sq = vec![0.0f64; inputs];
    for row in obs.chunks_exact(inputs) {
        for (k, &v) in row.iter().enumerate() {
            sum[k] += f64::from(v);
            sq[k] += f64::from(v) * f64::from(v);
        }
    }
    from_sums(&sum, &sq, (obs.len() / inputs).max(1) as u64)
}

/// Mean and spread (σ, at least 1e-3) of the values in `q`.
fn scale_of(q: &[f32]) -> (f32, f32) {
    let n = q.len().max(1) as f64;
    let mean = q.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = q
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean as f32, (var.sqrt() as f32).max(1e-3))
}

/// Spread (root mean square, at least 1e-3) of the values centred per row of `n` actions.
fn centred_spread(q: &[f32], n: usize) -> f32 {
    let mut sum = 0.0f64;
    for row in q.chunks_exact(n) {
        let mean = row.iter().map(|&v| f64::from(v)).sum::<f64>() / n as f64;
        sum += row
            .iter()
            .map(|&v| (f64::from(v) - mean).powi(2))
            .sum::<f64>();
    }
    ((sum / q.len().max(1) as f64).sqrt() as f32).max(1e-3)
}

/// `net` with its outputs mapped back from the scaled targets: Q = scale · y + shift.
fn unscaled(net: QNet, shift: f32, scale: f32) -> QNet {
    let mut layers = net.layers().to_vec();
    if let Some(last) = layers.last_mut() {
        last.weights.iter_mut().for_each(|w| *w *= scale);
        last.bias.iter_mut().for_each(|b| *b = *b * scale + shift);
    }
    QNet::new(layers)
}

/// The length of the student's observation: the teacher's (`teacher_inputs`, its
/// standardiser's) unless [`DistilConfig::layout`] lays it out otherwise.
fn student_inputs(
    cfg: &DistilConfig,
    env: &EnvConfig,
    sensing: &SensingConfig,
    teacher_inputs: usize,
) -> usize {
    if cfg.layout.is_some() {
        observation_len(&EnvConfig {
            sensing: sensing.clone(),
            ..env.clone()
        })
    } else {
        teacher_inputs
    }
}

/// The environment the student is trained for: the teacher's, blind to the others with
/// [`DistilConfig::blind`], with [`DistilConfig::layout`]'s observation layout.
fn student_env(cfg: &DistilConfig, teacher: &PolicyFile) -> EnvConfig {
    let mut env = teacher.env.clone();
    if let Some(layout) = cfg.layout {
        env.sensing.layout = layout;
    }
    if cfg.blind {
        env.sensing.sense_others = false;
        env.reward.alpha2 = 0.0;
    }
    env
}

/// The student's policy file.
fn export(
    cfg: &DistilConfig,
    teacher: &PolicyFile,
    student: &Student,
    mut meta: BTreeMap<String, String>,
) -> PolicyFile {
    // What the student was taught beyond the defaults, one clause each, in this order.
    let mut how = Vec::new();
    match &cfg.shield {
        None => {}
        Some(s) if *s == ShieldConfig::default() => how.push(" behind the shield".to_string()),
        Some(s) => how.push(format!(" behind the shield (margin {})", s.margin)),
    }
    if cfg.noise > 0.0 {
        how.push(format!(
            ", the student sensing the other UAVs with noise u in [0, {}]",
            cfg.noise
        ));
    }
    if cfg.shield.is_some() && cfg.shield_gap != DEFAULT_SHIELD_GAP {
        how.push(format!(
            ", its refused actions labelled {} below",
            cfg.shield_gap
        ));
    }
    if cfg.refused_weight > 1 {
        how.push(format!(
            ", the states where it refused an action counted {} times",
            cfg.refused_weight
        ));
    }
    if cfg.blind {
        how.push(", the student blind to the other UAVs".to_string());
    }
    if let Some(l) = cfg.layout.filter(|&l| l != teacher.env.sensing.layout) {
        let name = serde_json::to_value(l).map_or_else(|_| format!("{l:?}"), |v| v.to_string());
        how.push(format!(", the student observing with layout {name}"));
    }
    if let Some(s) = cfg.setting.filter(|&s| s != teacher.setting) {
        how.push(format!(
            ", on setting {s}'s missions (T_t {} s) for a student of that setting",
            cfg.generator.deadline_s
        ));
    }
    meta.insert(
        "distilled_from".into(),
        format!(
            "{}{} ({} rounds of {} missions, epsilon {}, {} epochs a round)",
            teacher.name,
            how.concat(),
            cfg.rounds,
            cfg.missions,
            cfg.epsilon,
            cfg.epochs
        ),
    );
    // Training facts that hold for the teacher hold for what imitates it.
    if let Some(d) = teacher.meta.get("demonstrations") {
        meta.insert("demonstrations".into(), d.clone());
    }
    PolicyFile {
        format: FORMAT.into(),
        version: FORMAT_VERSION,
        name: cfg.name.clone(),
        algo: teacher.algo,
        setting: cfg.setting.unwrap_or(teacher.setting),
        seed: cfg.seed,
        env: student_env(cfg, teacher),
        trained_zones: teacher.trained_zones.clone(),
        actions: teacher.actions.clone(),
        standardizer: student.standardizer.clone(),
        layers: student.net.to_layer_files(),
        meta,
    }
}

/// Greedy validation of a policy file on `missions` of the trainer's validation seed.
fn validate(
    env: &EnvConfig,
    generator: &GeneratorConfig,
    file: &PolicyFile,
    missions: u64,
) -> Result<Summary> {
    let choice = PolicyChoice::learned(file.name.clone(), Arc::new(file.clone()))?;
    let source = Source::Random {
        generator,
        seed: VALIDATION_SEED,
        episodes: missions,
    };
    summary(
        &source,
        env,
        &|_| choice.build(),
        &indicatif::ProgressBar::hidden(),
    )
}

/// `cfg.epochs` passes over the standardised observations of `data` and their targets in
/// shuffled minibatches (each refused row [`DistilConfig::refused_weight`] times a pass), the
/// ranking loss weighted by `ranking`; returns the mean loss of the last pass.
fn fit(
    learner: &mut Learner,
    data: &Data,
    inputs: usize,
    n_actions: usize,
    ranking: f32,
    cfg: &DistilConfig,
    rng: &mut WorldRng,
) -> f64 {
    let (xs, q) = (&data.obs, &data.q);
    let mut order = pass_order(&data.refused, cfg.refused_weight);
    let rows = order.len();
    let (mut bx, mut by) = (Vec::new(), Vec::new());
    let mut loss = f64::NAN;
    for _ in 0..cfg.epochs {
        // Fisher-Yates with the run's generator.
        for i in (1..rows).rev() {
            let j = rng.random_range(0..=i);
            order.swap(i, j);
        }
        let (mut sum, mut steps) = (0.0f64, 0u64);
        for chunk in order.chunks_exact(cfg.batch) {
            bx.clear();
            by.clear();
            for &r in chunk {
                bx.extend_from_slice(&xs[r * inputs..(r + 1) * inputs]);
                by.extend_from_slice(&q[r * n_actions..(r + 1) * n_actions]);
            }
            sum += f64::from(learner.step_regress(&bx, &by, ranking));
            steps += 1;
        }
        loss = sum / steps.max(1) as f64;
    }
    loss
}

/// The rows of one pass before shuffling: every row once, a refused one `weight` times.
fn pass_order(refused: &[bool], weight: u32) -> Vec<usize> {
    let mut order: Vec<usize> = (0..refused.len()).collect();
    for _ in 1..weight {
        order.extend((0..refused.len()).filter(|&r| refused[r]));
    }
    order
}

/// What a run produced.
pub struct DistilOutcome {
    /// The student after the last round.
    pub policy: PolicyFile,
    /// One report a round.
    pub rounds: Vec<RoundReport>,
}

/// Distils `teacher` into a new network. Writes each round's student to
/// `dir/round-K.json` and the round reports to `dir/distil.csv` when `dir` is given;
/// `report` is called after every round.
pub fn distil(
    cfg: &DistilConfig,
    teacher: &PolicyFile,
    dir: Option<&Path>,
    meta: BTreeMap<String, String>,
    report: &mut dyn FnMut(&RoundReport),
) -> Result<DistilOutcome> {
    cfg.validate()?;
    let t = Teacher {
        net: teacher.network().context("the teacher's network")?,
        standardizer: teacher.standardizer.clone(),
    };
    let env = teacher.env.for_evaluation();
    let student_sensing = student_env(cfg, teacher).sensing;
    let inputs = student_inputs(cfg, &env, &student_sensing, t.standardizer.mean.len());
    let n_actions = t.net.outputs();
    let device = burn::tensor::Device::flex().autodiff();
    let mut init_rng = WorldRng::seed_from_u64(cfg.seed);
    let model = QNetwork::new(
        inputs,
        &cfg.hidden,
        n_actions,
        teacher.algo.dueling(),
        &mut init_rng,
        &device,
    );
    let mut learner = Learner::new(
        model,
        &device,
        LearnerConfig {
            lr: cfg.lr,
            l2: 0.0,
            adam_epsilon: 1e-8,
            loss: Loss::Mse,
            expert_margin: 0.0,
            expert_weight: 0.0,
        },
    );
    let mut shuffle_rng = stream(cfg.seed ^ 0x0d15_7111, 0);
    let mut data = Data::default();
    let mut student: Option<Student> = None;
    let mut standardizer: Option<Standardizer> = None;
    let mut target_scale: Option<(f32, f32, f32)> = None;
    let mut reports = Vec::new();
    if let Some(d) = dir {
        std::fs::create_dir_all(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let csv_path = dir.map(|d| d.join("distil.csv"));
    if let Some(p) = &csv_path {
        std::fs::write(p, format!("{}\n", RoundReport::CSV_HEADER))
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    let mut last: Option<PolicyFile> = None;
    for round in 0..cfg.rounds {
        let first = u64::from(round) * cfg.missions;
        let flights: Vec<Flight> = (first..first + cfg.missions)
            .into_par_iter()
            .map(|k| {
                fly(&env, &student_sensing, cfg, &t, student.as_ref(), k)
                    .with_context(|| format!("mission {k}"))
            })
            .collect::<Result<_>>()?;
        let mut tally = Tally::default();
        let (mut agreed, mut decided) = (0u64, 0u64);
        let (mut regret, mut random_regret) = (0.0f64, 0.0f64);
        let mut fresh = Data::default();
        for f in flights {
            tally.add(&f.outcome);
            agreed += f.agreed;
            decided += f.decided;
            regret += f.regret;
            random_regret += f.random_regret;
            fresh.obs.extend_from_slice(&f.data.obs);
            fresh.q.extend_from_slice(&f.data.q);
            fresh.refused.extend_from_slice(&f.data.refused);
        }
        let added = fresh.q.len() / n_actions;
        // Both fixed by round 0's data.
        let std_ = standardizer
            .get_or_insert_with(|| standardizer_of(&fresh.obs, inputs))
            .clone();
        // The teacher's values are in reward units (hundreds): the student fits them shifted
        // and scaled to unit spread, and the scale is folded back into its output layer.
        let (shift, scale, ranking) = *target_scale.get_or_insert_with(|| {
            let (shift, scale) = scale_of(&fresh.q);
            let spread = centred_spread(&fresh.q, n_actions);
            (
                shift,
                scale,
                (cfg.ranking * f64::from(scale / spread).powi(2)) as f32,
            )
        });
        // The round's data joins the rest standardised and scaled, as the student fits it.
        for row in fresh.obs.chunks_exact_mut(inputs) {
            std_.apply(row);
        }
        fresh.q.iter_mut().for_each(|q| *q = (*q - shift) / scale);
        data.obs.append(&mut fresh.obs);
        data.q.append(&mut fresh.q);
        data.refused.append(&mut fresh.refused);
        let rows = data.q.len() / n_actions;
        anyhow::ensure!(
            rows >= cfg.batch,
            "round {round}: {rows} observations is less than one batch"
        );
        let loss = crate::train::on_own_pool(|| {
            fit(
                &mut learner,
                &data,
                inputs,
                n_actions,
                ranking,
                cfg,
                &mut shuffle_rng,
            )
        });
        let s = Student {
            net: unscaled(learner.folded(), shift, scale),
            standardizer: std_,
        };
        let file = export(cfg, teacher, &s, meta.clone());
        let val = validate(&env, &cfg.generator, &file, cfg.validate)?;
        let collected = tally.summary();
        let per_decision = |x: f64| {
            if decided > 0 {
                x / decided as f64
            } else {
                f64::NAN
            }
        };
        let r = RoundReport {
            round,
            driver: if student.is_some() {
                "student"
            } else {
                "teacher"
            },
            added,
            total: rows,
            collect_sr: collected.sr,
            agreement: per_decision(agreed as f64),
            regret: per_decision(regret),
            random_regret: per_decision(random_regret),
            loss,
            val_sr: val.sr,
            val_dr: val.dr,
            val_cr: val.cr,
            val_zone: val.zone_rate,
        };
        if let Some(d) = dir {
            let path: PathBuf = d.join(format!("round-{round}.json"));
            std::fs::write(&path, file.to_json())
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        if let Some(p) = &csv_path {
            use std::io::Write;
            let mut f = std::fs::OpenOptions::new()
                .append(true)
                .open(p)
                .with_context(|| format!("cannot append to {}", p.display()))?;
            writeln!(f, "{}", r.csv_row())?;
        }
        report(&r);
        reports.push(r);
        student = Some(s);
        last = Some(file);
    }
    Ok(DistilOutcome {
        policy: last.expect("at least one round"),
        rounds: reports,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped d3qn-s1, the teacher of these tests.
    fn d3qn_s1() -> PolicyFile {
        PolicyFile::from_json(include_str!("../../static/policies/d3qn-s1.json")).unwrap()
    }

    /// A run of one round of two missions and one pass, a tiny student: what a student's file
    /// records, not how well it learns.
    fn one_short_round(name: &str, generator: GeneratorConfig) -> DistilConfig {
        let mut cfg = DistilConfig::new(name, generator);
        cfg.rounds = 1;
        cfg.missions = 2;
        cfg.epochs = 1;
        cfg.batch = 16;
        cfg.hidden = vec![8, 8];
        cfg.validate = 1;
        cfg
    }

    #[test]
    fn the_standardiser_of_the_data_maps_it_to_zero_mean_unit_spread() {
        let obs = [1.0f32, 5.0, 3.0, 5.0, 2.0, 5.0];
        let s = standardizer_of(&obs, 2);
        assert!((s.mean[0] - 2.0).abs() < 1e-6);
        assert!((s.std[0] - (2.0f32 / 3.0).sqrt()).abs() < 1e-6);
        // A constant feature keeps σ = 1 (maps to 0).
        assert_eq!((s.mean[1], s.std[1]), (5.0, 1.0));
    }

    #[test]
    fn the_output_scale_is_folded_into_the_last_layer() {
        use uav_core::qnet::Dense;
        let net = QNet::new(vec![Dense {
            inputs: 2,
            outputs: 2,
            weights: vec![1.0, 2.0, 3.0, 4.0],
            bias: vec![0.5, -0.5],
        }]);
        let back = unscaled(net.clone(), 10.0, 3.0);
        let (mut s1, mut y, mut q) = (Scratch::default(), [0.0f32; 2], [0.0f32; 2]);
        net.forward(&[1.0, -2.0], &mut s1, &mut y);
        back.forward(&[1.0, -2.0], &mut s1, &mut q);
        for k in 0..2 {
            assert!((q[k] - (3.0 * y[k] + 10.0)).abs() < 1e-5, "{q:?} vs {y:?}");
        }
        let (m, s) = scale_of(&[1.0, 3.0, 1.0, 3.0]);
        assert_eq!((m, s), (2.0, 1.0));
        // Rows (1, 3) and (5, 5): centred (−1, 1) and (0, 0), RMS √(2/4).
        assert!((centred_spread(&[1.0, 3.0, 5.0, 5.0], 2) - 0.5f32.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn a_short_run_learns_the_teachers_decisions_and_is_deterministic() {
        let teacher = d3qn_s1();
        let mut cfg = DistilConfig::new("student", GeneratorConfig::default());
        cfg.rounds = 2;
        cfg.missions = 64;
        cfg.epochs = 20;
        cfg.batch = 64;
        cfg.lr = 1e-3;
        cfg.hidden = vec![64, 64];
        cfg.validate = 4;
        let mut meta = BTreeMap::new();
        meta.insert("command".to_string(), "test".to_string());
        let run = || distil(&cfg, &teacher, None, meta.clone(), &mut |_| {}).unwrap();
        let a = run();
        assert_eq!(a.rounds.len(), 2);
        assert_eq!(a.rounds[0].driver, "teacher");
        assert!(a.rounds[0].agreement.is_nan());
        // Round 1 is flown by the student fitted to round 0 (4 000 observations): its
        // decisions lose less of the teacher's value than random ones would in the same states
        // (an untrained student's ratio is about 1; this one's 0.69).
        let (regret, random) = (a.rounds[1].regret, a.rounds[1].random_regret);
        assert!(
            regret < 0.8 * random,
            "regret {regret} against random {random}"
        );
        assert!(a.rounds[1].total > a.rounds[0].total);
        // The student's file: the teacher's world and action set, the student's own shape.
        let p = PolicyFile::from_json(&a.policy.to_json()).expect("the student's file loads");
        assert_eq!(p.env, teacher.env);
        assert_eq!(p.actions, teacher.actions);
        assert_eq!(p.name, "student");
        assert_eq!(p.layers[0].outputs, 64);
        assert!(p.meta["distilled_from"].starts_with("d3qn-s1 (2 rounds of 64 missions"));
        // Same settings, same student.
        assert_eq!(run().policy, a.policy);
    }

    #[test]
    fn a_blind_student_sees_no_other_uav_and_says_so() {
        let teacher = d3qn_s1();
        let mut cfg = DistilConfig::new("blind", GeneratorConfig::default());
        cfg.rounds = 1;
        cfg.missions = 4;
        cfg.epochs = 1;
        cfg.batch = 32;
        cfg.hidden = vec![16, 16];
        cfg.validate = 2;
        cfg.blind = true;
        let out = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {}).unwrap();
        let p = out.policy;
        assert!(teacher.env.sensing.sense_others);
        assert!(!p.env.sensing.sense_others);
        assert_eq!(p.env.reward.alpha2, 0.0);
        assert_eq!(p.env.others, teacher.env.others);
        assert!(p.meta["distilled_from"].contains("blind to the other UAVs"));
        // With another UAV 4 away, its observation is that of an empty sky; the teacher's is
        // not.
        let env = p.env.for_evaluation();
        let mut s = generate(&GeneratorConfig::default(), &mut stream(3, 0)).unwrap();
        s.others[0].start = s.uav.start + uav_core::geometry::Vec2::new(4.0, 4.0);
        let mut alone = s.clone();
        alone.others.clear();
        let look = |scenario: &uav_core::scenario::Scenario, sensing: &SensingConfig| {
            let w = World::new(&env, scenario).unwrap();
            let mut out = Vec::new();
            Observer::new().observe_as(&w, sensing, SensingNoise::default(), None, &mut out);
            out
        };
        assert_eq!(look(&s, &p.env.sensing), look(&alone, &p.env.sensing));
        assert_ne!(
            look(&s, &teacher.env.sensing),
            look(&alone, &teacher.env.sensing)
        );
    }

    #[test]
    fn a_student_of_another_setting_records_it_and_keeps_the_teachers_rewards() {
        let teacher = d3qn_s1();
        let mut cfg = one_short_round("s3-student", GeneratorConfig::for_setting(Setting::S3));
        cfg.setting = Some(Setting::S3);
        cfg.shield = Some(ShieldConfig { margin: 4.0 });
        cfg.refused_weight = 3;
        let p = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {})
            .unwrap()
            .policy;
        assert_eq!(teacher.setting, Setting::S1);
        assert_eq!(p.setting, Setting::S3);
        assert_eq!(p.env.reward, teacher.env.reward);
        let from = &p.meta["distilled_from"];
        assert!(
            from.starts_with(
                "d3qn-s1 behind the shield (margin 4), the states where it refused an action \
                 counted 3 times, on setting s3's missions (T_t 200 s)"
            ),
            "{from}"
        );
        // The teacher's own setting and the default margin add nothing to the record.
        cfg.setting = Some(Setting::S1);
        cfg.generator = GeneratorConfig::default();
        cfg.shield = Some(ShieldConfig::default());
        cfg.refused_weight = 1;
        let p = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {})
            .unwrap()
            .policy;
        assert_eq!(p.setting, Setting::S1);
        assert!(
            p.meta["distilled_from"].starts_with("d3qn-s1 behind the shield (1 rounds"),
            "{}",
            p.meta["distilled_from"]
        );
    }

    #[test]
    fn a_student_of_another_layout_observes_with_it_and_says_so() {
        let teacher = d3qn_s1();
        let mut cfg = one_short_round("all", GeneratorConfig::default());
        cfg.layout = Some(ObservationLayout::GuardedAll);
        let p = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {})
            .unwrap()
            .policy;
        assert_ne!(teacher.env.sensing.layout, ObservationLayout::GuardedAll);
        assert_eq!(p.env.sensing.layout, ObservationLayout::GuardedAll);
        let inputs = observation_len(&p.env);
        assert_eq!(inputs, 139);
        assert_eq!(p.layers[0].inputs, inputs);
        assert_eq!(p.standardizer.mean.len(), inputs);
        assert!(
            p.meta["distilled_from"].starts_with(
                "d3qn-s1, the student observing with layout \"guarded-all\" (1 rounds"
            ),
            "{}",
            p.meta["distilled_from"]
        );
        PolicyFile::from_json(&p.to_json()).expect("the student's file loads");
    }

    #[test]
    fn a_noisy_student_sees_noise_where_the_teacher_labels_the_truth() {
        let file = d3qn_s1();
        let teacher = Teacher {
            net: file.network().unwrap(),
            standardizer: file.standardizer.clone(),
        };
        let env = file.env.for_evaluation();
        let mut cfg = DistilConfig::new("noisy", GeneratorConfig::default());
        cfg.epsilon = 0.0;
        let clean = fly(&env, &env.sensing, &cfg, &teacher, None, 0).unwrap();
        cfg.noise = 5.0;
        let noisy = fly(&env, &env.sensing, &cfg, &teacher, None, 0).unwrap();
        let inputs = teacher.standardizer.mean.len();
        // The teacher flies both (no student yet) and sees the truth: the same states, labelled
        // alike. The student's view of them differs where other UAVs are sensed, never in the
        // own block.
        assert_eq!(clean.data.q, noisy.data.q);
        assert_ne!(clean.data.obs, noisy.data.obs);
        for (a, b) in clean
            .data
            .obs
            .chunks_exact(inputs)
            .zip(noisy.data.obs.chunks_exact(inputs))
        {
            assert_eq!(a[..4], b[..4], "the own block is not noisy");
        }
        // Deterministic: the same mission, the same noise.
        let again = fly(&env, &env.sensing, &cfg, &teacher, None, 0).unwrap();
        assert_eq!(again.data.obs, noisy.data.obs);
        cfg.noise = f64::NAN;
        assert!(cfg.validate().unwrap_err().to_string().starts_with("noise"));
    }

    #[test]
    fn refused_rows_count_as_often_as_their_weight_says() {
        let refused = [false, true, false, true];
        assert_eq!(pass_order(&refused, 1), vec![0, 1, 2, 3]);
        assert_eq!(pass_order(&refused, 3), vec![0, 1, 2, 3, 1, 3, 1, 3]);
        let mut c = DistilConfig::new("x", GeneratorConfig::default());
        c.refused_weight = 0;
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .starts_with("refused_weight")
        );
    }

    #[test]
    fn refused_actions_are_labelled_below_the_allowed_ones() {
        // Actions 0 and 2 allowed: 1 (the teacher's favourite) and 3 go below min(4, 2) − 5.
        let mut q = [4.0f32, 9.0, 2.0, -10.0];
        below_refused(&mut q, 0b0101, 5.0);
        assert_eq!(q, [4.0, -3.0, 2.0, -10.0]);
        assert_eq!(argmax(&q), 0);
        assert_eq!(
            argmax(&q),
            uav_core::shield::argmax_masked(&[4.0, 9.0, 2.0, -10.0], 0b0101)
        );
    }

    #[test]
    fn bad_settings_name_the_field() {
        let g = GeneratorConfig::default();
        let mut c = DistilConfig::new("x", g.clone());
        c.epsilon = 1.5;
        assert!(c.validate().unwrap_err().to_string().starts_with("epsilon"));
        let mut c = DistilConfig::new("x", g.clone());
        c.rounds = 0;
        assert!(c.validate().unwrap_err().to_string().starts_with("rounds"));
        let mut c = DistilConfig::new("x", g.clone());
        c.hidden = vec![];
        assert!(c.validate().unwrap_err().to_string().starts_with("hidden"));
        for margin in [-1.0, f64::NAN, f64::INFINITY] {
            let mut c = DistilConfig::new("x", g.clone());
            c.shield = Some(ShieldConfig { margin });
            let e = c.validate().unwrap_err().to_string();
            assert!(e.starts_with("shield.margin"), "{e}");
        }
        let mut c = DistilConfig::new("x", g);
        c.shield = Some(ShieldConfig { margin: 0.0 });
        assert!(c.validate().is_ok());
    }
}
