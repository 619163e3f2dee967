//! The page: the canvas (or two, side by side), the mission editor, the player and the panel.
//!
//! State that the UI shows lives in signals; the simulation (worlds, policies, trails) lives in
//! one non-reactive stored value that the animation loop steps and draws, and the panel reads it
//! when `tick` changes (ten times a second while playing).

use std::collections::BTreeMap;
use std::sync::Arc;

use leptos::html;
use leptos::prelude::*;
use uav_core::config::{GeneratorConfig, OthersPreset};
use uav_core::geometry::Vec2;
use uav_core::policy::PolicyChoice;
use uav_core::policy::choice::SHIELD_SUFFIX;
use uav_core::rng::stream;
use uav_core::scenario::{Scenario, generate};
use wasm_bindgen::JsCast;

use crate::batch::Batch;
use crate::editor::Entity;
use crate::mission::Mission;
use crate::policies::{self, Entry};
use crate::view::View;

mod animation;
mod canvas;
mod editing;
mod files;
mod legend;
mod panel;
mod training;

use animation::start_animation;
use canvas::MapCanvas;
use editing::EditorControls;
use files::{BatchControls, FileControls};
use legend::Legend;
use panel::{Banners, Messages, PlayerControls, RunStatus};
use training::TrainControls;

/// What a click on the map does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Select and drag.
    Select,
    /// Add an IoT node.
    AddNode,
    /// Add another UAV.
    AddOther,
    /// Add a harvesting team mate (SPEC.md, "Teams"; up to 8 members).
    AddHarvester,
    /// Drag out a rectangular no-fly zone.
    AddZone,
}

/// The non-reactive part: the simulation and the pointer state.
struct Sim {
    mission: Option<Mission>,
    batch: Option<Batch>,
    /// Simulated seconds not yet stepped (fraction of a step drives interpolation).
    pending: f64,
    last_frame: Option<f64>,
    drag: Option<Drag>,
    views: [Option<View>; 2],
    frames: u32,
    fps_since: f64,
    /// Time spent in our frame callback (stepping + drawing), summed since `fps_since`.
    work_ms: f64,
}

#[derive(Clone, Copy, Debug)]
enum Drag {
    Entity { entity: Entity, grab: Vec2 },
    Zone { from: Vec2, to: Vec2 },
}

fn now() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// The baselines' menu entries: id, label and description.
fn baseline_entries() -> [(&'static str, &'static str, &'static str); 5] {
    [
        (
            "planner",
            "Planner (no learning)",
            "A classical planner beyond the paper: it simulates the mission to choose where to pass each node (collecting on the way, hovering only where the link needs it), flies zone-free legs and always flies behind the safety shield.",
        ),
        (
            "planner-hover",
            "Planner, hovering (no learning)",
            "The planner before it learned to collect on the way: the shortest tour over the nodes, hovering above each until it is empty, behind the safety shield.",
        ),
        (
            "planner-team",
            "Team planner (no learning)",
            "For a team of harvesters: the nodes split among the members before take-off so that their missions are about as long, each member flying the planner on its share behind the safety shield. With one UAV, the planner.",
        ),
        (
            "waypoints",
            "Nodes as waypoints",
            "The paper's baseline: it flies to each node in turn on a held heading, then to the destination.",
        ),
        (
            "straight",
            "Straight line",
            "Straight to the destination within the kinematic limits, collecting what it passes.",
        ),
    ]
}

/// The default scenario: the paper's randomisation with seed 7.
fn default_scenario() -> Scenario {
    generate(&GeneratorConfig::default(), &mut stream(7, 0))
        .expect("the default scenario generates")
}

/// Handles shared by the components (all `Copy`).
#[derive(Clone, Copy)]
struct Ctx {
    scenario: RwSignal<Scenario>,
    error: RwSignal<Option<String>>,
    notice: RwSignal<Option<String>>,
    /// Whether "why this move" is shown.
    explain: RwSignal<bool>,
    /// A fix offered with the error: the button's label and the scenario it would apply.
    fix: RwSignal<Option<(String, Scenario)>>,
    playing: RwSignal<bool>,
    speed: RwSignal<f64>,
    tick: RwSignal<u64>,
    tool: RwSignal<Tool>,
    selected: RwSignal<Option<Entity>>,
    policy_a: RwSignal<String>,
    policy_b: RwSignal<String>,
    compare: RwSignal<bool>,
    manifest: RwSignal<Vec<Entry>>,
    /// The trained policies fetched so far, by manifest id (plain choices).
    loaded: RwSignal<BTreeMap<String, PolicyChoice>>,
    /// The other UAVs' world.
    world: RwSignal<OthersPreset>,
    loading: RwSignal<Option<String>>,
    fps: RwSignal<f64>,
    frame_ms: RwSignal<f64>,
    seed: RwSignal<u64>,
    batch_progress: RwSignal<Option<(u64, u64)>>,
    batch_result: RwSignal<Option<(String, uav_core::metrics::Summary)>>,
    share_link: RwSignal<String>,
    sim: StoredValue<Sim, LocalStorage>,
}

impl Ctx {
    /// The policy choice for an id, if it is ready (baselines always are).
    fn choice(&self, id: &str) -> Option<PolicyChoice> {
        self.loaded
            .with_untracked(|l| PolicyChoice::parse(id, |base| l.get(base).cloned(), &[]).ok())
    }

    fn choices(&self) -> Vec<PolicyChoice> {
        let mut ids = vec![self.policy_a.get_untracked()];
        if self.compare.get_untracked() {
            ids.push(self.policy_b.get_untracked());
        }
        ids.iter().filter_map(|id| self.choice(id)).collect()
    }

    /// Rebuilds the runs from the scenario (back to t = 0) and stops playing.
    fn reset(&self) {
        let scenario = self.scenario.get_untracked();
        let choices = self.choices();
        let result = Mission::new(scenario, &choices, &self.world.get_untracked().config());
        self.sim.update_value(|s| {
            s.pending = 0.0;
            match result {
                Ok(m) => s.mission = Some(m),
                Err(e) => {
                    self.error.set(Some(e));
                    s.mission = None;
                }
            }
        });
        self.playing.set(false);
        self.tick.update(|t| *t += 1);
    }

    /// Play or pause; a finished mission starts again from t = 0.
    fn toggle_play(&self) {
        let done = self
            .sim
            .with_value(|s| s.mission.as_ref().is_none_or(|m| m.all_done()));
        if done {
            self.reset();
        }
        self.playing.update(|p| *p = !*p);
    }

    /// Pauses and advances every run by one step.
    fn step_once(&self) {
        self.playing.set(false);
        self.sim.update_value(|s| {
            if let Some(m) = s.mission.as_mut() {
                m.step();
                if m.all_done() {
                    m.measure_decisions(&now);
                }
                s.pending = 0.0;
            }
        });
        self.tick.update(|t| *t += 1);
    }

    /// The keyboard shortcuts: Space plays or pauses, → steps, R resets. Keys typed into a
    /// field, or pressed on a focused control (where Space already clicks it), are left alone.
    fn on_key(&self, ev: &web_sys::KeyboardEvent) {
        if ev.ctrl_key() || ev.meta_key() || ev.alt_key() {
            return;
        }
        let on_control = ev
            .target()
            .and_then(|t| t.dyn_into::<web_sys::Element>().ok())
            .is_some_and(|e| {
                matches!(
                    e.tag_name().to_ascii_lowercase().as_str(),
                    "input" | "select" | "textarea" | "button"
                )
            });
        if on_control {
            return;
        }
        match ev.key().as_str() {
            " " => self.toggle_play(),
            "ArrowRight" => self.step_once(),
            "r" | "R" => self.reset(),
            _ => return,
        }
        ev.prevent_default();
    }

    /// Replaces the scenario after an edit (or shows why the edit was refused).
    fn apply(&self, result: Result<Scenario, String>) {
        self.fix.set(None);
        match result {
            Ok(s) => {
                self.scenario.set(s);
                self.error.set(None);
                self.reset();
            }
            Err(e) => self.error.set(Some(e)),
        }
    }

    /// After `id` failed to load: `back`'s menu shows its previous policy again.
    fn go_back(&self, id: &str, back: Option<(RwSignal<String>, String)>) {
        if let Some((menu, previous)) = back
            && menu.get_untracked() == id
            && previous != id
        {
            menu.set(previous);
        }
    }

    /// Loads the share link in the URL's fragment, if it holds one; a broken one is reported and
    /// the mission kept.
    fn on_hash(&self) {
        let hash = web_sys::window()
            .and_then(|w| w.location().hash().ok())
            .unwrap_or_default();
        match crate::share::decode(&hash) {
            Ok(Some(s)) => self.apply(Ok(s)),
            Ok(None) => {}
            Err(e) => self.error.set(Some(e)),
        }
    }

    /// Makes sure the policy `id` is loaded, then resets. If it cannot be loaded (the file is
    /// missing or of the wrong shape) the error says why and `back`'s menu, if it still shows
    /// `id`, goes back to the policy it showed before, so the mission still flies.
    fn ensure_loaded(&self, id: String, back: Option<(RwSignal<String>, String)>) {
        if self.choice(&id).is_some() {
            self.reset();
            return;
        }
        let base = id.strip_suffix(SHIELD_SUFFIX).unwrap_or(&id);
        let Some(entry) = self
            .manifest
            .with_untracked(|m| m.iter().find(|e| e.id == base).cloned())
        else {
            self.error.set(Some(format!("unknown policy `{id}`")));
            self.go_back(&id, back);
            return;
        };
        let ctx = *self;
        ctx.loading.set(Some(entry.label.clone()));
        leptos::task::spawn_local(async move {
            match policies::fetch_policy(&entry).await {
                Ok(file) => match PolicyChoice::learned(entry.id.clone(), Arc::new(file)) {
                    Ok(choice) => {
                        ctx.loaded.update(|l| {
                            l.insert(entry.id.clone(), choice);
                        });
                        // Clear an earlier failure to load a policy, never another message (a broken
                        // share link's report must survive the default policy's loading).
                        if ctx.error.with_untracked(|e| {
                            e.as_deref().is_some_and(|e| e.starts_with("policies/"))
                        }) {
                            ctx.error.set(None);
                        }
                    }
                    Err(e) => {
                        ctx.error.set(Some(format!("policies/{}: {e}", entry.id)));
                        ctx.go_back(&id, back);
                    }
                },
                Err(e) => {
                    ctx.error.set(Some(e));
                    ctx.go_back(&id, back);
                }
            }
            ctx.loading.set(None);
            ctx.reset();
        });
    }
}

/// The app.
#[component]
pub fn App() -> impl IntoView {
    // A share link in the URL wins over the default scenario; a broken one is reported and the
    // default kept.
    let hash = web_sys::window()
        .and_then(|w| w.location().hash().ok())
        .unwrap_or_default();
    let (initial, initial_error) = match crate::share::decode(&hash) {
        Ok(Some(s)) => (s, None),
        Ok(None) => (default_scenario(), None),
        Err(e) => (default_scenario(), Some(e)),
    };
    let ctx = Ctx {
        scenario: RwSignal::new(initial),
        error: RwSignal::new(initial_error),
        notice: RwSignal::new(None),
        fix: RwSignal::new(None),
        explain: RwSignal::new(false),
        playing: RwSignal::new(false),
        speed: RwSignal::new(5.0),
        tick: RwSignal::new(0),
        tool: RwSignal::new(Tool::Select),
        selected: RwSignal::new(None),
        policy_a: RwSignal::new("waypoints".into()),
        policy_b: RwSignal::new("straight".into()),
        compare: RwSignal::new(false),
        manifest: RwSignal::new(Vec::new()),
        loaded: RwSignal::new(BTreeMap::new()),
        world: RwSignal::new(OthersPreset::default()),
        loading: RwSignal::new(None),
        fps: RwSignal::new(0.0),
        frame_ms: RwSignal::new(0.0),
        seed: RwSignal::new(7),
        batch_progress: RwSignal::new(None),
        batch_result: RwSignal::new(None),
        share_link: RwSignal::new(String::new()),
        sim: StoredValue::new_local(Sim {
            mission: None,
            batch: None,
            pending: 0.0,
            last_frame: None,
            drag: None,
            views: [None, None],
            frames: 0,
            fps_since: 0.0,
            work_ms: 0.0,
        }),
    };
    ctx.reset();

    // The manifest of shipped policies; the first learned one becomes the default policy.
    leptos::task::spawn_local(async move {
        match policies::fetch_text("policies/index.json")
            .await
            .and_then(|t| policies::parse_manifest(&t))
        {
            Ok(m) => {
                let first = m.policies.first().map(|e| e.id.clone());
                ctx.manifest.set(m.policies);
                if let Some(id) = first {
                    let before = ctx.policy_a.get_untracked();
                    ctx.policy_a.set(id.clone());
                    ctx.ensure_loaded(id, Some((ctx.policy_a, before)));
                }
            }
            Err(e) => ctx.notice.set(Some(format!(
                "No trained policies: {e}. The baselines still fly."
            ))),
        }
    });

    let canvas_a: NodeRef<html::Canvas> = NodeRef::new();
    let canvas_b: NodeRef<html::Canvas> = NodeRef::new();
    start_animation(ctx, [canvas_a, canvas_b]);
    let keys = window_event_listener(leptos::ev::keydown, move |ev| ctx.on_key(&ev));
    on_cleanup(move || keys.remove());
    // A share link pasted into this tab changes only the fragment (the page does not reload):
    // it is loaded as one opened in a new tab is.
    let hash = window_event_listener(leptos::ev::hashchange, move |_| ctx.on_hash());
    on_cleanup(move || hash.remove());

    view! {
        <header class="top">
            <h1>"skyharvest"</h1>
            <span class="subtitle">"A UAV collects IoT data on its way to landing and dodges UAVs it cannot talk to (D3QN, Wang et al. 2022)"</span>
        </header>
        <main class="layout">
            <section class="stage">
                <div class="canvases">
                    <MapCanvas ctx=ctx node_ref=canvas_a index=0 />
                    <MapCanvas ctx=ctx node_ref=canvas_b index=1 />
                </div>
                <Banners ctx=ctx />
                <Legend />
            </section>
            <aside class="panel">
                <Messages ctx=ctx />
                <PlayerControls ctx=ctx />
                <RunStatus ctx=ctx />
                <EditorControls ctx=ctx />
                <FileControls ctx=ctx />
                <BatchControls ctx=ctx />
                <TrainControls ctx=ctx />
            </aside>
        </main>
    }
}
