//! A scenario as its file spells it ([`ScenarioFile`]): the team as `uav` (one UAV) or `uavs`
//! (a team), never both; [`Scenario`] holds the first member as `uav` and the rest as `mates`,
//! and writes a one-UAV mission as `uav`, so the paper's files are unchanged.

use serde::{Deserialize, Serialize};

use super::{
    NodeSpec, OtherSpec, Scenario, UavSpec, default_altitude, default_area, default_deadline,
    default_threshold,
};
use crate::config::default_no_fly_zones;
use crate::geometry::{Rect, Zone};

/// The scenario file's fields, in the file's order (SPEC.md).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    version: u32,
    #[serde(default)]
    seed: u64,
    #[serde(default = "default_area")]
    area: Rect,
    #[serde(default = "default_altitude")]
    altitude: f64,
    #[serde(default = "default_deadline")]
    deadline_s: f64,
    #[serde(default = "default_threshold")]
    snr_threshold_db: f64,
    #[serde(default = "default_no_fly_zones")]
    no_fly_zones: Vec<Zone>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    uav: Option<UavSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    uavs: Option<Vec<UavSpec>>,
    nodes: Vec<NodeSpec>,
    #[serde(default)]
    others: Vec<OtherSpec>,
}

impl TryFrom<ScenarioFile> for Scenario {
    type Error = String;

    fn try_from(f: ScenarioFile) -> Result<Self, String> {
        let (uav, mates) = match (f.uav, f.uavs) {
            (Some(uav), None) => (uav, Vec::new()),
            (None, Some(mut team)) => {
                if team.is_empty() {
                    return Err("uavs: a team needs at least one UAV".into());
                }
                let first = team.remove(0);
                (first, team)
            }
            (Some(_), Some(_)) => {
                return Err("give the UAVs as `uav` (one) or as `uavs` (a team), not both".into());
            }
            (None, None) => return Err("missing field `uav` (or `uavs`, for a team)".into()),
        };
        Ok(Scenario {
            version: f.version,
            seed: f.seed,
            area: f.area,
            altitude: f.altitude,
            deadline_s: f.deadline_s,
            snr_threshold_db: f.snr_threshold_db,
            no_fly_zones: f.no_fly_zones,
            uav,
            mates,
            nodes: f.nodes,
            others: f.others,
        })
    }
}

impl From<Scenario> for ScenarioFile {
    fn from(s: Scenario) -> Self {
        let (uav, uavs) = if s.mates.is_empty() {
            (Some(s.uav), None)
        } else {
            let mut team = Vec::with_capacity(1 + s.mates.len());
            team.push(s.uav);
            team.extend(s.mates);
            (None, Some(team))
        };
        ScenarioFile {
            version: s.version,
            seed: s.seed,
            area: s.area,
            altitude: s.altitude,
            deadline_s: s.deadline_s,
            snr_threshold_db: s.snr_threshold_db,
            no_fly_zones: s.no_fly_zones,
            uav,
            uavs,
            nodes: s.nodes,
            others: s.others,
        }
    }
}
