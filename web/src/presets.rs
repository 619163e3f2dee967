//! The paper's illustrated missions: `static/scenarios/index.json` lists the scenario files
//! that `trainer-cli scenario --paper-figures` wrote (the missions of Figs. 6, 7, 8 and 10,
//! and two team missions); a
//! file is fetched when chosen and checked like any imported scenario.

use serde::Deserialize;
use uav_core::scenario::Scenario;

use crate::policies::fetch_text;

/// One entry of the menu: id (e.g. `fig6-n8`), label and file name under `scenarios/`, the
/// same shape as a policy manifest's entry.
pub use crate::policies::Entry as Preset;

/// `scenarios/index.json`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Index {
    /// The presets, in menu order.
    pub scenarios: Vec<Preset>,
}

/// Parses the index.
pub fn parse_index(text: &str) -> Result<Index, String> {
    crate::policies::parse_index_file(text, "scenarios/index.json")
}

/// Fetches the index.
pub async fn fetch_index() -> Result<Index, String> {
    parse_index(&fetch_text("scenarios/index.json").await?)
}

/// Fetches and validates a preset's scenario.
pub async fn fetch_preset(p: &Preset) -> Result<Scenario, String> {
    let url = format!("scenarios/{}", p.file);
    let text = fetch_text(&url).await?;
    Scenario::from_json(&text).map_err(|e| crate::plain::plain_error(&url, &e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_presets_parse_and_are_valid_missions() {
        let index = parse_index(include_str!("../../static/scenarios/index.json")).unwrap();
        assert_eq!(
            index.scenarios.len(),
            13,
            "Figs. 6, 7, 8 (three panels each) and 10 (two), and two teams"
        );
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../static/scenarios");
        for p in &index.scenarios {
            let text = std::fs::read_to_string(dir.join(&p.file)).unwrap();
            let s = Scenario::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", p.file));
            assert!(
                p.label.contains(&format!("N = {}", s.nodes.len())),
                "{}",
                p.label
            );
            if s.team_size() > 1 {
                assert!(p.label.starts_with(&format!("Team of {}", s.team_size())));
            }
        }
        assert!(parse_index("{}").is_err());
    }
}
