//! The one type that names a policy a front end can fly (the CLI, the tables, the app): what
//! flies, whether the safety shield is on, its id (`d3qn-s1+shield`, `planner`), its setting
//! and the environment it flies in.
//!
//! Ids: `straight`, `waypoints`, `planner` (the data-aware planner, always behind the shield;
//! `planner-unshielded` is the planner alone, for the ablation), `planner-hover` (the planner
//! that hovers above every node, and `planner-hover-unshielded`), `planner-team` (the planner
//! that splits a team's nodes among its members, and `planner-team-unshielded`), a learned
//! policy's manifest
//! id (e.g. `d3qn-s1`), and any of `straight` or a learned id followed by [`SHIELD_SUFFIX`].

use std::sync::Arc;

use crate::config::{EnvConfig, ObservationLayout, OthersConfig, Setting};
use crate::observation::SensingNoise;
use crate::policy::planner::{Planner, PlannerConfig, PlannerStyle};
use crate::policy::shield::{ShieldConfig, Shielded};
use crate::policy::{GoalScores, Policy, Straight, Waypoints};
use crate::qnet::{PolicyError, PolicyFile, QPolicy};
use crate::scenario::Scenario;

/// The suffix of a policy id that asks for the safety shield (`d3qn-s1+shield`).
pub const SHIELD_SUFFIX: &str = "+shield";

/// The id of the planner without its shield.
pub const PLANNER_UNSHIELDED: &str = "planner-unshielded";

/// The id of the hovering planner.
pub const PLANNER_HOVER: &str = "planner-hover";

/// The id of the hovering planner without its shield.
pub const PLANNER_HOVER_UNSHIELDED: &str = "planner-hover-unshielded";

/// The id of the team planner.
pub const PLANNER_TEAM: &str = "planner-team";

/// The id of the team planner without its shield.
pub const PLANNER_TEAM_UNSHIELDED: &str = "planner-team-unshielded";

/// What flies.
#[derive(Clone, Debug)]
pub enum PolicyKind {
    /// Straight to the destination ([`Straight`]; behind the shield, [`GoalScores`]).
    Straight,
    /// The paper's nodes-as-waypoints baseline ([`Waypoints`]).
    Waypoints,
    /// The classical planner ([`Planner`], beyond the paper) in one of its styles.
    Planner(PlannerStyle),
    /// The data-aware planner that splits a team's nodes among its members before take-off
    /// ([`PlannerConfig::split`]; with one UAV, the planner).
    TeamPlanner,
    /// A trained network.
    Learned {
        /// Its id (the manifest's, or the file's name).
        id: String,
        /// The parsed file.
        file: Arc<PolicyFile>,
        /// The policy built from it, cloned for every episode.
        policy: Arc<QPolicy>,
    },
}

/// A policy and whether it flies behind the safety shield.
#[derive(Clone, Debug)]
pub struct PolicyChoice {
    /// What flies.
    pub kind: PolicyKind,
    /// The shield's settings, when it is on.
    pub shield: Option<ShieldConfig>,
}

/// Why a policy id or choice is not usable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ChoiceError {
    /// No such policy.
    #[error(
        "unknown policy `{id}`: expected straight, waypoints, planner or a trained policy's id ({known})"
    )]
    Unknown {
        /// The id asked for.
        id: String,
        /// The learned ids that exist, comma-separated.
        known: String,
    },
    /// The waypoint baseline does not score its actions, so the shield cannot pick among them.
    #[error(
        "`waypoints` cannot fly behind the shield (it does not score its actions): use straight, planner or a trained policy"
    )]
    NotScored,
    /// A policy file that cannot be used.
    #[error(transparent)]
    Policy(#[from] PolicyError),
}

impl PolicyChoice {
    /// A choice without the shield.
    pub fn plain(kind: PolicyKind) -> Self {
        Self { kind, shield: None }
    }

    /// The (data-aware) planner as it is meant to fly: behind the shield.
    pub fn planner() -> Self {
        Self::planner_in(PlannerStyle::DataAware)
    }

    /// The planner that hovers above every node, behind the shield.
    pub fn planner_hover() -> Self {
        Self::planner_in(PlannerStyle::Hover)
    }

    /// The team planner behind the shield.
    pub fn team_planner() -> Self {
        Self {
            kind: PolicyKind::TeamPlanner,
            shield: Some(ShieldConfig::default()),
        }
    }

    /// The planner of `style` behind the shield.
    pub fn planner_in(style: PlannerStyle) -> Self {
        Self {
            kind: PolicyKind::Planner(style),
            shield: Some(ShieldConfig::default()),
        }
    }

    /// A learned policy from its file.
    pub fn learned(id: impl Into<String>, file: Arc<PolicyFile>) -> Result<Self, ChoiceError> {
        let policy = Arc::new(QPolicy::from_file(&file)?);
        Ok(Self::plain(PolicyKind::Learned {
            id: id.into(),
            file,
            policy,
        }))
    }

    /// This choice behind the shield with `cfg` (refused for the waypoint baseline).
    pub fn shielded(self, cfg: ShieldConfig) -> Result<Self, ChoiceError> {
        if matches!(self.kind, PolicyKind::Waypoints) {
            return Err(ChoiceError::NotScored);
        }
        Ok(Self {
            shield: Some(cfg),
            ..self
        })
    }

    /// This choice without the shield.
    pub fn unshielded(self) -> Self {
        Self {
            shield: None,
            ..self
        }
    }

    /// Parses an id; `learned(id)` returns the (plain) choice of a trained policy of that id, if
    /// there is one, and `known` lists the trained ids for the error message.
    pub fn parse(
        id: &str,
        learned: impl Fn(&str) -> Option<PolicyChoice>,
        known: &[String],
    ) -> Result<Self, ChoiceError> {
        let (base, shield) = match id.strip_suffix(SHIELD_SUFFIX) {
            Some(base) => (base, true),
            None => (id, false),
        };
        let choice = match base {
            "straight" => Self::plain(PolicyKind::Straight),
            "waypoints" => Self::plain(PolicyKind::Waypoints),
            "planner" => return Ok(Self::planner()),
            PLANNER_HOVER => return Ok(Self::planner_hover()),
            PLANNER_TEAM => return Ok(Self::team_planner()),
            PLANNER_TEAM_UNSHIELDED if !shield => {
                return Ok(Self::plain(PolicyKind::TeamPlanner));
            }
            PLANNER_UNSHIELDED if !shield => {
                return Ok(Self::plain(PolicyKind::Planner(PlannerStyle::DataAware)));
            }
            PLANNER_HOVER_UNSHIELDED if !shield => {
                return Ok(Self::plain(PolicyKind::Planner(PlannerStyle::Hover)));
            }
            other => match learned(other) {
                Some(choice) => choice.unshielded(),
                None => {
                    return Err(ChoiceError::Unknown {
                        id: id.to_string(),
                        known: known.join(", "),
                    });
                }
            },
        };
        if shield {
            choice.shielded(ShieldConfig::default())
        } else {
            Ok(choice)
        }
    }

    /// The id: the base name, with [`SHIELD_SUFFIX`] when shielded (the planner's own id
    /// includes its shield).
    pub fn id(&self) -> String {
        let base = match &self.kind {
            PolicyKind::Straight => "straight",
            PolicyKind::Waypoints => "waypoints",
            PolicyKind::Planner(style) => {
                return match (style, self.shield.is_some()) {
                    (PlannerStyle::DataAware, true) => "planner".into(),
                    (PlannerStyle::DataAware, false) => PLANNER_UNSHIELDED.into(),
                    (PlannerStyle::Hover, true) => PLANNER_HOVER.into(),
                    (PlannerStyle::Hover, false) => PLANNER_HOVER_UNSHIELDED.into(),
                };
            }
            PolicyKind::TeamPlanner if self.shield.is_some() => return PLANNER_TEAM.into(),
            PolicyKind::TeamPlanner => return PLANNER_TEAM_UNSHIELDED.into(),
            PolicyKind::Learned { id, .. } => id,
        };
        if self.shield.is_some() {
            format!("{base}{SHIELD_SUFFIX}")
        } else {
            base.to_string()
        }
    }

    /// A label for people (the app's panel, the tables' rows).
    pub fn label(&self) -> String {
        let shield = if self.shield.is_some() {
            " + shield"
        } else {
            ""
        };
        match &self.kind {
            PolicyKind::Straight => format!("straight line{shield}"),
            PolicyKind::Waypoints => format!("nodes as waypoints{shield}"),
            PolicyKind::Planner(PlannerStyle::DataAware) if self.shield.is_some() => {
                "planner (beyond the paper)".into()
            }
            PolicyKind::Planner(PlannerStyle::DataAware) => "planner without its shield".into(),
            PolicyKind::Planner(PlannerStyle::Hover) if self.shield.is_some() => {
                "hovering planner (beyond the paper)".into()
            }
            PolicyKind::Planner(PlannerStyle::Hover) => {
                "hovering planner without its shield".into()
            }
            PolicyKind::TeamPlanner if self.shield.is_some() => {
                "team planner (splits the nodes)".into()
            }
            PolicyKind::TeamPlanner => "team planner without its shield".into(),
            PolicyKind::Learned { id, .. } => format!("{id}{shield}"),
        }
    }

    /// Whether a network flies.
    pub fn is_learned(&self) -> bool {
        matches!(self.kind, PolicyKind::Learned { .. })
    }

    /// The policy file of a learned policy.
    pub fn file(&self) -> Option<&PolicyFile> {
        match &self.kind {
            PolicyKind::Learned { file, .. } => Some(file),
            _ => None,
        }
    }

    /// The setting a learned policy was trained in (its file records it).
    pub fn setting(&self) -> Option<Setting> {
        self.file().map(|f| f.setting)
    }

    /// The environment the policy flies in, in the world of `others`: a learned policy's own
    /// (its observation layout, action set and reward) under SPEC's episode rules, otherwise
    /// the setting's defaults (`setting`, else the policy's, else S1).
    pub fn env(&self, setting: Option<Setting>, others: &OthersConfig) -> EnvConfig {
        match self.file() {
            Some(f) => {
                let mut env = f.env.for_evaluation_in(others);
                if let Some(s) = setting {
                    env.reward.apply_setting(s);
                }
                env
            }
            None => {
                let mut env = EnvConfig::for_setting(setting.unwrap_or(Setting::S1));
                env.others = others.clone();
                env
            }
        }
    }

    /// A fresh policy for one episode.
    pub fn build(&self) -> Box<dyn Policy + Send> {
        self.build_with_noise(SensingNoise::default(), 0)
    }

    /// A fresh policy for one episode; a learned one sees the other UAVs through `noise` drawn
    /// from a generator seeded with `seed` (paper IV-E; the baselines sense nothing noisy).
    pub fn build_with_noise(&self, noise: SensingNoise, seed: u64) -> Box<dyn Policy + Send> {
        let learned = |p: &Arc<QPolicy>| {
            let p = (**p).clone();
            if noise.is_active() {
                p.with_noise(noise, seed)
            } else {
                p
            }
        };
        match (&self.kind, self.shield) {
            (PolicyKind::Straight, None) => Box::new(Straight),
            (PolicyKind::Straight, Some(cfg)) => {
                Box::new(Shielded::new(GoalScores::default(), cfg))
            }
            (PolicyKind::Waypoints, _) => Box::new(Waypoints::default()),
            (PolicyKind::Planner(style), None) => Box::new(Planner::new(PlannerConfig {
                style: *style,
                ..PlannerConfig::default()
            })),
            (PolicyKind::Planner(style), Some(cfg)) => Box::new(Shielded::new(
                Planner::new(PlannerConfig {
                    style: *style,
                    ..PlannerConfig::default()
                }),
                cfg,
            )),
            (PolicyKind::TeamPlanner, shield) => {
                let planner = Planner::new(PlannerConfig::team());
                match shield {
                    Some(cfg) => Box::new(Shielded::new(planner, cfg)),
                    None => Box::new(planner),
                }
            }
            (PolicyKind::Learned { policy, .. }, None) => Box::new(learned(policy)),
            (PolicyKind::Learned { policy, .. }, Some(cfg)) => {
                Box::new(Shielded::new(learned(policy), cfg))
            }
        }
    }

    /// When a learned policy was trained for another deadline than the scenario's (its
    /// setting's T_t: 100 s in S1 and S2, 200 s in S3): a note, and that deadline. The policy
    /// senses the time left, so on a shorter mission it plans for time it does not have and on
    /// a longer one it hurries.
    pub fn deadline_note(&self, scenario: &Scenario) -> Option<(String, f64)> {
        let PolicyKind::Learned { id, file, .. } = &self.kind else {
            return None;
        };
        let trained = file.setting.deadline_s();
        if (trained - scenario.deadline_s).abs() < 1e-9 {
            return None;
        }
        let effect = if scenario.deadline_s < trained {
            "it may run out of time before it has collected the data and landed"
        } else {
            "it may hurry and leave data behind"
        };
        Some((
            format!(
                "{id} was trained for missions of T_t = {trained:.0} s (setting {}); this one has {:.0} s, so {effect}.",
                file.setting, scenario.deadline_s
            ),
            trained,
        ))
    }

    /// A warning when the scenario's no-fly zones are not the map a learned policy was trained
    /// on (the paper's state cannot see zones).
    pub fn map_warning(&self, scenario: &Scenario) -> Option<String> {
        let PolicyKind::Learned { id, file, .. } = &self.kind else {
            return None;
        };
        if file.trained_zones == scenario.no_fly_zones {
            return None;
        }
        Some(match file.env.sensing.layout {
            ObservationLayout::Paper => format!(
                "{id} cannot see no-fly zones (the paper's state has no map features): it learned the training map by heart. These zones differ from that map, so it will not avoid them."
            ),
            ObservationLayout::Mapped => format!(
                "{id} senses no-fly zones only through 8 range readings and was trained on one fixed map. These zones differ from that map: expect it to fly less well."
            ),
            ObservationLayout::Flagged
            | ObservationLayout::Guarded
            | ObservationLayout::GuardedAll
            | ObservationLayout::Team => format!(
                "{id} was trained on one fixed map; it sees these zones through its range readings and a zone flag per action, but expect it to fly less well than on its own map."
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn none(_: &str) -> Option<PolicyChoice> {
        None
    }

    #[test]
    fn ids_round_trip() {
        for id in [
            "straight",
            "straight+shield",
            "waypoints",
            "planner",
            PLANNER_UNSHIELDED,
        ] {
            let c = PolicyChoice::parse(id, none, &[]).unwrap();
            assert_eq!(c.id(), id);
        }
        assert!(
            PolicyChoice::parse("planner", none, &[])
                .unwrap()
                .shield
                .is_some(),
            "the planner flies shielded"
        );
        assert_eq!(
            PolicyChoice::parse("planner+shield", none, &[])
                .unwrap()
                .id(),
            "planner"
        );
    }

    #[test]
    fn a_learned_policy_notes_a_deadline_other_than_its_settings() {
        let mut file = crate::qnet::tests::random_file(&EnvConfig::default(), 3);
        file.setting = Setting::S3;
        let choice = PolicyChoice::learned("d3qn-s3", Arc::new(file)).unwrap();
        let mut scenario = crate::scenario::generate(
            &crate::config::GeneratorConfig::default(),
            &mut crate::rng::stream(1, 0),
        )
        .unwrap();
        scenario.deadline_s = 100.0;
        let (text, trained) = choice.deadline_note(&scenario).unwrap();
        assert_eq!(trained, 200.0);
        assert!(
            text.contains("d3qn-s3") && text.contains("200 s") && text.contains("100 s"),
            "{text}"
        );
        assert!(text.contains("run out of time"), "{text}");
        scenario.deadline_s = 300.0;
        assert!(choice.deadline_note(&scenario).unwrap().0.contains("hurry"));
        scenario.deadline_s = 200.0;
        assert_eq!(choice.deadline_note(&scenario), None);
        // Baselines read no clock.
        let waypoints = PolicyChoice::parse("waypoints", none, &[]).unwrap();
        scenario.deadline_s = 100.0;
        assert_eq!(waypoints.deadline_note(&scenario), None);
    }

    #[test]
    fn bad_ids_say_what_exists() {
        let err = PolicyChoice::parse("d3qn-s9", none, &["d3qn-s1".into()]).unwrap_err();
        assert!(
            err.to_string().contains("d3qn-s9") && err.to_string().contains("d3qn-s1"),
            "{err}"
        );
        assert_eq!(
            PolicyChoice::parse("waypoints+shield", none, &[]).unwrap_err(),
            ChoiceError::NotScored
        );
    }

    #[test]
    fn baselines_fly_in_the_world_they_are_given() {
        let others = crate::config::OthersPreset::NonCooperative.config();
        let env = PolicyChoice::plain(PolicyKind::Straight).env(Some(Setting::S3), &others);
        assert_eq!(env.others, others);
        assert_eq!(env.reward.alpha2, Setting::S3.alpha2());
    }
}
