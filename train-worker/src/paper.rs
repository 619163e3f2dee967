//! The paper recipe's run in the worker: the state's statistics (μ and σ of 10^6 random
//! generations, a chunk at a time), then the library's [`Reinforcement`] with its learner
//! inline, advanced an environment step (and its gradient step) or a validation chunk at a
//! time; and its figures as HTML: the status table and a curve of the episodes' reward and
//! the validations' SR.

use std::collections::BTreeMap;

use skyharvest_trainer::train::TrainConfig;
use skyharvest_trainer::train::link::InlineLearner;
use skyharvest_trainer::train::reinforce::{Event, Phase, Reinforcement, SEED_STATS};
use skyharvest_trainer::train::stats::{self, Sums};
use uav_core::metrics::Summary;
use uav_core::observation::observation_len;
use uav_core::qnet::PolicyFile;
use uav_core::rng::derive_seed;

use crate::panel::{CURVE_H, CURVE_W, curve_frame, escape, pct, validation_row};

/// Episodes a point of the reward curve averages.
const REWARD_BLOCK: usize = 10;

/// A validation of the run: its figures, the gradient steps and the seconds of training
/// before it.
pub struct Validated {
    /// Episodes flown before it.
    pub episode: u64,
    /// Its figures.
    pub summary: Summary,
    /// Gradient steps before it.
    pub updates: u64,
    /// Seconds of training up to it.
    pub elapsed_s: f64,
}

enum Stage {
    /// Summing the statistics' chunks (the next one, and the sums so far).
    Statistics { next: u64, sums: Vec<Sums> },
    /// Training.
    Running(Box<Reinforcement<InlineLearner>>),
}

/// A run of the paper recipe.
pub struct PaperRun {
    cfg: TrainConfig,
    meta: BTreeMap<String, String>,
    stage: Stage,
    /// Each episode's reward.
    rewards: Vec<f64>,
    /// Successes among the episodes.
    successes: u64,
    /// The last episode's mean loss.
    loss: f64,
    validations: Vec<Validated>,
    latest: Option<PolicyFile>,
}

impl PaperRun {
    /// A run of `cfg`; `meta` goes into every exported file.
    pub fn new(cfg: TrainConfig, meta: BTreeMap<String, String>) -> Result<Self, String> {
        cfg.validate().map_err(|e| format!("{e:#}"))?;
        Ok(Self {
            cfg,
            meta,
            stage: Stage::Statistics {
                next: 0,
                sums: Vec::new(),
            },
            rewards: Vec::new(),
            successes: 0,
            loss: f64::NAN,
            validations: Vec::new(),
            latest: None,
        })
    }

    /// Does up to `units` units (a statistics chunk, environment steps or validation chunks),
    /// `elapsed_s` seconds into the training; the episodes of the validation it finished, if
    /// it finished one.
    pub fn advance(&mut self, units: u64, elapsed_s: f64) -> Result<Option<u64>, String> {
        let fail = |e: anyhow::Error| format!("{e:#}");
        match &mut self.stage {
            Stage::Statistics { next, sums } => {
                let cfg = &self.cfg;
                let seed = derive_seed(cfg.seed, SEED_STATS);
                sums.push(
                    stats::chunk_sums(&cfg.env, &cfg.generator, cfg.stats_samples, seed, *next)
                        .map_err(fail)?,
                );
                *next += 1;
                if *next == stats::chunks(cfg.stats_samples) {
                    let std_ = stats::combine(observation_len(&cfg.env), std::mem::take(sums))
                        .map_err(fail)?;
                    let run = Reinforcement::inline(cfg, std_, self.meta.clone()).map_err(fail)?;
                    self.stage = Stage::Running(Box::new(run));
                }
                Ok(None)
            }
            Stage::Running(rl) => match rl.advance(Some(units)).map_err(fail)? {
                Some(Event::Episode(row)) => {
                    self.rewards.push(row.reward);
                    self.successes += u64::from(row.outcome.success);
                    self.loss = row.loss;
                    Ok(None)
                }
                Some(Event::Validated {
                    episode,
                    summary,
                    file,
                }) => {
                    self.validations.push(Validated {
                        episode,
                        summary,
                        updates: rl.updates(),
                        elapsed_s,
                    });
                    self.latest = Some(*file);
                    Ok(Some(episode))
                }
                None => Ok(None),
            },
        }
    }

    /// The network of the last validation, as a policy file.
    pub fn latest(&self) -> Option<&PolicyFile> {
        self.latest.as_ref()
    }

    /// Whether every episode is flown and validated.
    pub fn is_done(&self) -> bool {
        matches!(&self.stage, Stage::Running(rl) if rl.is_done())
    }

    /// Gradient steps so far.
    pub fn updates(&self) -> u64 {
        match &self.stage {
            Stage::Running(rl) => rl.updates(),
            Stage::Statistics { .. } => 0,
        }
    }

    /// The validations so far.
    pub fn validations(&self) -> &[Validated] {
        &self.validations
    }

    /// The status table and the run's facts (`state`: running, paused, stopped or done),
    /// `elapsed_s` seconds into the training; `command` and `eval_command` are the terminal's
    /// equivalents.
    pub fn status_html(
        &self,
        state: &str,
        elapsed_s: f64,
        command: &str,
        eval_command: &str,
    ) -> String {
        let cfg = &self.cfg;
        let rate = |x: f64| if elapsed_s > 0.0 { x / elapsed_s } else { 0.0 };
        let updates = self.updates();
        let (now, episodes, env_steps, epsilon) = match &self.stage {
            Stage::Statistics { next, .. } => (
                format!(
                    "the state's statistics: {} of {} random generations",
                    next * stats::CHUNK,
                    cfg.stats_samples
                ),
                0,
                0,
                cfg.eps_start,
            ),
            Stage::Running(rl) => {
                let s = rl.standing();
                let now = match s.phase {
                    Phase::Explore => {
                        format!("episode {} of {}", s.episodes + 1, cfg.episodes)
                    }
                    Phase::Validate => format!(
                        "validating after {} episodes ({} / {})",
                        s.episodes, s.chunks.0, s.chunks.1
                    ),
                    Phase::Done => "done".to_string(),
                };
                (now, s.episodes, s.env_steps, s.epsilon)
            }
        };
        let mut h = format!(
            r#"<table class="results" data-testid="train-status" data-state="{state}" data-steps="{updates}" data-episodes="{episodes}" data-elapsed="{elapsed_s}" data-steps-per-s="{}">"#,
            rate(updates as f64)
        );
        let mut row = |k: &str, v: &str| h += &format!("<tr><td>{k}</td><td>{v}</td></tr>");
        row(
            "state",
            if state == "running" {
                "training"
            } else {
                state
            },
        );
        row("now", &now);
        let recent = &self.rewards[self.rewards.len().saturating_sub(100)..];
        let mean = if recent.is_empty() {
            "—".to_string()
        } else {
            format!("{:.1}", recent.iter().sum::<f64>() / recent.len() as f64)
        };
        row(
            "episodes",
            &format!(
                "{episodes} ({:.2} / s) · mean reward of the last 100: {mean}",
                rate(episodes as f64)
            ),
        );
        row(
            "steps",
            &format!(
                "{updates} gradient ({:.0} / s) · {env_steps} in the world",
                rate(updates as f64)
            ),
        );
        let loss = if self.loss.is_nan() {
            "—".to_string()
        } else {
            format!("{:.4}", self.loss)
        };
        row("loss", &loss);
        row("ε", &format!("{epsilon:.3}"));
        let left = if episodes > 0 && state == "running" {
            let s = elapsed_s / episodes as f64 * (cfg.episodes - episodes) as f64;
            format!(" · about {:.1} h to go", s / 3600.0)
        } else {
            String::new()
        };
        row("time", &format!("{elapsed_s:.0} s{left}"));
        let last_validation = self.validations.last().map(|v| {
            validation_row(
                &format!("validation after {} episodes", v.episode),
                (v.summary.sr, v.summary.dr, v.summary.cr),
                v.updates,
                v.elapsed_s,
            )
        });
        h += &last_validation.unwrap_or_default();
        h += "</table>";
        let untrained = self
            .validations
            .first()
            .filter(|v| v.episode == 0)
            .map_or(f64::NAN, |v| v.summary.sr);
        h += &format!(
            r#"<div class="muted" data-testid="train-about" data-untrained-sr="{untrained}">Validation: {} missions of seed {} every {} episodes, the untrained network first (SR {}). The same run in a terminal: <code>{}</code> · a validated network's validation again: <code>{}</code></div>"#,
            cfg.eval_episodes,
            skyharvest_trainer::train::export::VALIDATION_SEED,
            cfg.eval_every,
            pct(untrained),
            escape(command),
            escape(eval_command)
        );
        h
    }

    /// The learning curve as SVG: the episodes' reward (the mean of each block of
    /// [`REWARD_BLOCK`], scaled to its own range) and the validations' SR (a dot each), over
    /// the run's episodes, the 90 % line dashed.
    pub fn curve_svg(&self) -> String {
        const W: f64 = CURVE_W;
        const H: f64 = CURVE_H;
        // The axis grows with the run, a validation's stretch at a time.
        let every = self.cfg.eval_every.max(1);
        let flown = self.rewards.len() as u64;
        let span_episodes = ((flown / every + 1) * every).min(self.cfg.episodes.max(1));
        let span = span_episodes as f64;
        let blocks: Vec<f64> = self
            .rewards
            .chunks(REWARD_BLOCK)
            .map(|b| b.iter().sum::<f64>() / b.len() as f64)
            .collect();
        let (lo, hi) = blocks
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &r| {
                (lo.min(r), hi.max(r))
            });
        let range = (hi - lo).max(1e-9);
        let reward: String = blocks
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let x = W * ((i * REWARD_BLOCK) as f64 + REWARD_BLOCK as f64 / 2.0) / span;
                format!("{:.1},{:.1} ", x.min(W), H * (1.0 - (r - lo) / range))
            })
            .collect();
        let at = |v: &Validated| {
            (
                W * v.episode as f64 / span,
                H * (1.0 - v.summary.sr.clamp(0.0, 1.0)),
            )
        };
        let sr: String = self
            .validations
            .iter()
            .map(|v| {
                let (x, y) = at(v);
                format!("{x:.1},{y:.1} ")
            })
            .collect();
        let dots: String = self
            .validations
            .iter()
            .map(|v| {
                let (x, y) = at(v);
                format!(r#"<circle cx="{x:.1}" cy="{y:.1}" r="3" class="sr"></circle>"#)
            })
            .collect();
        let scale = if blocks.is_empty() {
            "no episode yet".to_string()
        } else {
            format!("{lo:.0} to {hi:.0}")
        };
        curve_frame(
            &format!(
                r#"data-points="{}" data-rewards="{}""#,
                self.validations.len(),
                blocks.len()
            ),
            &format!("episode (0 to {span_episodes} of {})", self.cfg.episodes),
            W / 2.0 - 60.0,
            &format!(
                r#"<polyline points="{reward}" class="collect"></polyline><polyline points="{sr}" class="sr"></polyline>{dots}"#
            ),
            &format!(
                r#"<span class="key sr">━ validation SR</span> <span class="key collect">━ episode reward, mean of {REWARD_BLOCK} ({scale})</span>"#
            ),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skyharvest_trainer::recipes::{BrowserRecipe, RecipeConfig};

    /// The paper recipe, shortened: few statistics samples, a small network and memory.
    fn short() -> TrainConfig {
        let RecipeConfig::Train(mut cfg) =
            BrowserRecipe::Paper.config(1, uav_core::config::Setting::S1)
        else {
            panic!("the paper recipe trains")
        };
        cfg.stats_samples = 15_000;
        cfg.episodes = 3;
        cfg.eval_every = 2;
        cfg.eval_episodes = 4;
        cfg.hidden = vec![16, 16];
        cfg.batch = 16;
        cfg.replay = 2000;
        cfg.learn_start = 32;
        *cfg
    }

    #[test]
    fn a_short_run_validates_first_trains_and_draws_its_curve() {
        let mut run = PaperRun::new(short(), BTreeMap::new()).unwrap();
        let first = run.status_html("running", 0.0, "trainer-cli train <x>", "eval");
        assert!(first.contains("0 of 15000 random generations"), "{first}");
        assert!(
            first.contains("<code>trainer-cli train &lt;x&gt;</code>"),
            "{first}"
        );
        let mut validated = Vec::new();
        let mut guard = 0;
        while !run.is_done() {
            if let Some(e) = run.advance(5, 1.0).unwrap() {
                validated.push(e);
            }
            guard += 1;
            assert!(guard < 100_000, "the run does not end");
        }
        // Validations after 0 (the untrained network), 2 and the last episode.
        assert_eq!(validated, [0, 2, 3]);
        assert_eq!(run.rewards.len(), 3);
        assert!(run.updates() > 0 && run.latest().is_some());
        let h = run.status_html("done", 10.0, "c", "e");
        assert!(
            h.contains(r#"data-state="done""#) && h.contains("validation after 3 episodes"),
            "{h}"
        );
        let svg = run.curve_svg();
        assert!(svg.contains(r#"data-points="3" data-rewards="1""#), "{svg}");
        assert_eq!(svg.matches("<circle").count(), 3);
    }

    #[test]
    fn a_config_that_cannot_run_is_refused_by_name() {
        let mut cfg = short();
        cfg.batch = 0;
        let e = PaperRun::new(cfg, BTreeMap::new()).err().unwrap();
        assert!(e.contains("--batch"), "{e}");
    }
}
