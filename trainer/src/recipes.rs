//! The training recipes the browser's Train panel offers, each exactly the run of a
//! `trainer-cli distil` command line ([`BrowserRecipe::command`]), so a person can repeat in
//! the terminal what the page trained (a test checks the two configs are equal).

use uav_core::config::GeneratorConfig;
use uav_core::policy::PlannerConfig;
use uav_core::shield::ShieldConfig;

use crate::distil::DistilConfig;

/// A recipe of the Train panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BrowserRecipe {
    /// "Quick: learn from the planner": a network of the paper's shape distilled from the
    /// data-aware planner's action scores behind the safety shield (its refused actions
    /// labelled well below the allowed ones, and seen three times as often), in DAgger rounds
    /// (round 0 flown by the planner, the later ones by the student), on the paper's missions
    /// (J in [2, 10]); minutes.
    Quick,
}

/// Why a recipe name was refused.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("recipe: unknown `{0}` (known: quick)")]
pub struct UnknownRecipe(pub String);

impl BrowserRecipe {
    /// Every recipe, in the panel's order.
    pub const ALL: [BrowserRecipe; 1] = [BrowserRecipe::Quick];

    /// The policy file whose environment (world, radio, observation, rewards) the student is
    /// trained in, beside the page under `policies/`: the recommended policy's, the paper's
    /// S1 setting.
    pub const ENVIRONMENT_FILE: &'static str = "d3qn-s1-distilled.json";

    /// Its id (`quick`).
    pub fn id(self) -> &'static str {
        match self {
            BrowserRecipe::Quick => "quick",
        }
    }

    /// Its label in the panel.
    pub fn label(self) -> &'static str {
        match self {
            BrowserRecipe::Quick => "Quick: learn from the planner",
        }
    }

    /// The recipe of an id.
    pub fn parse(id: &str) -> Result<Self, UnknownRecipe> {
        Self::ALL
            .into_iter()
            .find(|r| r.id() == id)
            .ok_or_else(|| UnknownRecipe(id.to_string()))
    }

    /// The run's settings for a seed (of the data missions and the initial weights).
    pub fn config(self, seed: u64) -> DistilConfig {
        match self {
            BrowserRecipe::Quick => {
                let mut cfg =
                    DistilConfig::new(&self.student_name(seed), GeneratorConfig::default());
                cfg.seed = seed;
                cfg.rounds = QUICK_ROUNDS;
                cfg.missions = QUICK_MISSIONS;
                cfg.epochs = QUICK_EPOCHS;
                cfg.validate = QUICK_VALIDATE;
                cfg.planner_teacher = Some(PlannerConfig::default());
                cfg.shield = Some(ShieldConfig::default());
                cfg.refused_weight = QUICK_REFUSED_WEIGHT;
                cfg.shield_gap = QUICK_SHIELD_GAP;
                cfg
            }
        }
    }

    /// The student's name: `browser-quick-seedS`.
    pub fn student_name(self, seed: u64) -> String {
        format!("browser-{}-seed{seed}", self.id())
    }

    /// The `trainer-cli` command line that trains the same student (the environment file
    /// given as `static/policies/...`, its folder under `runs/`).
    pub fn command(self, seed: u64) -> String {
        match self {
            BrowserRecipe::Quick => format!(
                "trainer-cli distil static/policies/{} --teacher-planner planner --shielded-teacher --refused-weight {QUICK_REFUSED_WEIGHT} --shield-gap {QUICK_SHIELD_GAP} --name {} --out runs/{}.json --seed {seed} --rounds {QUICK_ROUNDS} --missions {QUICK_MISSIONS} --epochs {QUICK_EPOCHS} --validate {QUICK_VALIDATE}",
                Self::ENVIRONMENT_FILE,
                self.student_name(seed),
                self.student_name(seed),
            ),
        }
    }
}

// The quick recipe, tuned on the validation seed (seed 1, one thread natively): validation
// SR 90.7 % at round 5 (47 s), 97.3 % (DR 98.5 %, CR 0) at round 9 (86 s). Without the
// shield's labels the student reached 89.3 % in 8 rounds, its failures collisions (CR 8 %).

/// The quick recipe's rounds.
const QUICK_ROUNDS: u32 = 10;
/// Its missions a round.
const QUICK_MISSIONS: u64 = 150;
/// Its passes over the data after each round.
const QUICK_EPOCHS: u32 = 3;
/// Its validation missions after each round (the trainer's validation seed).
const QUICK_VALIDATE: u64 = 300;
/// How often a row where the shield refused an action counts in a pass.
const QUICK_REFUSED_WEIGHT: u32 = 3;
/// How far below the worst allowed action a refused one is labelled (the planner's score
/// units).
const QUICK_SHIELD_GAP: f32 = 10.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recipes_are_found_by_id_and_unknown_ones_named() {
        for r in BrowserRecipe::ALL {
            assert_eq!(BrowserRecipe::parse(r.id()), Ok(r));
        }
        let e = BrowserRecipe::parse("paper").unwrap_err();
        assert_eq!(e.to_string(), "recipe: unknown `paper` (known: quick)");
    }

    #[test]
    fn the_quick_recipe_distils_the_planner_on_the_papers_missions() {
        let cfg = BrowserRecipe::Quick.config(5);
        assert_eq!(cfg.seed, 5);
        assert_eq!(cfg.name, "browser-quick-seed5");
        assert_eq!(cfg.planner_teacher, Some(PlannerConfig::default()));
        assert_eq!(cfg.generator, GeneratorConfig::default());
        assert_eq!(
            (cfg.generator.others.min, cfg.generator.others.max),
            (2, 10)
        );
        cfg.validate().unwrap();
        assert!(BrowserRecipe::Quick.command(5).contains("--seed 5 "));
    }
}
