//! The training recipes the browser's Train panel offers, each exactly the run of a
//! `trainer-cli distil` or `trainer-cli train` command line ([`BrowserRecipe::command`]), so a
//! person can repeat in the terminal what the page trained (a test checks the configs are
//! equal).

use uav_core::config::{GeneratorConfig, ObservationLayout, Setting};
use uav_core::policy::PlannerConfig;
use uav_core::qnet::Algo;
use uav_core::shield::ShieldConfig;

use crate::distil::DistilConfig;
use crate::train::TrainConfig;

/// What a recipe runs.
#[derive(Clone, Debug, PartialEq)]
pub enum RecipeConfig {
    /// A distillation (`trainer-cli distil`).
    Distil(Box<DistilConfig>),
    /// A reinforcement-learning run (`trainer-cli train`).
    Train(Box<TrainConfig>),
}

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
    /// "The paper's D3QN": plain reinforcement learning, the paper's algorithm (D3QN, ε-greedy,
    /// 10 000 episodes of the S1 setting) on the shipped `d3qn-s1-long` policy's recipe (its
    /// reward weights, state layout and discount), validated every 100 episodes instead of 500
    /// (validation flies missions of its own and leaves the training untouched, so the weights
    /// are the shipped run's); hours.
    Paper,
}

/// Why a recipe name was refused.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("recipe: unknown `{0}` (known: quick, paper)")]
pub struct UnknownRecipe(pub String);

impl BrowserRecipe {
    /// Every recipe, in the panel's order.
    pub const ALL: [BrowserRecipe; 2] = [BrowserRecipe::Quick, BrowserRecipe::Paper];

    /// The policy file whose environment (world, radio, observation, rewards) the quick
    /// recipe's student is trained in, beside the page under `policies/`: the recommended
    /// policy's, the paper's S1 setting.
    pub const ENVIRONMENT_FILE: &'static str = "d3qn-s1-distilled.json";

    /// Its id (`quick`, `paper`).
    pub fn id(self) -> &'static str {
        match self {
            BrowserRecipe::Quick => "quick",
            BrowserRecipe::Paper => "paper",
        }
    }

    /// Its label in the panel.
    pub fn label(self) -> &'static str {
        match self {
            BrowserRecipe::Quick => "Quick: learn from the planner",
            BrowserRecipe::Paper => "The paper's D3QN",
        }
    }

    /// The policy file (under `policies/`) the run needs for its environment, if any.
    pub fn environment_file(self) -> Option<&'static str> {
        match self {
            BrowserRecipe::Quick => Some(Self::ENVIRONMENT_FILE),
            BrowserRecipe::Paper => None,
        }
    }

    /// The recipe of an id.
    pub fn parse(id: &str) -> Result<Self, UnknownRecipe> {
        Self::ALL
            .into_iter()
            .find(|r| r.id() == id)
            .ok_or_else(|| UnknownRecipe(id.to_string()))
    }

    /// The run's settings for a seed (of the missions, the exploration and the initial
    /// weights) in one of the paper's settings (its reward weights and deadline: the quick
    /// recipe's student records the setting and flies its deadline; the paper recipe trains
    /// with both).
    pub fn config(self, seed: u64, setting: Setting) -> RecipeConfig {
        let name = self.student_name(seed, setting);
        match self {
            BrowserRecipe::Quick => {
                let mut cfg = DistilConfig::new(&name, GeneratorConfig::for_setting(setting));
                cfg.seed = seed;
                cfg.setting = Some(setting);
                cfg.rounds = QUICK_ROUNDS;
                cfg.missions = QUICK_MISSIONS;
                cfg.epochs = QUICK_EPOCHS;
                cfg.validate = QUICK_VALIDATE;
                cfg.planner_teacher = Some(PlannerConfig::default());
                cfg.shield = Some(ShieldConfig::default());
                cfg.refused_weight = QUICK_REFUSED_WEIGHT;
                cfg.shield_gap = QUICK_SHIELD_GAP;
                RecipeConfig::Distil(Box::new(cfg))
            }
            BrowserRecipe::Paper => {
                let mut cfg = TrainConfig::new(&name, Algo::D3qn, setting);
                cfg.seed = seed;
                cfg.env.sensing.layout = ObservationLayout::Mapped;
                cfg.env.reward.progress = PAPER_PROGRESS;
                // docs/training/exp-a1-10.json: the arrival, collection and time weights.
                cfg.env.reward.alpha1 = 10.0;
                cfg.env.reward.alpha3 = 10.0;
                cfg.env.reward.alpha6 = 0.5;
                cfg.gamma = PAPER_GAMMA;
                cfg.episodes = PAPER_EPISODES;
                cfg.eps_start = 0.5;
                cfg.eps_end = 0.05;
                cfg.eps_episodes = PAPER_EPS_EPISODES;
                cfg.eval_every = PAPER_VALIDATE_EVERY;
                cfg.eval_episodes = PAPER_VALIDATE;
                RecipeConfig::Train(Box::new(cfg))
            }
        }
    }

    /// The validation missions after each round (quick) or every
    /// [`PAPER_VALIDATE_EVERY`] episodes (paper).
    pub fn validation_missions(self) -> u64 {
        match self {
            BrowserRecipe::Quick => QUICK_VALIDATE,
            BrowserRecipe::Paper => PAPER_VALIDATE,
        }
    }

    /// The student's name: `browser-quick-s1-seedS`.
    pub fn student_name(self, seed: u64, setting: Setting) -> String {
        format!("browser-{}-{}-seed{seed}", self.id(), setting_id(setting))
    }

    /// The `trainer-cli` command line that trains the same network (the quick recipe's
    /// environment file given as `static/policies/...`, its folder under `runs/`).
    pub fn command(self, seed: u64, setting: Setting) -> String {
        let name = self.student_name(seed, setting);
        let s = setting_id(setting);
        match self {
            BrowserRecipe::Quick => format!(
                "trainer-cli distil static/policies/{} --teacher-planner planner --shielded-teacher --refused-weight {QUICK_REFUSED_WEIGHT} --shield-gap {QUICK_SHIELD_GAP} --name {name} --out runs/{name}.json --setting {s} --seed {seed} --rounds {QUICK_ROUNDS} --missions {QUICK_MISSIONS} --epochs {QUICK_EPOCHS} --validate {QUICK_VALIDATE}",
                Self::ENVIRONMENT_FILE,
            ),
            BrowserRecipe::Paper => format!(
                "trainer-cli train --name {name} --algo d3qn --setting {s} --seed {seed} --train-config docs/training/exp-a1-10.json --progress {PAPER_PROGRESS} --layout mapped --gamma {PAPER_GAMMA} --validate {PAPER_VALIDATE_EVERY} {PAPER_VALIDATE} --episodes {PAPER_EPISODES} --epsilon 0.5 0.05 {PAPER_EPS_EPISODES}"
            ),
        }
    }
}

/// A setting's id on the command line and in names (`s1`, `s2`, `s3`).
pub fn setting_id(setting: Setting) -> &'static str {
    match setting {
        Setting::S1 => "s1",
        Setting::S2 => "s2",
        Setting::S3 => "s3",
    }
}

/// Why a setting's id was refused.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("setting: unknown `{0}` (known: s1, s2, s3)")]
pub struct UnknownSetting(pub String);

/// The setting of an id (`s1`, `s2`, `s3`).
pub fn parse_setting(id: &str) -> Result<Setting, UnknownSetting> {
    Setting::ALL
        .into_iter()
        .find(|&s| setting_id(s) == id)
        .ok_or_else(|| UnknownSetting(id.to_string()))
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

/// The paper recipe's training episodes.
const PAPER_EPISODES: u64 = 10_000;
/// The episodes over which its ε decays from 0.5 to 0.05.
const PAPER_EPS_EPISODES: u64 = 8_000;
/// Its discount.
const PAPER_GAMMA: f64 = 0.95;
/// Its progress reward β.
const PAPER_PROGRESS: f64 = 0.5;
/// Its validation cadence in episodes.
pub const PAPER_VALIDATE_EVERY: u64 = 100;
/// Its validation missions (the trainer's validation seed).
const PAPER_VALIDATE: u64 = 300;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recipes_are_found_by_id_and_unknown_ones_named() {
        for r in BrowserRecipe::ALL {
            assert_eq!(BrowserRecipe::parse(r.id()), Ok(r));
        }
        let e = BrowserRecipe::parse("fast").unwrap_err();
        assert_eq!(
            e.to_string(),
            "recipe: unknown `fast` (known: quick, paper)"
        );
    }

    #[test]
    fn the_paper_recipe_is_d3qn_in_the_chosen_setting() {
        let RecipeConfig::Train(cfg) = BrowserRecipe::Paper.config(3, Setting::S1) else {
            panic!("the paper recipe trains")
        };
        assert_eq!(
            (cfg.seed, cfg.algo, cfg.setting),
            (3, Algo::D3qn, Setting::S1)
        );
        assert_eq!(cfg.name, "browser-paper-s1-seed3");
        let RecipeConfig::Train(s3) = BrowserRecipe::Paper.config(3, Setting::S3) else {
            panic!("the paper recipe trains")
        };
        assert_eq!(
            (s3.setting, s3.generator.deadline_s, s3.env.reward.alpha2),
            (Setting::S3, 200.0, 50.0)
        );
        assert_eq!((cfg.episodes, cfg.eval_every), (10_000, 100));
        assert_eq!(cfg.demonstrations.episodes, 0);
        assert!(cfg.shield_mask.is_none());
        cfg.validate().unwrap();
        assert_eq!(BrowserRecipe::Paper.environment_file(), None);
    }

    #[test]
    fn the_quick_recipe_distils_the_planner_on_the_papers_missions() {
        let RecipeConfig::Distil(cfg) = BrowserRecipe::Quick.config(5, Setting::S1) else {
            panic!("the quick recipe distils")
        };
        assert_eq!(cfg.seed, 5);
        assert_eq!(cfg.name, "browser-quick-s1-seed5");
        assert_eq!(cfg.planner_teacher, Some(PlannerConfig::default()));
        assert_eq!(cfg.generator, GeneratorConfig::default());
        assert_eq!(
            (cfg.generator.others.min, cfg.generator.others.max),
            (2, 10)
        );
        cfg.validate().unwrap();
        assert!(
            BrowserRecipe::Quick
                .command(5, Setting::S2)
                .contains("--setting s2 --seed 5 ")
        );
        let RecipeConfig::Distil(s2) = BrowserRecipe::Quick.config(5, Setting::S2) else {
            panic!("the quick recipe distils")
        };
        assert_eq!(
            (s2.setting, s2.generator.deadline_s),
            (Some(Setting::S2), 200.0)
        );
    }

    #[test]
    fn settings_are_found_by_id_and_unknown_ones_named() {
        for s in Setting::ALL {
            assert_eq!(parse_setting(setting_id(s)), Ok(s));
        }
        assert_eq!(
            parse_setting("s4").unwrap_err().to_string(),
            "setting: unknown `s4` (known: s1, s2, s3)"
        );
    }
}
