//! The Train panel's side of the training worker (`static/train/worker.js`): the messages the
//! page sends and receives (JSON text) and the panel's controls as HTML. The worker's wasm (the
//! training library) is not part of this crate, and it renders the run's figures (status
//! table, learning curve) itself: the page shows them, so the app's own wasm stays small.

use serde::{Deserialize, Serialize};

/// A message to the worker.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ToWorker {
    /// Train `recipe` (an id, e.g. `quick`) with `seed` in `setting` (the worker fetches the
    /// policy file whose environment a recipe trains in itself).
    Start {
        /// The recipe's id.
        recipe: String,
        /// The seed of the missions and the initial weights.
        seed: u32,
        /// The paper's setting (`s1`, `s2`, `s3`).
        setting: String,
    },
    /// Pause after the piece under way.
    Pause,
    /// Go on.
    Resume,
    /// Stop and drop the run.
    Stop,
}

/// A message from the worker.
#[derive(Clone, Debug, PartialEq)]
pub enum FromWorker {
    /// The run started: the panel's figures (HTML) before any training.
    Started {
        /// The status table and the run's facts.
        status: String,
        /// The learning curve (SVG).
        curve: String,
    },
    /// The figures again, about five times a second while running, and on a pause.
    Progress {
        /// The status table and the run's facts.
        status: String,
        /// The learning curve (SVG).
        curve: String,
    },
    /// A round (or a validation) finished: its index, what its network is (`round 3`,
    /// `500 episodes`) and the network (a policy file's JSON).
    Round {
        /// The round.
        round: u32,
        /// What the network is.
        label: String,
        /// The network.
        policy: Option<String>,
    },
    /// Every round is done.
    Done,
    /// The run was stopped.
    Stopped,
    /// The run failed.
    Error {
        /// Why.
        message: String,
    },
}

/// A message as sent: its `type` and the fields of every kind, each there or not. (A plain
/// struct rather than a tagged enum: serde's tagged enums buffer their input in generic code
/// that would weigh on the app's wasm.)
#[derive(Deserialize)]
struct Envelope {
    #[serde(rename = "type")]
    kind: String,
    status: Option<String>,
    curve: Option<String>,
    round: Option<u32>,
    label: Option<String>,
    policy: Option<String>,
    message: Option<String>,
}

impl FromWorker {
    /// Parses a message's text; the error says what was wrong with it.
    pub fn parse(text: &str) -> Result<Self, String> {
        let e: Envelope = serde_json::from_str(text)
            .map_err(|e| format!("the training worker's message: {e}"))?;
        let missing =
            |field: &str| format!("the training worker's `{}` message: no `{field}`", e.kind);
        let figures = |e: &Envelope| -> Result<(String, String), String> {
            Ok((
                e.status.clone().ok_or_else(|| missing("status"))?,
                e.curve.clone().ok_or_else(|| missing("curve"))?,
            ))
        };
        Ok(match e.kind.as_str() {
            "started" => {
                let (status, curve) = figures(&e)?;
                FromWorker::Started { status, curve }
            }
            "progress" => {
                let (status, curve) = figures(&e)?;
                FromWorker::Progress { status, curve }
            }
            "round" => FromWorker::Round {
                round: e.round.ok_or_else(|| missing("round"))?,
                label: e.label.clone().ok_or_else(|| missing("label"))?,
                policy: e.policy.clone(),
            },
            "done" => FromWorker::Done,
            "stopped" => FromWorker::Stopped,
            "error" => FromWorker::Error {
                message: e.message.clone().ok_or_else(|| missing("message"))?,
            },
            other => {
                return Err(format!(
                    "the training worker's message: unknown type `{other}`"
                ));
            }
        })
    }
}

/// What the panel's run is doing (as the page's buttons left it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrainState {
    /// Nothing started (or stopped).
    Idle,
    /// The worker is loading or starting the run.
    Loading,
    /// Training.
    Running,
    /// Paused.
    Paused,
    /// The run is done.
    Done,
}

/// Text made safe for HTML.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A recipe the panel offers (one of the library's `BrowserRecipe`s: a test in `tests/`
/// checks the ids and labels are theirs).
pub struct Recipe {
    /// Its id.
    pub id: &'static str,
    /// Its label.
    pub label: &'static str,
    /// What it does, under the menu.
    pub about: &'static str,
}

/// The recipes the panel offers, in the library's order.
pub const RECIPES: [Recipe; 2] = [
    Recipe {
        id: "quick",
        label: "Quick: learn from the planner",
        about: "The planner's decisions distilled into the paper's network behind the safety shield, on the paper's missions (2-10 other UAVs); a few minutes.",
    },
    Recipe {
        id: "paper",
        label: "The paper's D3QN",
        about: "Plain reinforcement learning, the paper's algorithm: D3QN with ε-greedy exploration over 10 000 episodes of the S1 setting, the shipped d3qn-s1-long's recipe; hours (pause it, or leave the tab open).",
    },
];

/// The paper's settings the panel offers: id and label (the library's `setting_id`s).
pub const SETTINGS: [(&str, &str); 3] = [
    ("s1", "S1 (α2 = 10, T_t = 100 s)"),
    ("s2", "S2 (α2 = 30, T_t = 200 s)"),
    ("s3", "S3 (α2 = 50, T_t = 200 s)"),
];

/// The panel's controls as HTML: closed, one button; open, the recipe, the setting, the seed, the run's
/// buttons (each enabled as the state allows), the trained network's ("Fly it now", "Export")
/// and "Import policy" (a policy file flown as the trained one is), and an error.
pub fn controls_html(
    open: bool,
    state: TrainState,
    recipe: &str,
    setting: &str,
    seed: u32,
    has_network: bool,
    error: Option<&str>,
) -> String {
    if !open {
        return r#"<button data-testid="train-open">Open training</button><span class="muted"> Teach a network in this tab.</span>"#.to_string();
    }
    let busy = matches!(
        state,
        TrainState::Loading | TrainState::Running | TrainState::Paused
    );
    let off = |disabled: bool| if disabled { " disabled" } else { "" };
    let options: String = RECIPES
        .iter()
        .map(|r| {
            let sel = if r.id == recipe { " selected" } else { "" };
            format!(r#"<option value="{}"{sel}>{}</option>"#, r.id, r.label)
        })
        .collect();
    let settings: String = SETTINGS
        .iter()
        .map(|(id, label)| {
            let sel = if *id == setting { " selected" } else { "" };
            format!(r#"<option value="{id}"{sel}>{label}</option>"#)
        })
        .collect();
    let about = RECIPES
        .iter()
        .find(|r| r.id == recipe)
        .map_or("", |r| r.about);
    let pause = if state == TrainState::Paused {
        "Resume"
    } else {
        "Pause"
    };
    let mut h = format!(
        r#"<label class="row">Recipe <select data-testid="train-recipe"{b}>{options}</select></label><label class="row">Setting <select data-testid="train-setting"{b}>{settings}</select></label><label class="row">Seed <input type="number" min="0" data-testid="train-seed" value="{seed}"{b}></label><div class="muted" data-testid="train-recipe-about">{about}</div><div class="row buttons"><button data-testid="train-start"{b}>Train</button><button data-testid="train-pause"{p}>{pause}</button><button data-testid="train-stop"{s}>Stop</button></div>"#,
        b = off(busy),
        p = off(!matches!(state, TrainState::Running | TrainState::Paused)),
        s = off(!busy),
    );
    if state == TrainState::Loading {
        h += r#"<div class="muted" data-testid="train-loading">Loading the training worker and starting the run…</div>"#;
    }
    if let Some(e) = error {
        h += &format!(
            r#"<div class="error" data-testid="train-error">{}</div>"#,
            escape(e)
        );
    }
    h += &format!(
        r#"<div class="row buttons"><button data-testid="train-fly"{n}>Fly it now</button><button data-testid="train-export"{n}>Export</button><label class="file-button">Import policy<input type="file" accept=".json,application/json" data-testid="train-import"></label></div>"#,
        n = off(!has_network)
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_workers_messages_parse_and_missing_fields_are_named() {
        let m = FromWorker::parse(
            r#"{"type":"progress","status":"<table></table>","curve":"<svg></svg>"}"#,
        )
        .unwrap();
        assert_eq!(
            m,
            FromWorker::Progress {
                status: "<table></table>".into(),
                curve: "<svg></svg>".into()
            }
        );
        let r = FromWorker::parse(r#"{"type":"round","round":3,"label":"round 4","policy":"{}"}"#)
            .unwrap();
        assert_eq!(
            r,
            FromWorker::Round {
                round: 3,
                label: "round 4".into(),
                policy: Some("{}".into())
            }
        );
        let e = FromWorker::parse(r#"{"type":"round","round":3}"#).unwrap_err();
        assert_eq!(e, "the training worker's `round` message: no `label`");
        assert_eq!(
            FromWorker::parse(r#"{"type":"done"}"#),
            Ok(FromWorker::Done)
        );
        let e = FromWorker::parse(r#"{"type":"later"}"#).unwrap_err();
        assert_eq!(e, "the training worker's message: unknown type `later`");
        let e = FromWorker::parse(r#"{"type":"round","policy":"{}"}"#).unwrap_err();
        assert_eq!(e, "the training worker's `round` message: no `round`");
        let e = FromWorker::parse(r#"{"type":"started","status":""}"#).unwrap_err();
        assert_eq!(e, "the training worker's `started` message: no `curve`");
        assert!(
            FromWorker::parse("[")
                .unwrap_err()
                .starts_with("the training worker's message: ")
        );
    }

    #[test]
    fn the_page_sends_tagged_messages() {
        let start = ToWorker::Start {
            recipe: "quick".into(),
            seed: 1,
            setting: "s2".into(),
        };
        assert_eq!(
            serde_json::to_string(&start).unwrap(),
            r#"{"type":"start","recipe":"quick","seed":1,"setting":"s2"}"#
        );
        assert_eq!(
            serde_json::to_string(&ToWorker::Pause).unwrap(),
            r#"{"type":"pause"}"#
        );
    }

    #[test]
    fn the_controls_enable_what_the_state_allows() {
        let closed = controls_html(false, TrainState::Idle, "quick", "s1", 1, false, None);
        assert!(closed.contains(r#"data-testid="train-open""#) && !closed.contains("train-start"));
        let idle = controls_html(
            true,
            TrainState::Idle,
            "quick",
            "s1",
            7,
            false,
            Some("a <b> error"),
        );
        assert!(
            idle.contains(r#"<button data-testid="train-start">"#),
            "{idle}"
        );
        assert!(
            idle.contains(r#"<button data-testid="train-pause" disabled>"#),
            "{idle}"
        );
        assert!(
            idle.contains(r#"<button data-testid="train-fly" disabled>"#),
            "{idle}"
        );
        assert!(
            idle.contains(r#"value="7">"#) && idle.contains("a &lt;b&gt; error"),
            "{idle}"
        );
        let paused = controls_html(true, TrainState::Paused, "quick", "s3", 7, true, None);
        assert!(
            paused.contains(r#"<button data-testid="train-start" disabled>"#),
            "{paused}"
        );
        assert!(
            paused.contains(r#"<button data-testid="train-pause">Resume</button>"#),
            "{paused}"
        );
        assert!(
            paused.contains(r#"<button data-testid="train-export">"#),
            "{paused}"
        );
        assert!(
            paused.contains(r#"<option value="quick" selected>"#)
                && paused.contains(r#"<option value="s3" selected>"#)
                && paused.contains(r#"<select data-testid="train-setting" disabled>"#),
            "{paused}"
        );
        let loading = controls_html(true, TrainState::Loading, "quick", "s1", 7, false, None);
        assert!(loading.contains("train-loading"), "{loading}");
        let paper = controls_html(true, TrainState::Idle, "paper", "s2", 1, false, None);
        assert!(
            paper.contains(r#"<option value="paper" selected>The paper's D3QN</option>"#)
                && paper.contains("10 000 episodes"),
            "{paper}"
        );
    }
}
