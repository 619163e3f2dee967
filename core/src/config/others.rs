//! The other UAVs' config and its named presets (the calibrated world and the world before
//! the calibration, docs/CALIBRATION.md).

use serde::{Deserialize, Serialize};

/// Which velocity of the typical UAV the other UAVs' ORCA uses at a step's first sub-step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensedVelocity {
    /// The velocity it flies with now, at every sub-step (the calibrated world).
    Current,
    /// At the first sub-step of a step, the velocity of the previous step (a sensor one step
    /// late); the current one after that. The `non-cooperative` preset.
    PreviousStep,
}

/// The other UAVs and their ORCA parameters. `Default` is the calibrated world (SPEC.md,
/// "Calibration to the paper's own baselines"; docs/CALIBRATION.md has the measured grid);
/// [`OthersPreset::NonCooperative`] is the world before that calibration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OthersConfig {
    /// Maximum speed of every other UAV. Default 5.
    pub max_speed: f64,
    /// ORCA neighbour distance (centre to centre). Default 10.
    pub neighbor_dist: f64,
    /// ORCA maximum number of agent neighbours. Default 10.
    pub max_neighbors: usize,
    /// ORCA time horizon for other agents, in s. Default 5.
    pub time_horizon: f64,
    /// ORCA time horizon for static obstacles (no-fly zones), in s. Default 5.
    pub time_horizon_obst: f64,
    /// ORCA updates per Δt (the others' avoidance runs at this rate, sensing the typical UAV
    /// anew at each). Default 5 (calibrated; 1 in the `non-cooperative` preset).
    pub orca_substeps: u32,
    /// Safety margin of the others' avoidance: their ORCA treats the typical UAV as a disc of
    /// its radius plus this margin (collisions keep the true radii). Without it ORCA against a
    /// UAV that does not reciprocate settles at grazing contact, a collision by the paper's
    /// rule. Default 0.175 (calibrated; 0 in the `non-cooperative` preset).
    pub avoidance_margin: f64,
    /// Whether the others also keep the margin from each other (each sees another as a disc of
    /// its radius plus the margin). Default false.
    pub mutual_margin: bool,
    /// Which velocity of the typical UAV the others sense at a step's first sub-step. Default
    /// [`SensedVelocity::Current`] ([`SensedVelocity::PreviousStep`] in `non-cooperative`).
    pub sensed_velocity: SensedVelocity,
    /// Whether other UAVs sense the typical UAV and include it in their ORCA (position and
    /// current velocity). Default true.
    pub sense_typical: bool,
    /// Magnitude of the tiny seeded perturbation of each preferred velocity that breaks perfect
    /// symmetry, as RVO2's examples do. Default 1e-4.
    pub perturbation: f64,
    /// An other UAV within this distance of its destination draws a new one. Default 1.
    pub retarget_distance: f64,
    /// Whether other UAVs steer their preferred velocity along a visibility roadmap around the
    /// no-fly zones (ORCA alone is local and parks an agent at a zone's face when its goal is
    /// behind it; RVO2's examples pair it with a roadmap). Default true.
    pub roadmap: bool,
    /// Clearance of the roadmap's nodes from the zones' corners. Default 2.5.
    pub roadmap_clearance: f64,
}

impl Default for OthersConfig {
    fn default() -> Self {
        OthersPreset::Calibrated.config()
    }
}

/// Named worlds of other UAVs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OthersPreset {
    /// The default: ORCA at 5 Hz with a 0.175 safety margin, calibrated so that the paper's
    /// nodes-as-waypoints baseline collides as often as the paper reports (26.4 % at J = 20).
    #[default]
    Calibrated,
    /// The world before calibration, the worst case: one ORCA update per Δt on the typical
    /// UAV's previous velocity and no margin (the others graze it).
    NonCooperative,
}

impl OthersPreset {
    /// Every preset, the default first.
    pub const ALL: [OthersPreset; 2] = [OthersPreset::Calibrated, OthersPreset::NonCooperative];

    /// The preset's name (`calibrated`, `non-cooperative`).
    pub fn name(self) -> &'static str {
        match self {
            OthersPreset::Calibrated => "calibrated",
            OthersPreset::NonCooperative => "non-cooperative",
        }
    }

    /// The others' config of this preset.
    pub fn config(self) -> OthersConfig {
        let calibrated = OthersConfig {
            max_speed: 5.0,
            neighbor_dist: 10.0,
            max_neighbors: 10,
            time_horizon: 5.0,
            time_horizon_obst: 5.0,
            orca_substeps: 5,
            avoidance_margin: 0.175,
            mutual_margin: false,
            sensed_velocity: SensedVelocity::Current,
            sense_typical: true,
            perturbation: 1e-4,
            retarget_distance: 1.0,
            roadmap: true,
            roadmap_clearance: 2.5,
        };
        match self {
            OthersPreset::Calibrated => calibrated,
            OthersPreset::NonCooperative => OthersConfig {
                orca_substeps: 1,
                avoidance_margin: 0.0,
                sensed_velocity: SensedVelocity::PreviousStep,
                ..calibrated
            },
        }
    }

    /// The preset whose config `cfg` is, if any.
    pub fn of(cfg: &OthersConfig) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.config() == *cfg)
    }
}

impl std::fmt::Display for OthersPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for OthersPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s.to_ascii_lowercase())
            .ok_or_else(|| {
                format!("unknown world preset `{s}`, expected calibrated or non-cooperative")
            })
    }
}
