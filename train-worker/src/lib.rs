//! The browser's training worker: a run of one of the Train panel's recipes
//! ([`BrowserRecipe`]): a [`skyharvest_trainer::distil::Distillation`] (quick) or the paper's
//! D3QN ([`paper::PaperRun`]), advanced a few units at a time by the worker's script
//! (`static/train/worker.js`), which answers the page's pause, resume and stop between pieces
//! and posts the panel's figures, rendered here as HTML ([`panel`], [`paper`]).
//!
//! The training is the library's, the one `trainer-cli distil` and `trainer-cli train` run:
//! the same recipe and seed fly the same missions and gather the same data here as in the
//! terminal (`tests/tests/training_wasm.rs`).

use std::collections::BTreeMap;

use skyharvest_trainer::distil::Distillation;
use skyharvest_trainer::recipes::{BrowserRecipe, RecipeConfig, parse_setting};
use skyharvest_trainer::train::export::VALIDATION_SEED;
use uav_core::qnet::PolicyFile;
use wasm_bindgen::prelude::*;

pub mod panel;
pub mod paper;

use panel::{Facts, Live, RoundPoint};
use paper::PaperRun;

/// What a run is.
enum Job {
    /// A distillation and its finished rounds.
    Quick {
        run: Box<Distillation>,
        rounds: Vec<RoundPoint>,
    },
    /// The paper's D3QN.
    Paper(Box<PaperRun>),
}

/// A training run of the Train panel.
#[wasm_bindgen]
pub struct Training {
    job: Job,
    facts: Facts,
}

impl Training {
    /// A run of `recipe` (an id, e.g. `quick`) with `seed` in `setting` (an id, e.g. `s1`); a
    /// recipe that trains in a policy
    /// file's environment ([`BrowserRecipe::environment_file`]) is given that file's text as
    /// `environment_json`. A distillation validates the untrained network first, the baseline
    /// of its curve (the paper's run does so as its first piece of work).
    pub fn start(
        recipe: &str,
        seed: u64,
        setting: &str,
        environment_json: &str,
    ) -> Result<Self, String> {
        let recipe = BrowserRecipe::parse(recipe).map_err(|e| e.to_string())?;
        let setting = parse_setting(setting).map_err(|e| e.to_string())?;
        let meta = BTreeMap::from([
            ("command".to_string(), recipe.command(seed, setting)),
            (
                "trained_in".to_string(),
                "the browser's training worker (wasm32)".to_string(),
            ),
        ]);
        let mut facts = Facts {
            rounds: 0,
            validate: recipe.validation_missions(),
            validation_seed: VALIDATION_SEED,
            untrained_sr: f64::NAN,
            command: recipe.command(seed, setting),
            eval_command: format!(
                "trainer-cli eval --policy d3qn --weights {}.json --random {} --seed {VALIDATION_SEED}",
                recipe.student_name(seed, setting),
                recipe.validation_missions()
            ),
        };
        let job = match recipe.config(seed, setting) {
            RecipeConfig::Distil(cfg) => {
                let env = PolicyFile::from_json(environment_json)
                    .map_err(|e| format!("{}: {e}", BrowserRecipe::ENVIRONMENT_FILE))?;
                let run = Distillation::new(&cfg, &env, meta).map_err(|e| format!("{e:#}"))?;
                facts.rounds = cfg.rounds;
                facts.untrained_sr = run.validate_untrained().map_err(|e| format!("{e:#}"))?.sr;
                Job::Quick {
                    run: Box::new(run),
                    rounds: Vec::new(),
                }
            }
            RecipeConfig::Train(cfg) => Job::Paper(Box::new(PaperRun::new(*cfg, meta)?)),
        };
        Ok(Self { job, facts })
    }

    /// Does up to `units` units of the current phase, `elapsed_s` seconds into the training;
    /// the round (a distillation's) or validation (the paper run's, counted from 0) it
    /// finished, if it finished one.
    pub fn advance_by(&mut self, units: u64, elapsed_s: f64) -> Result<Option<u32>, String> {
        match &mut self.job {
            Job::Quick { run, rounds } => {
                let done = run.advance(Some(units)).map_err(|e| format!("{e:#}"))?;
                Ok(done.map(|d| {
                    let round = d.report.round;
                    rounds.push(RoundPoint {
                        report: d.report,
                        steps: run.standing().steps,
                        elapsed_s,
                    });
                    round
                }))
            }
            Job::Paper(run) => Ok(run
                .advance(units, elapsed_s)?
                .map(|_| run.validations().len() as u32 - 1)),
        }
    }

    /// A distillation's finished rounds (none for the paper run).
    pub fn rounds(&self) -> &[RoundPoint] {
        match &self.job {
            Job::Quick { rounds, .. } => rounds,
            Job::Paper(_) => &[],
        }
    }

    /// The network of the last round or validation, as a policy file.
    pub fn latest(&self) -> Option<&PolicyFile> {
        match &self.job {
            Job::Quick { run, .. } => run.latest(),
            Job::Paper(run) => run.latest(),
        }
    }
}

#[wasm_bindgen]
impl Training {
    /// A run of `recipe` with `seed` in `setting` (see [`Training::start`]); the error names
    /// what is wrong.
    #[wasm_bindgen(constructor)]
    pub fn new(
        recipe: &str,
        seed: u32,
        setting: &str,
        environment_json: &str,
    ) -> Result<Training, JsError> {
        Self::start(recipe, u64::from(seed), setting, environment_json)
            .map_err(|e| JsError::new(&e))
    }

    /// The policy file (under `policies/`) whose text `recipe`'s run needs, or none.
    pub fn environment_file(recipe: &str) -> Result<Option<String>, JsError> {
        let recipe = BrowserRecipe::parse(recipe).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(recipe.environment_file().map(str::to_string))
    }

    /// Does up to `units` units of work (missions, minibatches, statistics chunks,
    /// environment steps or validation chunks), `elapsed_s` seconds into the training;
    /// returns the round or validation it finished, or -1.
    pub fn advance(&mut self, units: u32, elapsed_s: f64) -> Result<i32, JsError> {
        let round = self
            .advance_by(u64::from(units), elapsed_s)
            .map_err(|e| JsError::new(&e))?;
        Ok(round.map_or(-1, |r| r as i32))
    }

    /// The network after the last finished round or validation, as a policy file (JSON).
    pub fn policy(&self) -> Option<String> {
        self.latest().map(PolicyFile::to_json)
    }

    /// What the latest network is, for the page's policy menu: `round N` (a distillation's,
    /// from 1) or `N episodes` (the paper run's).
    pub fn policy_label(&self) -> String {
        match &self.job {
            Job::Quick { rounds, .. } => {
                format!("round {}", rounds.last().map_or(0, |r| r.report.round + 1))
            }
            Job::Paper(run) => format!(
                "{} episodes",
                run.validations().last().map_or(0, |v| v.episode)
            ),
        }
    }

    /// Whether the run is done.
    pub fn done(&self) -> bool {
        match &self.job {
            Job::Quick { run, .. } => run.is_done(),
            Job::Paper(run) => run.is_done(),
        }
    }

    /// The panel's status table (`state`: running, paused, stopped or done), `elapsed_s`
    /// seconds into the training.
    pub fn status_html(&self, state: &str, elapsed_s: f64) -> String {
        match &self.job {
            Job::Quick { run, rounds } => {
                let standing = run.standing();
                let rate = |x: u64| {
                    if elapsed_s > 0.0 {
                        x as f64 / elapsed_s
                    } else {
                        0.0
                    }
                };
                let live = Live {
                    standing: &standing,
                    elapsed_s,
                    steps_per_s: rate(standing.steps),
                    missions_per_s: rate(standing.missions),
                };
                panel::status_html(state, &live, &self.facts, rounds.last())
            }
            Job::Paper(run) => run.status_html(
                state,
                elapsed_s,
                &self.facts.command,
                &self.facts.eval_command,
            ),
        }
    }

    /// The panel's learning curve (SVG).
    pub fn curve_html(&self) -> String {
        match &self.job {
            Job::Quick { rounds, .. } => panel::curve_svg(rounds, self.facts.rounds),
            Job::Paper(run) => run.curve_svg(),
        }
    }
}

/// Installs the panic hook (a panic's message reaches the console).
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_is_started_in_the_chosen_setting_and_a_bad_one_is_named() {
        let run = Training::start("paper", 4, "s3", "").unwrap();
        let status = run.status_html("running", 0.0);
        assert!(
            status.contains("--name browser-paper-s3-seed4 --algo d3qn --setting s3 --seed 4 "),
            "{status}"
        );
        let e = Training::start("paper", 4, "s9", "").err().unwrap();
        assert_eq!(e, "setting: unknown `s9` (known: s1, s2, s3)");
        let e = Training::start("fast", 4, "s1", "").err().unwrap();
        assert_eq!(e, "recipe: unknown `fast` (known: quick, paper)");
        // The quick recipe needs its environment file.
        let e = Training::start("quick", 4, "s1", "{").err().unwrap();
        assert!(e.starts_with("d3qn-s1-distilled.json: "), "{e}");
    }
}
