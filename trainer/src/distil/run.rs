//! A distillation run as a resumable state machine: [`Distillation::advance`] does a bounded
//! amount of work (missions flown, minibatches fitted or validation chunks flown) and returns,
//! so a caller that must answer messages between pieces (the browser's training worker) runs
//! the computation [`super::distil`] runs in one go. Every piece is done in the same order
//! whatever the budget: a run advanced in pieces gives the same weights and reports whatever
//! their size. It differs from one advanced a phase at a time only in where the fit runs (see
//! [`Distillation::advance`]), which shifts BatchNorm's running statistics.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use rand::RngExt;
use rayon::prelude::*;
use uav_core::EnvConfig;
use uav_core::config::SensingConfig;
use uav_core::metrics::Tally;
use uav_core::observation::observation_len;
use uav_core::policy::PolicyChoice;
use uav_core::qnet::{PolicyFile, Standardizer};
use uav_core::rng::{SeedableRng, WorldRng, stream};

use super::collect::{Data, Flight, fly};
use super::export::{export, unscaled};
use super::fit::{centred_spread, pass_order, scale_of, standardizer_of};
use super::validation::{RoundReport, validate, validation_source};
use super::{DistilConfig, Student, Teacher, student_env, student_inputs};
use crate::evaluate::{ChunkedRun, Source};
use crate::train::Loss;
use crate::train::learner::{Learner, LearnerConfig};
use crate::train::net::QNetwork;

/// What a run is doing now.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Flying the round's missions for data (units: missions).
    Collect,
    /// Fitting the student to the data (units: minibatches, over every epoch).
    Fit,
    /// Flying the round's student greedily on the validation missions (units: chunks of
    /// [`crate::evaluate::LOCKSTEP`] missions).
    Validate,
    /// Every round is done.
    Done,
}

/// Where a run stands: the phase of its current round and how far into it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Standing {
    /// The round under way (the number of rounds once done).
    pub round: u32,
    /// Its phase.
    pub phase: Phase,
    /// Units of the phase done.
    pub done: u64,
    /// Units of the phase in all.
    pub total: u64,
    /// Missions flown for data so far, every round.
    pub missions: u64,
    /// Minibatch steps taken so far, every round.
    pub steps: u64,
    /// Mean loss of the minibatches of the current (or last) epoch so far; NaN before any.
    pub loss: f64,
}

/// A finished round: its figures and its student.
pub struct RoundDone {
    /// The round's row of `distil.csv`.
    pub report: RoundReport,
    /// The student after it, as a policy file.
    pub policy: PolicyFile,
}

/// The fit's position: the epoch, its shuffled order and the next minibatch.
struct FitState {
    order: Vec<usize>,
    epoch: u32,
    next: usize,
    sum: f64,
    steps: u64,
    loss: f64,
    ranking: f32,
}

/// Figures of the round's collection, kept until its report.
#[derive(Default)]
struct Collected {
    tally: Tally,
    agreed: u64,
    decided: u64,
    regret: f64,
    random_regret: f64,
    added: usize,
    /// Mean loss of the fit's last epoch.
    loss: f64,
}

/// The validation's position: the round's student and its flight.
struct ValidateState {
    file: PolicyFile,
    run: ChunkedRun,
}

enum Stage {
    Collect { next: u64, flights: Vec<Flight> },
    Fit(FitState),
    Validate(Box<ValidateState>),
    Done,
}

/// A distillation run (see [`super`]), advanced a piece at a time.
pub struct Distillation {
    cfg: DistilConfig,
    teacher_file: PolicyFile,
    teacher: Teacher,
    meta: BTreeMap<String, String>,
    env: EnvConfig,
    student_sensing: SensingConfig,
    inputs: usize,
    n_actions: usize,
    learner: Learner,
    shuffle_rng: WorldRng,
    data: Data,
    student: Option<Student>,
    standardizer: Option<Standardizer>,
    target_scale: Option<(f32, f32, f32)>,
    collected: Collected,
    round: u32,
    stage: Stage,
    missions: u64,
    steps: u64,
    last: Option<PolicyFile>,
}

impl Distillation {
    /// A run of `cfg` distilling `teacher` (or, with [`DistilConfig::planner_teacher`], the
    /// planner in the teacher file's environment); `meta` goes into every student's file.
    pub fn new(
        cfg: &DistilConfig,
        teacher: &PolicyFile,
        meta: BTreeMap<String, String>,
    ) -> Result<Self> {
        cfg.validate()?;
        let t = Teacher {
            net: teacher.network().context("the teacher's network")?,
            standardizer: teacher.standardizer.clone(),
        };
        let mut env = teacher.env.for_evaluation();
        if let Some(layout) = cfg.teacher_layout {
            let own = observation_len(&env);
            env.sensing.layout = layout;
            anyhow::ensure!(
                observation_len(&env) == own,
                "teacher_layout: the teacher's network takes {own} inputs, layout {layout:?} gives {}",
                observation_len(&env)
            );
        }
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
        let learner = Learner::new(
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
        Ok(Self {
            cfg: cfg.clone(),
            teacher_file: teacher.clone(),
            teacher: t,
            meta,
            env,
            student_sensing,
            inputs,
            n_actions,
            learner,
            shuffle_rng: stream(cfg.seed ^ 0x0d15_7111, 0),
            data: Data::default(),
            student: None,
            standardizer: None,
            target_scale: None,
            collected: Collected::default(),
            round: 0,
            stage: Stage::Collect {
                next: 0,
                flights: Vec::new(),
            },
            missions: 0,
            steps: 0,
            last: None,
        })
    }

    /// The run's settings.
    pub fn config(&self) -> &DistilConfig {
        &self.cfg
    }

    /// Whether every round is done.
    pub fn is_done(&self) -> bool {
        matches!(self.stage, Stage::Done)
    }

    /// The student after the last finished round, if one has finished.
    pub fn latest(&self) -> Option<&PolicyFile> {
        self.last.as_ref()
    }

    /// The greedy validation (the rounds' missions) of the network as initialised, seeing the
    /// observations unstandardised: the baseline a round's student is measured against. Leaves
    /// the run as it was.
    pub fn validate_untrained(&self) -> Result<uav_core::metrics::Summary> {
        let mut file = self.teacher_file.clone();
        file.name = format!("{} (untrained)", self.cfg.name);
        file.layers = self.learner.folded().to_layer_files();
        file.standardizer = Standardizer {
            mean: vec![0.0; self.inputs],
            std: vec![1.0; self.inputs],
        };
        file.env = student_env(&self.cfg, &self.teacher_file);
        file.meta = BTreeMap::new();
        let choice = PolicyChoice::learned(file.name.clone(), std::sync::Arc::new(file))?;
        validate(&self.validation(), &self.env, &choice)
    }

    /// Where the run stands.
    pub fn standing(&self) -> Standing {
        let (phase, done, total, loss) = match &self.stage {
            Stage::Collect { next, .. } => (Phase::Collect, *next, self.cfg.missions, f64::NAN),
            Stage::Fit(f) => {
                let per_epoch = (f.order.len() / self.cfg.batch) as u64;
                let done = u64::from(f.epoch) * per_epoch + (f.next / self.cfg.batch) as u64;
                let loss = if f.steps > 0 {
                    f.sum / f.steps as f64
                } else {
                    f.loss
                };
                (
                    Phase::Fit,
                    done,
                    u64::from(self.cfg.epochs) * per_epoch,
                    loss,
                )
            }
            Stage::Validate(v) => {
                let (done, total) = v.run.progress();
                (Phase::Validate, done, total, f64::NAN)
            }
            Stage::Done => (Phase::Done, 0, 0, f64::NAN),
        };
        Standing {
            round: self.round,
            phase,
            done,
            total,
            missions: self.missions,
            steps: self.steps,
            loss,
        }
    }

    /// Does up to `units` units of the current phase (all of it with `None`: the missions
    /// flown and the validation chunks then in parallel, the fit on a one-thread pool of its
    /// own), moving to the next phase when this one is finished; returns the round's figures
    /// and student when that ends a round. Runs advanced only with `Some` give the same
    /// weights whatever the sizes; a run advanced with `None` (`trainer-cli distil`'s) fits on
    /// a fresh thread each round, and burn keeps BatchNorm's newest running statistics per
    /// thread, so its weights differ from theirs in the last bits.
    pub fn advance(&mut self, units: Option<u64>) -> Result<Option<RoundDone>> {
        match std::mem::replace(&mut self.stage, Stage::Done) {
            Stage::Collect { next, mut flights } => {
                let end = units.map_or(self.cfg.missions, |u| {
                    (next + u.max(1)).min(self.cfg.missions)
                });
                let first = u64::from(self.round) * self.cfg.missions;
                let flown: Vec<Flight> = (first + next..first + end)
                    .into_par_iter()
                    .map(|k| {
                        fly(
                            &self.env,
                            &self.student_sensing,
                            &self.cfg,
                            &self.teacher,
                            self.student.as_ref(),
                            k,
                        )
                        .with_context(|| format!("mission {k}"))
                    })
                    .collect::<Result<_>>()?;
                self.missions += end - next;
                flights.extend(flown);
                self.stage = if end == self.cfg.missions {
                    Stage::Fit(self.absorb(flights)?)
                } else {
                    Stage::Collect { next: end, flights }
                };
                Ok(None)
            }
            Stage::Fit(mut f) => {
                // The whole fit on a private one-thread pool (as the trainer has always run
                // it: a fresh thread each round); a piece of it on the calling thread, so a
                // run advanced in pieces is one thread's work, in wasm32 as natively. The two
                // differ in BatchNorm's running statistics: burn's `RunningState` keeps its
                // newest update per thread until that thread reads it again, so the network
                // folded on the caller after a pooled fit carries the statistics one step
                // behind, and the next round's first steps read them late.
                let finished = match units {
                    None => crate::train::on_own_pool(|| self.fit_some(&mut f, u64::MAX)),
                    Some(u) => self.fit_some(&mut f, u.max(1)),
                };
                self.stage = if finished {
                    Stage::Validate(Box::new(self.start_validation(f.loss)?))
                } else {
                    Stage::Fit(f)
                };
                Ok(None)
            }
            Stage::Validate(mut v) => {
                let source = self.validation();
                let val = match units {
                    None => validate(&source, &self.env, v.run.choice())?,
                    Some(u) => {
                        if !v.run.fly(&source, &self.env, u)? {
                            self.stage = Stage::Validate(v);
                            return Ok(None);
                        }
                        v.run.summary()
                    }
                };
                Ok(Some(self.end_round(v.file, val)))
            }
            Stage::Done => Ok(None),
        }
    }

    /// Folds the round's flights into the data (standardised and scaled as the student fits
    /// them: both fixed by round 0's data) and starts the fit.
    fn absorb(&mut self, flights: Vec<Flight>) -> Result<FitState> {
        let (inputs, n_actions) = (self.inputs, self.n_actions);
        let mut c = Collected::default();
        let mut fresh = Data::default();
        for f in flights {
            c.tally.add(&f.outcome);
            c.agreed += f.agreed;
            c.decided += f.decided;
            c.regret += f.regret;
            c.random_regret += f.random_regret;
            fresh.obs.extend_from_slice(&f.data.obs);
            fresh.q.extend_from_slice(&f.data.q);
            fresh.refused.extend_from_slice(&f.data.refused);
        }
        c.added = fresh.q.len() / n_actions;
        let std_ = self
            .standardizer
            .get_or_insert_with(|| standardizer_of(&fresh.obs, inputs))
            .clone();
        // The teacher's values are in reward units (hundreds): the student fits them shifted
        // and scaled to unit spread, and the scale is folded back into its output layer.
        let ranking_weight = self.cfg.ranking;
        let (shift, scale, ranking) = *self.target_scale.get_or_insert_with(|| {
            let (shift, scale) = scale_of(&fresh.q);
            let spread = centred_spread(&fresh.q, n_actions);
            (
                shift,
                scale,
                (ranking_weight * f64::from(scale / spread).powi(2)) as f32,
            )
        });
        for row in fresh.obs.chunks_exact_mut(inputs) {
            std_.apply(row);
        }
        fresh.q.iter_mut().for_each(|q| *q = (*q - shift) / scale);
        self.data.obs.append(&mut fresh.obs);
        self.data.q.append(&mut fresh.q);
        self.data.refused.append(&mut fresh.refused);
        let rows = self.data.q.len() / n_actions;
        anyhow::ensure!(
            rows >= self.cfg.batch,
            "round {}: {rows} observations is less than one batch",
            self.round
        );
        self.collected = c;
        Ok(FitState {
            order: pass_order(&self.data.refused, self.cfg.refused_weight),
            epoch: 0,
            next: 0,
            sum: 0.0,
            steps: 0,
            loss: f64::NAN,
            ranking,
        })
    }

    /// Up to `budget` minibatch steps of the fit ([`super::fit::fit`]'s passes, resumable);
    /// returns whether the fit is finished.
    fn fit_some(&mut self, f: &mut FitState, budget: u64) -> bool {
        let (inputs, n_actions, batch) = (self.inputs, self.n_actions, self.cfg.batch);
        let (mut bx, mut by) = (Vec::new(), Vec::new());
        let mut left = budget;
        while f.epoch < self.cfg.epochs && left > 0 {
            if f.next == 0 {
                // Fisher-Yates with the run's generator, at each epoch's start.
                for i in (1..f.order.len()).rev() {
                    let j = self.shuffle_rng.random_range(0..=i);
                    f.order.swap(i, j);
                }
                f.sum = 0.0;
                f.steps = 0;
            }
            while f.next + batch <= f.order.len() && left > 0 {
                bx.clear();
                by.clear();
                for &r in &f.order[f.next..f.next + batch] {
                    bx.extend_from_slice(&self.data.obs[r * inputs..(r + 1) * inputs]);
                    by.extend_from_slice(&self.data.q[r * n_actions..(r + 1) * n_actions]);
                }
                f.sum += f64::from(self.learner.step_regress(&bx, &by, f.ranking));
                f.steps += 1;
                f.next += batch;
                self.steps += 1;
                left -= 1;
            }
            if f.next + batch > f.order.len() {
                f.loss = f.sum / f.steps.max(1) as f64;
                f.epoch += 1;
                f.next = 0;
            }
        }
        f.epoch == self.cfg.epochs
    }

    /// The fitted student as a policy file, and its validation ahead.
    fn start_validation(&mut self, loss: f64) -> Result<ValidateState> {
        let (shift, scale, _) = self.target_scale.expect("set by absorb");
        let s = Student {
            net: unscaled(self.learner.folded(), shift, scale),
            standardizer: self.standardizer.clone().expect("set by absorb"),
        };
        let file = export(&self.cfg, &self.teacher_file, &s, self.meta.clone());
        self.student = Some(s);
        self.collected.loss = loss;
        let choice = PolicyChoice::learned(file.name.clone(), std::sync::Arc::new(file.clone()))?;
        let run = ChunkedRun::new(choice, &self.validation());
        Ok(ValidateState { file, run })
    }

    /// The validation missions of every round.
    fn validation(&self) -> Source<'_> {
        validation_source(&self.cfg.generator, self.cfg.validate)
    }

    /// The round's report; the next round's collection (or the end) ahead.
    fn end_round(&mut self, file: PolicyFile, val: uav_core::metrics::Summary) -> RoundDone {
        let c = std::mem::take(&mut self.collected);
        let per_decision = |x: f64| {
            if c.decided > 0 {
                x / c.decided as f64
            } else {
                f64::NAN
            }
        };
        let report = RoundReport {
            round: self.round,
            driver: if self.round > 0 { "student" } else { "teacher" },
            added: c.added,
            total: self.data.q.len() / self.n_actions,
            collect_sr: c.tally.summary().sr,
            agreement: per_decision(c.agreed as f64),
            regret: per_decision(c.regret),
            random_regret: per_decision(c.random_regret),
            loss: c.loss,
            val_sr: val.sr,
            val_dr: val.dr,
            val_cr: val.cr,
            val_zone: val.zone_rate,
        };
        self.round += 1;
        self.stage = if self.round == self.cfg.rounds {
            Stage::Done
        } else {
            Stage::Collect {
                next: 0,
                flights: Vec::new(),
            }
        };
        self.last = Some(file.clone());
        RoundDone {
            report,
            policy: file,
        }
    }
}
