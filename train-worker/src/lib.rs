//! The browser's training worker: a [`skyharvest_trainer::distil::Distillation`] of one of the
//! Train panel's recipes ([`BrowserRecipe`]), advanced a few units at a time by the worker's
//! script (`static/train/worker.js`), which answers the page's pause, resume and stop between
//! pieces and posts the panel's figures, rendered here as HTML ([`panel`]).
//!
//! The training is the library's, the one `trainer-cli distil` runs: the same recipe and seed
//! fly the same missions and gather the same data here as in the terminal
//! (`tests/tests/training_wasm.rs`).

use std::collections::BTreeMap;

use skyharvest_trainer::distil::Distillation;
use skyharvest_trainer::recipes::BrowserRecipe;
use skyharvest_trainer::train::export::VALIDATION_SEED;
use uav_core::qnet::PolicyFile;
use wasm_bindgen::prelude::*;

pub mod panel;

use panel::{Facts, Live, RoundPoint};

/// A training run of the Train panel.
#[wasm_bindgen]
pub struct Training {
    run: Distillation,
    facts: Facts,
    rounds: Vec<RoundPoint>,
}

impl Training {
    /// A run of `recipe` (an id, e.g. `quick`) with `seed`, in the environment of
    /// `environment_json` (the policy file [`BrowserRecipe::ENVIRONMENT_FILE`]); validates the
    /// untrained network first, the baseline of the curve.
    pub fn start(recipe: &str, seed: u64, environment_json: &str) -> Result<Self, String> {
        let recipe = BrowserRecipe::parse(recipe).map_err(|e| e.to_string())?;
        let env = PolicyFile::from_json(environment_json)
            .map_err(|e| format!("{}: {e}", BrowserRecipe::ENVIRONMENT_FILE))?;
        let meta = BTreeMap::from([
            ("command".to_string(), recipe.command(seed)),
            (
                "trained_in".to_string(),
                "the browser's training worker (wasm32)".to_string(),
            ),
        ]);
        let cfg = recipe.config(seed);
        let run = Distillation::new(&cfg, &env, meta).map_err(|e| format!("{e:#}"))?;
        let untrained = run.validate_untrained().map_err(|e| format!("{e:#}"))?;
        let facts = Facts {
            rounds: cfg.rounds,
            validate: cfg.validate,
            validation_seed: VALIDATION_SEED,
            untrained_sr: untrained.sr,
            command: recipe.command(seed),
            eval_command: format!(
                "trainer-cli eval --policy d3qn --weights {}.json --random {} --seed {VALIDATION_SEED}",
                recipe.student_name(seed),
                cfg.validate
            ),
        };
        Ok(Self {
            run,
            facts,
            rounds: Vec::new(),
        })
    }

    /// Does up to `units` units of the current phase, `elapsed_s` seconds into the training;
    /// the round it finished, if it finished one.
    pub fn advance_by(&mut self, units: u64, elapsed_s: f64) -> Result<Option<u32>, String> {
        let done = self
            .run
            .advance(Some(units))
            .map_err(|e| format!("{e:#}"))?;
        Ok(done.map(|d| {
            let round = d.report.round;
            self.rounds.push(RoundPoint {
                report: d.report,
                steps: self.run.standing().steps,
                elapsed_s,
            });
            round
        }))
    }

    /// The finished rounds.
    pub fn rounds(&self) -> &[RoundPoint] {
        &self.rounds
    }
}

#[wasm_bindgen]
impl Training {
    /// A run of `recipe` with `seed` (see [`Training::start`]); the error names what is wrong.
    #[wasm_bindgen(constructor)]
    pub fn new(recipe: &str, seed: u32, environment_json: &str) -> Result<Training, JsError> {
        Self::start(recipe, u64::from(seed), environment_json).map_err(|e| JsError::new(&e))
    }

    /// Does up to `units` units of work (missions, minibatches or validation chunks),
    /// `elapsed_s` seconds into the training; returns the round it finished, or -1.
    pub fn advance(&mut self, units: u32, elapsed_s: f64) -> Result<i32, JsError> {
        let round = self
            .advance_by(u64::from(units), elapsed_s)
            .map_err(|e| JsError::new(&e))?;
        Ok(round.map_or(-1, |r| r as i32))
    }

    /// The student after the last finished round, as a policy file (JSON), if one finished.
    pub fn policy(&self) -> Option<String> {
        self.run.latest().map(PolicyFile::to_json)
    }

    /// Whether every round is done.
    pub fn done(&self) -> bool {
        self.run.is_done()
    }

    /// The panel's status table (`state`: running, paused, stopped or done), `elapsed_s`
    /// seconds into the training.
    pub fn status_html(&self, state: &str, elapsed_s: f64) -> String {
        let standing = self.run.standing();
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
        panel::status_html(state, &live, &self.facts, self.rounds.last())
    }

    /// The panel's learning curve (SVG).
    pub fn curve_html(&self) -> String {
        panel::curve_svg(&self.rounds, self.facts.rounds)
    }
}

/// Installs the panic hook (a panic's message reaches the console).
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}
