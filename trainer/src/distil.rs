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

use anyhow::{Context, Result};
use uav_core::EnvConfig;
use uav_core::config::{GeneratorConfig, ObservationLayout, SensingConfig, Setting};
use uav_core::observation::observation_len;
use uav_core::policy::PlannerConfig;
use uav_core::qnet::{PolicyFile, QNet, Standardizer};
use uav_core::shield::ShieldConfig;

mod collect;
mod export;
mod fit;
mod run;
mod validation;

#[cfg(test)]
use collect::below_refused;
pub use run::{Distillation, Phase, RoundDone, Standing};
pub use validation::RoundReport;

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
    /// The layout the teacher observes through, when it is not its file's (one of the same
    /// length: e.g. a `guarded-all` teacher flying a team's member through `team`, its own
    /// share of the nodes). Default none (its file's).
    pub teacher_layout: Option<ObservationLayout>,
    /// Label with the planner's action scores instead of the teacher network's values: each
    /// member's planner of this config (`split`: the team planner) scores every action, and
    /// the labels are the scores less the best one, clipped at `-PLANNER_CLIP` (the teacher
    /// file then only gives the environment: the observation, the rewards recorded). Default
    /// none (the teacher network's values).
    pub planner_teacher: Option<PlannerConfig>,
}

/// How far below the planner's best action a label goes at most (score units: seconds to go,
/// 100 for a change of heading, 10^4 and more for a landing or a zone).
pub const PLANNER_CLIP: f32 = 20.0;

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
            teacher_layout: None,
            planner_teacher: None,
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

/// [`DistilConfig::shield_gap`]'s default (Q units).
pub const DEFAULT_SHIELD_GAP: f32 = 5.0;

/// Mixed into the run's seed for the student's sensing-noise streams.
const NOISE_SALT: u64 = 0x5e45_0a15;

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

/// What a run produced.
pub struct DistilOutcome {
    /// The student after the last round.
    pub policy: PolicyFile,
    /// One report a round.
    pub rounds: Vec<RoundReport>,
}

/// Distils `teacher` into a new network. Writes each round's student to
/// `dir/round-K.json` and the round reports to `dir/distil.csv` when `dir` is given;
/// `report` is called after every round. The run is a [`Distillation`] advanced a phase at a
/// time (its missions flown in parallel).
pub fn distil(
    cfg: &DistilConfig,
    teacher: &PolicyFile,
    dir: Option<&Path>,
    meta: BTreeMap<String, String>,
    report: &mut dyn FnMut(&RoundReport),
) -> Result<DistilOutcome> {
    let mut run = Distillation::new(cfg, teacher, meta)?;
    if let Some(d) = dir {
        std::fs::create_dir_all(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let csv_path = dir.map(|d| d.join("distil.csv"));
    if let Some(p) = &csv_path {
        std::fs::write(p, format!("{}\n", RoundReport::CSV_HEADER))
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    let mut reports = Vec::new();
    let mut last = None;
    while !run.is_done() {
        let Some(done) = run.advance(None)? else {
            continue;
        };
        let r = done.report;
        if let Some(d) = dir {
            let path: PathBuf = d.join(format!("round-{}.json", r.round));
            std::fs::write(&path, done.policy.to_json())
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
        last = Some(done.policy);
    }
    Ok(DistilOutcome {
        policy: last.expect("at least one round"),
        rounds: reports,
    })
}

#[cfg(test)]
mod tests;
