//! A round's figures (`distil.csv`) and the greedy validation of a student on the trainer's
//! validation seed.

use anyhow::Result;
use uav_core::EnvConfig;
use uav_core::config::GeneratorConfig;
use uav_core::metrics::Summary;
use uav_core::policy::PolicyChoice;

use crate::evaluate::{Source, summary};
use crate::train::export::VALIDATION_SEED;

/// One round's figures (a row of `distil.csv`).
#[derive(Clone, Debug, serde::Serialize)]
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

/// The validation missions: `missions` of the trainer's validation seed.
pub(super) fn validation_source(generator: &GeneratorConfig, missions: u64) -> Source<'_> {
    Source::Random {
        generator,
        seed: VALIDATION_SEED,
        episodes: missions,
    }
}

/// Greedy validation of a policy on `source`'s missions, all of them (in parallel).
pub(super) fn validate(source: &Source, env: &EnvConfig, choice: &PolicyChoice) -> Result<Summary> {
    summary(source, env, &|_| choice.build(), &|_| {})
}
