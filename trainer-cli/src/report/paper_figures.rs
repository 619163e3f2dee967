//! The missions of the paper's illustrated figures (Figs. 6, 7, 8 and 10): the ones `tables`
//! flies for its trajectory figures and `scenario --paper-figures` writes as scenario files
//! (the app's "Paper's figures" menu, `static/scenarios/`).

use anyhow::Result;
use serde::Serialize;
use uav_core::config::{GeneratorConfig, Range};
use uav_core::rng::{derive_seed, stream};
use uav_core::scenario::{Scenario, generate};

/// The seed the shipped scenario files are drawn with: the test seed of `tables`.
pub const SHIPPED_SEED: u64 = 2;

/// One figure: its file stem, caption and panels.
pub struct PaperFigure {
    /// File stem of the figure, e.g. `fig6-nodes`.
    pub stem: &'static str,
    /// What the panels vary, e.g. "N ∈ {8, 9, 10} nodes, D = 1, J ∈ [2, 10]".
    pub caption: &'static str,
    /// The missions, in panel order.
    pub panels: Vec<Panel>,
}

/// One panel of a figure: a mission.
pub struct Panel {
    /// Id of the scenario file, e.g. `fig6-n8`.
    pub id: String,
    /// The panel's title, e.g. "8 nodes".
    pub title: String,
    /// The mission.
    pub scenario: Scenario,
}

fn generator(nodes: u32, data: f64, others: (u32, u32)) -> GeneratorConfig {
    GeneratorConfig {
        deadline_s: 100.0,
        nodes: Range::new(nodes, nodes),
        data: Range::new(data, data),
        others: Range::new(others.0, others.1),
        ..GeneratorConfig::default()
    }
}

/// The figures' missions for `seed`: panel `i` of figure `k` is the first scenario of stream
/// `derive_seed(seed, 1000 + 10 k + i)` of its generator.
pub fn paper_figures(seed: u64) -> Result<Vec<PaperFigure>> {
    type Panels = Vec<(String, String, GeneratorConfig)>;
    let figs: Vec<(&'static str, &'static str, Panels)> = vec![
        (
            "fig6-nodes",
            "N ∈ {8, 9, 10} nodes, D = 1, J ∈ [2, 10]",
            [8u32, 9, 10]
                .iter()
                .map(|&n| {
                    let g = generator(n, 1.0, (2, 10));
                    (format!("fig6-n{n}"), format!("{n} nodes"), g)
                })
                .collect(),
        ),
        (
            "fig7-data",
            "D ∈ {1, 2, 3} data units per node, N = 7, J = 2",
            [1u32, 2, 3]
                .iter()
                .map(|&d| {
                    let g = generator(7, f64::from(d), (2, 2));
                    (format!("fig7-d{d}"), format!("{d} data units"), g)
                })
                .collect(),
        ),
        (
            "fig8-others",
            "J ∈ {2, 10, 20} other UAVs, N = 6, D = 1",
            [2u32, 10, 20]
                .iter()
                .map(|&j| {
                    let g = generator(6, 1.0, (j, j));
                    (format!("fig8-j{j}"), format!("{j} other UAVs"), g)
                })
                .collect(),
        ),
        (
            "fig10-threshold",
            "SNR threshold −5 dB and −4 dB, N = 5, D = 1, J = 2",
            [-5.0f64, -4.0]
                .iter()
                .map(|&t| {
                    let g = GeneratorConfig {
                        snr_threshold_db: t,
                        ..generator(5, 1.0, (2, 2))
                    };
                    (format!("fig10-t{}", -t), format!("T_s = {t} dB"), g)
                })
                .collect(),
        ),
    ];
    figs.into_iter()
        .enumerate()
        .map(|(k, (stem, caption, panels))| {
            let panels = panels
                .into_iter()
                .enumerate()
                .map(|(i, (id, title, g))| {
                    let key = 1000 + (k * 10 + i) as u64;
                    let scenario = generate(&g, &mut stream(derive_seed(seed, key), 0))?;
                    Ok(Panel {
                        id,
                        title,
                        scenario,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(PaperFigure {
                stem,
                caption,
                panels,
            })
        })
        .collect()
}

/// Two team missions for the app's menu beside the paper's figures (SPEC.md, "Teams"):
/// three harvesters sharing 24 nodes among 6 other UAVs, and four sharing 30 in a crowd of
/// 20; D in [1, 3], T_t = 100 s, the first scenario of stream `derive_seed(seed, 2000 + i)`.
pub fn team_presets(seed: u64) -> Result<Vec<Panel>> {
    [(3u32, 24u32, 6u32), (4, 30, 20)]
        .iter()
        .enumerate()
        .map(|(i, &(k, n, j))| {
            let g = GeneratorConfig {
                deadline_s: 100.0,
                team: Range::new(k, k),
                nodes: Range::new(n, n),
                others: Range::new(j, j),
                ..GeneratorConfig::default()
            };
            let scenario = generate(&g, &mut stream(derive_seed(seed, 2000 + i as u64), 0))?;
            Ok(Panel {
                id: format!("team{k}-n{n}-j{j}"),
                title: format!("Team of {k}"),
                scenario,
            })
        })
        .collect()
}

/// The menu entries of the team presets ([`team_presets`]), after the figures'.
pub fn team_index(presets: &[Panel]) -> Vec<ScenarioEntry> {
    presets
        .iter()
        .map(|p| ScenarioEntry {
            id: p.id.clone(),
            label: format!(
                "{}: N = {}, D 1-3, J = {}",
                p.title,
                p.scenario.nodes.len(),
                p.scenario.others.len()
            ),
            file: format!("{}.json", p.id),
        })
        .collect()
}

/// One entry of `static/scenarios/index.json`.
#[derive(Debug, Serialize)]
pub struct ScenarioEntry {
    /// Id (the file stem).
    pub id: String,
    /// Label for the menu.
    pub label: String,
    /// File name beside the index.
    pub file: String,
}

/// The index of the figures' scenario files, in menu order.
pub fn index(figures: &[PaperFigure]) -> Vec<ScenarioEntry> {
    let mut out = Vec::new();
    for f in figures {
        let fig = f
            .stem
            .split('-')
            .next()
            .unwrap_or(f.stem)
            .trim_start_matches("fig");
        for p in &f.panels {
            out.push(ScenarioEntry {
                id: p.id.clone(),
                label: format!("Fig. {fig}: {}", describe(&p.scenario, &p.title)),
                file: format!("{}.json", p.id),
            });
        }
    }
    out
}

/// "8 nodes, D = 1, J = 4", from the mission itself.
fn describe(s: &Scenario, title: &str) -> String {
    let data = s.nodes.first().map_or(0.0, |n| n.data);
    let summary = format!("N = {}, D = {data}, J = {}", s.nodes.len(), s.others.len());
    if title.starts_with("T_s") {
        format!("{title} ({summary})")
    } else {
        summary
    }
}
