//! Configuration: one serde struct per concern, each `Default` holding the value that
//! `SPEC.md` fixes. Per-scenario quantities (area, altitude, deadline, SNR threshold, no-fly
//! zones) live in the [`crate::scenario::Scenario`] instead; the random generator's ranges live
//! in [`GeneratorConfig`].

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::geometry::{Rect, Vec2, Zone};

mod check;
mod others;
pub use check::{ConfigError, MAX_NODES, MAX_OTHERS, MAX_RAYS};
pub use others::{OthersConfig, OthersPreset, SensedVelocity};

/// Everything that shapes an episode except the scenario itself.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    /// Time step, goal tolerance and episode-ending switches.
    pub world: WorldConfig,
    /// The IoT radio link.
    pub radio: RadioConfig,
    /// The typical UAV's kinematics and action set.
    pub motion: MotionConfig,
    /// The other UAVs and their ORCA parameters.
    pub others: OthersConfig,
    /// What the typical UAV senses and how the state vector is laid out.
    pub sensing: SensingConfig,
    /// Reward weights.
    pub reward: RewardConfig,
}

impl EnvConfig {
    /// The configuration of one of the paper's hyper-parameter settings (S1, S2, S3). The
    /// deadline of a setting lives in the scenario; see [`Setting::deadline_s`].
    pub fn for_setting(setting: Setting) -> Self {
        let mut cfg = Self::default();
        cfg.reward.apply_setting(setting);
        cfg
    }

    /// This config with SPEC.md's episode rules (collisions and zone entries marked, not
    /// terminal), as every evaluation uses them: a policy trained with terminal zone entries is
    /// still judged by the paper's rules.
    pub fn for_evaluation(&self) -> Self {
        let mut cfg = self.clone();
        cfg.world.terminal_on_collision = false;
        cfg.world.terminal_on_zone = false;
        cfg
    }

    /// [`EnvConfig::for_evaluation`] in the world of `others`: the other UAVs are part of the
    /// world, not of the policy, so a policy trained in one world can be flown in another.
    pub fn for_evaluation_in(&self, others: &OthersConfig) -> Self {
        let mut cfg = self.for_evaluation();
        cfg.others = others.clone();
        cfg
    }
}

/// Time step, goal tolerance and episode-ending switches.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// Decision period Δt in seconds. Default 1.
    pub dt: f64,
    /// The typical UAV arrives when its path segment of a step passes within this distance of
    /// its destination; it then stops at the destination. Default 1.
    pub goal_tolerance: f64,
    /// End the episode at the first UAV collision (the paper marks collisions but goes on).
    /// Default false.
    pub terminal_on_collision: bool,
    /// End the episode at the first no-fly-zone or area-edge entry. Default false.
    pub terminal_on_zone: bool,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            dt: 1.0,
            goal_tolerance: 1.0,
            terminal_on_collision: false,
            terminal_on_zone: false,
        }
    }
}

/// Which form of the state's link indicator 1_nt to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinkIndicator {
    /// S_n ≥ T_s: what the link actually uses under TDMA (the default).
    Snr,
    /// The paper's form P^r_n / (N_s + Σ_{n'≠n} P^r_n') ≥ T_s.
    Sinr,
}

/// The IoT uplink (paper II-B..II-D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RadioConfig {
    /// Node transmit power P_n in dBm. Default 1 dBm (1.2589e-3 W).
    pub tx_power_dbm: f64,
    /// Noise power N_s in W. Default 1e-6.
    pub noise_w: f64,
    /// Path-loss exponent α. Default 2.
    pub path_loss_exponent: f64,
    /// Bandwidth factor: rate = bandwidth · log2(1 + S). Default 1.
    pub bandwidth: f64,
    /// Sub-steps over which the collected data of one step is integrated. Default 10.
    pub substeps: u32,
    /// Form of the state's link indicator. Default [`LinkIndicator::Snr`].
    pub link_indicator: LinkIndicator,
}

impl Default for RadioConfig {
    fn default() -> Self {
        Self {
            tx_power_dbm: 1.0,
            noise_w: 1e-6,
            path_loss_exponent: 2.0,
            bandwidth: 1.0,
            substeps: 10,
            link_indicator: LinkIndicator::Snr,
        }
    }
}

/// The typical UAV's kinematic limits and its action set (speeds × rotations).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionConfig {
    /// Maximum speed v_max. Default 5.
    pub max_speed: f64,
    /// Maximum rotation T_r per Δt, in radians. Default π/3.
    pub max_rotation: f64,
    /// Permissible speeds v_s. Default {0, 1.25, 2.5, 3.75, 5}.
    pub speeds: Vec<f64>,
    /// Permissible rotations φ_r in radians. Default {-π/3, -2π/9, -π/9, 0, π/9, 2π/9, π/3}.
    pub rotations: Vec<f64>,
}

impl Default for MotionConfig {
    fn default() -> Self {
        Self {
            max_speed: 5.0,
            max_rotation: PI / 3.0,
            speeds: vec![0.0, 1.25, 2.5, 3.75, 5.0],
            rotations: vec![
                -PI / 3.0,
                -2.0 * PI / 9.0,
                -PI / 9.0,
                0.0,
                PI / 9.0,
                2.0 * PI / 9.0,
                PI / 3.0,
            ],
        }
    }
}

/// Layout of the observation vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObservationLayout {
    /// The paper's 59 floats (own 9 + J^c × 7 + N^c × 7 + time left).
    Paper,
    /// The paper's floats plus range readings to the nearest no-fly zone or area edge and the
    /// absolute position / area size, so that a policy can locate the map.
    Mapped,
    /// `Mapped` plus one flag per action (beyond the paper): 1 when the action's step would
    /// end, or pass its midpoint, in a no-fly zone or outside the area (the shield's zone
    /// test), so that a plain policy can learn to keep out of any map's zones.
    Flagged,
    /// `Flagged` plus one clearance per action (beyond the paper): the smallest gap to the
    /// UAVs in the neighbour slots over the next step if it took the action and they kept
    /// their sensed velocities, capped at the sensing radius (the shield's clearance, from the
    /// state's own neighbours).
    Guarded,
    /// `Guarded` with each action's clearance to every sensed UAV (all within the sensing
    /// radius, not only the J^c in the neighbour slots): what the shield itself checks, so a
    /// plain policy sees every UAV the shield would refuse an action for (beyond the paper).
    /// Same length as `Guarded`.
    #[serde(rename = "guarded-all")]
    GuardedAll,
    /// `GuardedAll` for a team's member (beyond the paper; SPEC.md, "Teams"): its node slots
    /// hold the nearest active nodes of the member's own share of the team's split (the team
    /// planner's, computed before take-off from the scenario, which every member knows), so
    /// each member flies its share and leaves its mates'; its clearances are the shield's
    /// (every airborne mate counted wherever it is, as one that may stop or fly off at full
    /// speed). Same length as `Guarded`.
    Team,
}

impl ObservationLayout {
    /// Whether the layout holds one zone flag per action (`flagged`, both `guarded`s, `team`).
    pub fn has_zone_flags(self) -> bool {
        matches!(
            self,
            Self::Flagged | Self::Guarded | Self::GuardedAll | Self::Team
        )
    }

    /// Whether the layout holds one clearance per action (both `guarded`s and `team`).
    pub fn has_clearances(self) -> bool {
        matches!(self, Self::Guarded | Self::GuardedAll | Self::Team)
    }

    /// Whether each action's clearance counts every sensed UAV, not only the neighbour slots'
    /// (`guarded-all` and `team`).
    pub fn clears_all_sensed(self) -> bool {
        matches!(self, Self::GuardedAll | Self::Team)
    }
}

/// Scale of the received-power feature P^r_n in the observation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PowerScale {
    /// Watts, as in the paper (~1e-7); standardisation rescales it.
    Watts,
    /// dBm, 10·log10(P / 1 mW); padding slots stay 0.
    Dbm,
}

/// What the typical UAV senses and how its state is laid out (paper III-B).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensingConfig {
    /// Radius of the sensing region O, centre to centre. Default 10.
    pub radius: f64,
    /// J^c: neighbours kept in the state. Default 2.
    pub max_neighbors: usize,
    /// N^c: active nodes kept in the state. Default 5.
    pub max_nodes: usize,
    /// Whether the state holds the sensed UAVs at all; false zero-fills their slots (the
    /// no-collision-avoidance ablation: a policy that does not know other UAVs exist).
    /// Default true.
    pub sense_others: bool,
    /// Observation layout. Default [`ObservationLayout::Paper`].
    pub layout: ObservationLayout,
    /// Scale of the received-power feature. Default [`PowerScale::Watts`].
    pub power_scale: PowerScale,
    /// Number of range readings of the `mapped` layout, evenly spaced in the agent frame.
    /// Default 8.
    pub rays: usize,
    /// Range readings are capped at this distance. Default 20.
    pub ray_cap: f64,
}

impl Default for SensingConfig {
    fn default() -> Self {
        Self {
            radius: 10.0,
            max_neighbors: 2,
            max_nodes: 5,
            sense_others: true,
            layout: ObservationLayout::Paper,
            power_scale: PowerScale::Watts,
            rays: 8,
            ray_cap: 20.0,
        }
    }
}

/// The paper's three hyper-parameter settings (IV-C).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Setting {
    /// α2 = 10, d_b = 0.2, T_t = 100 s.
    S1,
    /// α2 = 30, d_b = 1, T_t = 200 s.
    S2,
    /// α2 = 50, d_b = 10, T_t = 200 s.
    S3,
}

impl Setting {
    /// All settings in order.
    pub const ALL: [Setting; 3] = [Setting::S1, Setting::S2, Setting::S3];

    /// Collision penalty α2.
    pub fn alpha2(self) -> f64 {
        match self {
            Setting::S1 => 10.0,
            Setting::S2 => 30.0,
            Setting::S3 => 50.0,
        }
    }

    /// Distance buffer d_b.
    pub fn distance_buffer(self) -> f64 {
        match self {
            Setting::S1 => 0.2,
            Setting::S2 => 1.0,
            Setting::S3 => 10.0,
        }
    }

    /// Mission deadline T_t in seconds.
    pub fn deadline_s(self) -> f64 {
        match self {
            Setting::S1 => 100.0,
            Setting::S2 | Setting::S3 => 200.0,
        }
    }

    /// Lower-case name (`s1`, `s2`, `s3`).
    pub fn name(self) -> &'static str {
        match self {
            Setting::S1 => "s1",
            Setting::S2 => "s2",
            Setting::S3 => "s3",
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Setting {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "s1" => Ok(Setting::S1),
            "s2" => Ok(Setting::S2),
            "s3" => Ok(Setting::S3),
            other => Err(format!("unknown setting `{other}`, expected s1, s2 or s3")),
        }
    }
}

/// Reward weights (paper III-B, eq. for R). α1 and α3..α6 are not given by the paper; the
/// defaults are the SPEC's starting points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// α1: reward per data unit collected. Default 1.
    pub alpha1: f64,
    /// α2: UAV collision penalty. Default 10 (S1).
    pub alpha2: f64,
    /// d_b: distance buffer of the collision term. Default 0.2 (S1).
    pub distance_buffer: f64,
    /// α3: no-fly-zone / area-edge penalty. Default 10 (= α2 of S1).
    pub alpha3: f64,
    /// α4: weight of the deadline term. Default 0.5.
    pub alpha4: f64,
    /// α5: arrival reward. Default 30.
    pub alpha5: f64,
    /// α6: step penalty. Default 0.05.
    pub alpha6: f64,
    /// β of the optional progress term β·(d_g,t − d_g,t+1), beyond the paper; 0 turns it off.
    /// Default 0.
    pub progress: f64,
    /// A penalty when the deadline passes without arrival (beyond the paper, whose R_t fades
    /// out near the destination); 0 turns it off. Default 0.
    #[serde(default)]
    pub timeout: f64,
    /// A penalty per radian of heading change in a step (beyond the paper: smooth flight);
    /// 0 turns it off. Default 0.
    #[serde(default)]
    pub turn: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            alpha1: 1.0,
            alpha2: Setting::S1.alpha2(),
            distance_buffer: Setting::S1.distance_buffer(),
            alpha3: Setting::S1.alpha2(),
            alpha4: 0.5,
            alpha5: 30.0,
            alpha6: 0.05,
            progress: 0.0,
            timeout: 0.0,
            turn: 0.0,
        }
    }
}

impl RewardConfig {
    /// Sets α2, d_b and α3 (= α2) from a setting.
    pub fn apply_setting(&mut self, setting: Setting) {
        self.alpha2 = setting.alpha2();
        self.distance_buffer = setting.distance_buffer();
        self.alpha3 = setting.alpha2();
    }
}

/// An inclusive range of values for the random generator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Range<T> {
    /// Smallest value.
    pub min: T,
    /// Largest value.
    pub max: T,
}

impl<T> Range<T> {
    /// A range from `min` to `max` inclusive.
    pub const fn new(min: T, max: T) -> Self {
        Self { min, max }
    }
}

impl Range<u32> {
    /// Exactly 1 (a team of one: the default, left out of a written config).
    pub fn is_one(&self) -> bool {
        self.min == 1 && self.max == 1
    }
}

/// The paper's per-episode randomisation (IV-B).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeneratorConfig {
    /// Area C. Default [0, 100] × [0, 100].
    pub area: Rect,
    /// Flight altitude H_V. Default 50.
    pub altitude: f64,
    /// Mission deadline T_t in s. Default 100.
    pub deadline_s: f64,
    /// SNR threshold T_s in dB. Default -5.
    pub snr_threshold_db: f64,
    /// No-fly zones. Default the two rectangles [30,45]×[55,75] and [60,75]×[20,40].
    pub no_fly_zones: Vec<Zone>,
    /// Departure area S. Default [0, 15] × [0, 15].
    pub departure: Rect,
    /// Landing area D. Default [85, 100] × [85, 100].
    pub landing: Rect,
    /// Radius of the typical UAV. Default 1.
    pub uav_radius: f64,
    /// Number of IoT nodes N. Default 5..=10.
    pub nodes: Range<u32>,
    /// Data per node D^L_0, uniform real. Default 1..3.
    pub data: Range<f64>,
    /// Number of other UAVs J. Default 2..=10.
    pub others: Range<u32>,
    /// Radius of other UAVs. Default 0.5..1.5.
    pub other_radius: Range<f64>,
    /// Preferred speed of other UAVs. Default 1..5.
    pub preferred_speed: Range<f64>,
    /// No other UAV starts within this distance of the typical UAV's start. Default 10 (the
    /// sensing radius).
    pub clear_start_radius: f64,
    /// Other UAVs start at least the sum of their radii plus this margin apart. Default 1.
    pub separation_margin: f64,
    /// The harvesting team's size K (SPEC.md, "Teams"), drawn per scenario in [1, 8]: the
    /// mates start in the departure area and land in the landing area, each at least 3 radii
    /// from the others'. Default 1..=1 (the paper's one UAV; nothing is drawn for it).
    #[serde(skip_serializing_if = "Range::is_one")]
    pub team: Range<u32>,
    /// Random maps (beyond the paper): when set, each scenario draws its own rectangular
    /// no-fly zones instead of `no_fly_zones`. Default none (the fixed map).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub random_zones: Option<RandomZonesConfig>,
}

/// Rectangular no-fly zones drawn per scenario (beyond the paper), the kind of map a person
/// draws in the app.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RandomZonesConfig {
    /// Number of zones. Default 1..=4.
    pub count: Range<u32>,
    /// Side lengths of a zone, drawn per side. Default 8..25.
    pub side: Range<f64>,
    /// Smallest gap between two zones, and between a zone and the departure or landing area.
    /// Default 5.
    pub gap: f64,
}

impl Default for RandomZonesConfig {
    fn default() -> Self {
        Self {
            count: Range::new(1, 4),
            side: Range::new(8.0, 25.0),
            gap: 5.0,
        }
    }
}

/// The default map of SPEC.md: two rectangular no-fly zones.
pub fn default_no_fly_zones() -> Vec<Zone> {
    vec![
        Zone::Rect(Rect::new(Vec2::new(30.0, 55.0), Vec2::new(45.0, 75.0))),
        Zone::Rect(Rect::new(Vec2::new(60.0, 20.0), Vec2::new(75.0, 40.0))),
    ]
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        Self {
            area: Rect::new(Vec2::ZERO, Vec2::new(100.0, 100.0)),
            altitude: 50.0,
            deadline_s: 100.0,
            snr_threshold_db: -5.0,
            no_fly_zones: default_no_fly_zones(),
            departure: Rect::new(Vec2::ZERO, Vec2::new(15.0, 15.0)),
            landing: Rect::new(Vec2::new(85.0, 85.0), Vec2::new(100.0, 100.0)),
            uav_radius: 1.0,
            nodes: Range::new(5, 10),
            data: Range::new(1.0, 3.0),
            others: Range::new(2, 10),
            other_radius: Range::new(0.5, 1.5),
            preferred_speed: Range::new(1.0, 5.0),
            clear_start_radius: 10.0,
            separation_margin: 1.0,
            team: Range::new(1, 1),
            random_zones: None,
        }
    }
}

impl GeneratorConfig {
    /// The generator for one of the paper's settings (only the deadline differs).
    pub fn for_setting(setting: Setting) -> Self {
        Self {
            deadline_s: setting.deadline_s(),
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluation_uses_the_specs_episode_rules() {
        let mut cfg = EnvConfig::for_setting(Setting::S3);
        cfg.world.terminal_on_zone = true;
        cfg.world.terminal_on_collision = true;
        let eval = cfg.for_evaluation();
        assert!(!eval.world.terminal_on_zone && !eval.world.terminal_on_collision);
        assert_eq!(eval.reward, cfg.reward);
        assert_eq!(eval.sensing, cfg.sensing);
    }

    #[test]
    fn settings_carry_the_papers_values() {
        assert_eq!(
            (
                Setting::S1.alpha2(),
                Setting::S1.distance_buffer(),
                Setting::S1.deadline_s()
            ),
            (10.0, 0.2, 100.0)
        );
        assert_eq!(
            (
                Setting::S2.alpha2(),
                Setting::S2.distance_buffer(),
                Setting::S2.deadline_s()
            ),
            (30.0, 1.0, 200.0)
        );
        assert_eq!(
            (
                Setting::S3.alpha2(),
                Setting::S3.distance_buffer(),
                Setting::S3.deadline_s()
            ),
            (50.0, 10.0, 200.0)
        );
        assert_eq!("S2".parse::<Setting>(), Ok(Setting::S2));
        assert!("s4".parse::<Setting>().is_err());
    }
}
