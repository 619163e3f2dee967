//! The page: the canvas (or two, side by side), the mission editor, the player and the panel.
//!
//! State that the UI shows lives in signals; the simulation (worlds, policies, trails) lives in
//! one non-reactive stored value that the animation loop steps and draws, and the panel reads it
//! when `tick` changes (ten times a second while playing).

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::Rc;
use std::sync::Arc;

use leptos::html;
use leptos::prelude::*;
use uav_core::config::{GeneratorConfig, OthersPreset, Range};
use uav_core::geometry::Vec2;
use uav_core::policy::PolicyChoice;
use uav_core::policy::choice::SHIELD_SUFFIX;
use uav_core::rng::stream;
use uav_core::scenario::{Scenario, generate, generate_others};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::Closure;

use crate::batch::Batch;
use crate::editor::{self, Entity};
use crate::mission::Mission;
use crate::policies::{self, Entry};
use crate::render::{self, Overlay};
use crate::view::View;

/// What a click on the map does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Select and drag.
    Select,
    /// Add an IoT node.
    AddNode,
    /// Add another UAV.
    AddOther,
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

fn baseline_entries() -> Vec<(String, String)> {
    vec![
        (
            "planner".into(),
            "Planner + safety shield (beyond the paper, no learning)".into(),
        ),
        ("waypoints".into(), "Nodes as waypoints (baseline)".into()),
        ("straight".into(), "Straight line (baseline)".into()),
        (
            format!("straight{SHIELD_SUFFIX}"),
            "Straight line + safety shield (baseline)".into(),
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

    /// Replaces the scenario after an edit (or shows why the edit was refused).
    fn apply(&self, result: Result<Scenario, String>) {
        match result {
            Ok(s) => {
                self.scenario.set(s);
                self.error.set(None);
                self.reset();
            }
            Err(e) => self.error.set(Some(e)),
        }
    }

    /// Makes sure the policy `id` is loaded, then resets.
    fn ensure_loaded(&self, id: String) {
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
                    Err(e) => ctx.error.set(Some(format!("policies/{}: {e}", entry.id))),
                },
                Err(e) => ctx.error.set(Some(e)),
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
                    ctx.policy_a.set(id.clone());
                    ctx.ensure_loaded(id);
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
            </section>
            <aside class="panel">
                <Messages ctx=ctx />
                <PlayerControls ctx=ctx />
                <RunStatus ctx=ctx />
                <EditorControls ctx=ctx />
                <FileControls ctx=ctx />
                <BatchControls ctx=ctx />
            </aside>
        </main>
    }
}

/// The animation loop: steps the runs at the chosen speed, runs batch slices, draws.
fn start_animation(ctx: Ctx, canvases: [NodeRef<html::Canvas>; 2]) {
    let callback: Rc<RefCell<Option<Closure<dyn FnMut(f64)>>>> = Rc::new(RefCell::new(None));
    let again = callback.clone();
    *callback.borrow_mut() = Some(Closure::new(move |t: f64| {
        frame(ctx, &canvases, t);
        if let (Some(w), Some(cb)) = (web_sys::window(), again.borrow().as_ref()) {
            let _ = w.request_animation_frame(cb.as_ref().unchecked_ref());
        }
    }));
    if let (Some(w), Some(cb)) = (web_sys::window(), callback.borrow().as_ref()) {
        let _ = w.request_animation_frame(cb.as_ref().unchecked_ref());
    }
}

fn frame(ctx: Ctx, canvases: &[NodeRef<html::Canvas>; 2], t: f64) {
    let started = now();
    let playing = ctx.playing.get_untracked();
    let speed = ctx.speed.get_untracked();
    let mut refresh = false;
    let mut finished = false;
    ctx.sim.update_value(|s| {
        let dt = s
            .last_frame
            .map_or(0.0, |last| ((t - last) / 1000.0).clamp(0.0, 0.25));
        s.last_frame = Some(t);
        s.frames += 1;
        if t - s.fps_since >= 1000.0 {
            ctx.fps.set(s.frames as f64 * 1000.0 / (t - s.fps_since));
            ctx.frame_ms.set(if s.frames > 0 {
                s.work_ms / s.frames as f64
            } else {
                0.0
            });
            s.frames = 0;
            s.work_ms = 0.0;
            s.fps_since = t;
            refresh = true;
        }
        if playing && let Some(m) = s.mission.as_mut() {
            // One step is Δt = 1 s of mission time.
            s.pending += dt * speed;
            let mut steps = 0;
            while s.pending >= 1.0 && steps < 64 {
                s.pending -= 1.0;
                steps += 1;
                m.step(&now);
                refresh = true;
            }
            if m.all_done() {
                s.pending = 0.0;
                finished = true;
            }
        }
        if let Some(b) = s.batch.as_mut() {
            b.run_slice(8.0, &now);
            ctx.batch_progress.set(Some((b.done(), b.total())));
            if b.finished() {
                let label = ctx.policy_a.get_untracked();
                match &b.error {
                    Some(e) => ctx.error.set(Some(e.clone())),
                    None => ctx.batch_result.set(Some((label, b.summary()))),
                }
                s.batch = None;
                ctx.batch_progress.set(None);
            }
        }
    });
    if finished {
        ctx.playing.set(false);
    }
    if refresh {
        ctx.tick.update(|t| *t += 1);
    }
    for (i, node) in canvases.iter().enumerate() {
        draw_canvas(ctx, node, i);
    }
    let spent = now() - started;
    ctx.sim.update_value(|s| s.work_ms += spent);
}

fn draw_canvas(ctx: Ctx, node: &NodeRef<html::Canvas>, index: usize) {
    let Some(canvas) = node.get_untracked() else {
        return;
    };
    let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
    // Follow the element's size, crisp on high-DPI screens.
    let (cw, ch) = (canvas.client_width() as f64, canvas.client_height() as f64);
    if cw <= 0.0 || ch <= 0.0 {
        return;
    }
    let (w, h) = ((cw * dpr).round() as u32, (ch * dpr).round() as u32);
    if canvas.width() != w || canvas.height() != h {
        canvas.set_width(w);
        canvas.set_height(h);
    }
    let Ok(Some(ctx2d)) = canvas.get_context("2d") else {
        return;
    };
    let Ok(ctx2d) = ctx2d.dyn_into::<web_sys::CanvasRenderingContext2d>() else {
        return;
    };
    let selected = ctx.selected.get_untracked();
    let title_a = ctx.policy_a.get_untracked();
    let title_b = ctx.policy_b.get_untracked();
    ctx.sim.update_value(|s| {
        let Some(m) = s.mission.as_ref() else { return };
        let Some(run) = m.runs.get(index) else { return };
        let view = View::fit(m.scenario.area, w as f64, h as f64, 14.0 * dpr);
        let drawing_zone = match s.drag {
            Some(Drag::Zone { from, to }) => Some((from, to)),
            _ => None,
        };
        let title = if index == 0 { title_a } else { title_b };
        let overlay = Overlay {
            selected,
            drawing_zone,
            alpha: s.pending.clamp(0.0, 1.0),
            dpr,
            title: &title,
        };
        render::draw(
            &ctx2d,
            w as f64,
            h as f64,
            &view,
            &m.scenario,
            run,
            &overlay,
        );
        s.views[index] = Some(view);
    });
}

fn world_point(
    ctx: Ctx,
    index: usize,
    canvas: &web_sys::HtmlCanvasElement,
    ev: &web_sys::PointerEvent,
) -> Option<Vec2> {
    let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
    let rect = canvas.get_bounding_client_rect();
    let c = Vec2::new(
        (ev.client_x() as f64 - rect.left()) * dpr,
        (ev.client_y() as f64 - rect.top()) * dpr,
    );
    ctx.sim
        .with_value(|s| s.views[index].map(|v| v.to_world(c)))
}

/// One map canvas with its pointer handling.
#[component]
fn MapCanvas(ctx: Ctx, node_ref: NodeRef<html::Canvas>, index: usize) -> impl IntoView {
    let visible = move || index == 0 || ctx.compare.get();
    let on_down = move |ev: web_sys::PointerEvent| {
        let Some(canvas) = node_ref.get_untracked() else {
            return;
        };
        let Some(p) = world_point(ctx, index, &canvas, &ev) else {
            return;
        };
        let _ = canvas.set_pointer_capture(ev.pointer_id());
        if ctx.playing.get_untracked() {
            ctx.notice.set(Some("Pause to edit the mission.".into()));
            return;
        }
        let scenario = ctx.scenario.get_untracked();
        let scale = ctx
            .sim
            .with_value(|s| s.views[index].map_or(1.0, |v| v.scale));
        let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
        let tolerance = 10.0 * dpr / scale;
        match ctx.tool.get_untracked() {
            Tool::Select => {
                let hit = editor::hit_test(&scenario, p, tolerance);
                ctx.selected.set(hit);
                if let Some(e) = hit {
                    let grab = editor::anchor(&scenario, e).map_or(Vec2::ZERO, |a| p - a);
                    ctx.sim
                        .update_value(|s| s.drag = Some(Drag::Entity { entity: e, grab }));
                }
            }
            Tool::AddNode => ctx.apply(editor::add_node(&scenario, p, 2.0)),
            Tool::AddOther => ctx.apply(editor::add_other(&scenario, p)),
            Tool::AddZone => ctx
                .sim
                .update_value(|s| s.drag = Some(Drag::Zone { from: p, to: p })),
        }
    };
    let on_move = move |ev: web_sys::PointerEvent| {
        let Some(canvas) = node_ref.get_untracked() else {
            return;
        };
        let Some(p) = world_point(ctx, index, &canvas, &ev) else {
            return;
        };
        let drag = ctx.sim.with_value(|s| s.drag);
        match drag {
            Some(Drag::Entity { entity, grab }) => {
                // A refused move (into a zone, say) leaves the entity where it was.
                if let Ok(s) = editor::move_to(&ctx.scenario.get_untracked(), entity, p - grab) {
                    ctx.scenario.set(s);
                    ctx.reset();
                }
            }
            Some(Drag::Zone { from, .. }) => ctx
                .sim
                .update_value(|s| s.drag = Some(Drag::Zone { from, to: p })),
            None => {}
        }
    };
    let on_up = move |_ev: web_sys::PointerEvent| {
        let drag = ctx.sim.with_value(|s| s.drag);
        ctx.sim.update_value(|s| s.drag = None);
        if let Some(Drag::Zone { from, to }) = drag {
            ctx.apply(editor::add_zone(&ctx.scenario.get_untracked(), from, to));
        }
    };
    view! {
        <canvas
            class="map"
            data-testid=move || format!("map-{index}")
            style:display=move || if visible() { "block" } else { "none" }
            node_ref=node_ref
            on:pointerdown=on_down
            on:pointermove=on_move
            on:pointerup=on_up
        ></canvas>
    }
}

/// Errors and notices.
#[component]
fn Messages(ctx: Ctx) -> impl IntoView {
    view! {
        <Show when=move || ctx.error.get().is_some()>
            <div class="error" data-testid="error">
                {move || ctx.error.get()}
                <button class="dismiss" on:click=move |_| ctx.error.set(None)>"×"</button>
            </div>
        </Show>
        <Show when=move || ctx.notice.get().is_some()>
            <div class="notice">
                {move || ctx.notice.get()}
                <button class="dismiss" on:click=move |_| ctx.notice.set(None)>"×"</button>
            </div>
        </Show>
        <Show when=move || ctx.loading.get().is_some()>
            <div class="notice" data-testid="loading">{move || format!("Loading {}…", ctx.loading.get().unwrap_or_default())}</div>
        </Show>
    }
}

fn policy_options(ctx: Ctx, selected: RwSignal<String>) -> impl IntoView {
    move || {
        let mut entries: Vec<(String, String)> = Vec::new();
        for e in ctx.manifest.get().iter() {
            entries.push((e.id.clone(), e.label.clone()));
            entries.push((
                format!("{}{SHIELD_SUFFIX}", e.id),
                format!("{} + safety shield", e.label),
            ));
        }
        entries.extend(baseline_entries());
        let current = selected.get();
        entries
            .into_iter()
            .map(|(id, label)| {
                let sel = id == current;
                view! { <option value=id.clone() selected=sel>{label}</option> }
            })
            .collect::<Vec<_>>()
    }
}

/// Policy choice, play / pause / step / reset, speed.
#[component]
fn PlayerControls(ctx: Ctx) -> impl IntoView {
    let on_policy_a = move |ev| {
        let id = event_target_value(&ev);
        ctx.policy_a.set(id.clone());
        ctx.ensure_loaded(id);
    };
    let on_policy_b = move |ev| {
        let id = event_target_value(&ev);
        ctx.policy_b.set(id.clone());
        ctx.ensure_loaded(id);
    };
    let toggle_play = move |_| {
        let done = ctx
            .sim
            .with_value(|s| s.mission.as_ref().is_none_or(|m| m.all_done()));
        if done {
            ctx.reset();
        }
        ctx.playing.update(|p| *p = !*p);
    };
    let step = move |_| {
        ctx.playing.set(false);
        ctx.sim.update_value(|s| {
            if let Some(m) = s.mission.as_mut() {
                m.step(&now);
                s.pending = 0.0;
            }
        });
        ctx.tick.update(|t| *t += 1);
    };
    view! {
        <div class="section">
            <h2>"Policy"</h2>
            <label class="row">
                <select data-testid="policy-a" on:change=on_policy_a>{policy_options(ctx, ctx.policy_a)}</select>
            </label>
            <label class="row">
                <input type="checkbox" data-testid="compare" prop:checked=move || ctx.compare.get()
                    on:change=move |ev| { ctx.compare.set(event_target_checked(&ev)); ctx.reset(); } />
                " compare with "
                <select data-testid="policy-b" on:change=on_policy_b disabled=move || !ctx.compare.get()>{policy_options(ctx, ctx.policy_b)}</select>
            </label>
            <div class="row buttons">
                <button data-testid="play" on:click=toggle_play>{move || if ctx.playing.get() { "⏸ Pause" } else { "▶ Play" }}</button>
                <button data-testid="step" on:click=step>"Step"</button>
                <button data-testid="reset" on:click=move |_| ctx.reset()>"Reset"</button>
            </div>
            <label class="row">
                "Other UAVs fly "
                <select data-testid="world" on:change=move |ev| {
                    let preset = event_target_value(&ev).parse().unwrap_or_default();
                    ctx.world.set(preset);
                    ctx.reset();
                }>
                    <option value="calibrated" selected=move || ctx.world.get() == OthersPreset::Calibrated>"calibrated (ORCA at 5 Hz, margin 0.175)"</option>
                    <option value="non-cooperative" selected=move || ctx.world.get() == OthersPreset::NonCooperative>"non-cooperative (worst case)"</option>
                </select>
            </label>
            <label class="row">
                {move || format!("Speed {}×", ctx.speed.get())}
                <input type="range" min="1" max="20" step="1" prop:value=move || ctx.speed.get().to_string()
                    on:input=move |ev| ctx.speed.set(event_target_value(&ev).parse().unwrap_or(5.0)) />
            </label>
            <div class="muted" data-testid="fps">{move || format!("{:.0} frames/s, {:.1} ms of work per frame", ctx.fps.get(), ctx.frame_ms.get())}</div>
        </div>
    }
}

/// Outcome banners over the canvases.
#[component]
fn Banners(ctx: Ctx) -> impl IntoView {
    move || {
        ctx.tick.get();
        ctx.sim.with_value(|s| {
            s.mission.as_ref().map_or_else(Vec::new, |m| {
                m.runs
                    .iter()
                    .filter_map(|r| r.banner().map(|(kind, text)| (kind, format!("{}: {text}", r.choice.label()))))
                    .map(|(kind, text)| view! { <div class=format!("banner {kind}") data-testid="outcome">{text}</div> })
                    .collect::<Vec<_>>()
            })
        })
    }
}

/// Live numbers of each run.
#[component]
fn RunStatus(ctx: Ctx) -> impl IntoView {
    move || {
        ctx.tick.get();
        let scenario = ctx.scenario.get();
        ctx.sim.with_value(|s| {
            let Some(m) = s.mission.as_ref() else { return Vec::new() };
            m.runs
                .iter()
                .map(|r| {
                    let w = &r.world;
                    let rate = w.last_step().map_or(0.0, |o| o.mean_rate);
                    let sep = if r.min_separation.is_finite() { format!("{:.2}", r.min_separation) } else { "—".into() };
                    let warning = r.choice.map_warning(&scenario);
                    let nodes = w
                        .nodes()
                        .iter()
                        .enumerate()
                        .map(|(i, n)| view! { <li>{format!("node {}: {:.2} of {:.2} collected", i + 1, n.initial - n.remaining, n.initial)}</li> })
                        .collect::<Vec<_>>();
                    view! {
                        <div class="section status">
                            <h2>{r.choice.label()}</h2>
                            {warning.map(|w| view! { <div class="warning" data-testid="map-warning">{w}</div> })}
                            <table>
                                <tr><td>"time"</td><td data-testid="time">{format!("{:.0} / {:.0} s", w.time_s(), w.deadline_s())}</td></tr>
                                <tr><td>"data"</td><td>{format!("{:.2} of {:.2}", w.collected(), w.total_data())}</td></tr>
                                <tr><td>"link rate"</td><td>{format!("{rate:.3} units/s")}</td></tr>
                                <tr><td>"min separation"</td><td>{sep}</td></tr>
                                <tr><td>"decision"</td><td data-testid="decision">{format!("{:.1} µs (mean {:.1} µs)", r.last_decision_ms * 1000.0, r.mean_decision_ms * 1000.0)}</td></tr>
                            </table>
                            <details><summary>"per node"</summary><ul>{nodes}</ul></details>
                        </div>
                    }
                })
                .collect::<Vec<_>>()
        })
    }
}

fn number_input(
    value: impl Fn() -> f64 + Send + Sync + 'static,
    on: impl Fn(f64) + 'static,
) -> impl IntoView {
    view! {
        <input type="number" step="0.1" prop:value=move || format!("{:.2}", value())
            on:change=move |ev| {
                if let Ok(v) = event_target_value(&ev).parse::<f64>() {
                    on(v)
                }
            } />
    }
}

/// Tools, selection, random scenario, sliders.
#[component]
fn EditorControls(ctx: Ctx) -> impl IntoView {
    let tool_button = move |tool: Tool, label: &'static str, id: &'static str| {
        view! {
            <button data-testid=id class:active=move || ctx.tool.get() == tool on:click=move |_| ctx.tool.set(tool)>{label}</button>
        }
    };
    let random = move |_| {
        let g = GeneratorConfig {
            deadline_s: ctx.scenario.get_untracked().deadline_s,
            ..GeneratorConfig::default()
        };
        match generate(&g, &mut stream(ctx.seed.get_untracked(), 0)) {
            Ok(s) => ctx.apply(Ok(s)),
            Err(e) => ctx.error.set(Some(e.to_string())),
        }
        ctx.selected.set(None);
    };
    let set_others = move |n: usize| {
        let s = ctx.scenario.get_untracked();
        let g = GeneratorConfig {
            no_fly_zones: s.no_fly_zones.clone(),
            area: s.area,
            others: Range::new(n as u32, n as u32),
            ..GeneratorConfig::default()
        };
        match generate_others(&g, s.uav.start, n, &mut stream(ctx.seed.get_untracked(), 1)) {
            Ok(others) => ctx.apply(editor::try_edit(&s, |x| x.others = others)),
            Err(e) => ctx.error.set(Some(e.to_string())),
        }
    };
    let selection = move || {
        let sel = ctx.selected.get()?;
        let s = ctx.scenario.get();
        let body = match sel {
            Entity::Node(i) => {
                let data = s.nodes.get(i)?.data;
                view! {
                    <label class="row">"data "{number_input(move || data, move |v| ctx.apply(editor::try_edit(&ctx.scenario.get_untracked(), |x| if let Some(n) = x.nodes.get_mut(i) { n.data = v })))}</label>
                }
                .into_any()
            }
            Entity::Other(i) | Entity::OtherDestination(i) => {
                let o = s.others.get(i)?.clone();
                view! {
                    <label class="row">"radius "{number_input(move || o.radius, move |v| ctx.apply(editor::try_edit(&ctx.scenario.get_untracked(), |x| if let Some(n) = x.others.get_mut(i) { n.radius = v })))}</label>
                    <label class="row">"speed "{number_input(move || o.preferred_speed, move |v| ctx.apply(editor::try_edit(&ctx.scenario.get_untracked(), |x| if let Some(n) = x.others.get_mut(i) { n.preferred_speed = v })))}</label>
                    <div class="muted">"Drag the red × to move its first destination."</div>
                }
                .into_any()
            }
            Entity::Start | Entity::Destination => {
                let r = s.uav.radius;
                view! {
                    <label class="row">"UAV radius "{number_input(move || r, move |v| ctx.apply(editor::try_edit(&ctx.scenario.get_untracked(), |x| x.uav.radius = v)))}</label>
                }
                .into_any()
            }
            Entity::Zone(_) => {
                view! { <div class="muted">"Drag to move the zone."</div> }.into_any()
            }
        };
        Some(view! {
            <div class="selection">
                <strong>{sel.describe()}</strong>
                {body}
                <button data-testid="delete" on:click=move |_| { ctx.apply(editor::delete(&ctx.scenario.get_untracked(), sel)); ctx.selected.set(None); }>"Delete"</button>
            </div>
        })
    };
    view! {
        <div class="section">
            <h2>"Mission"</h2>
            <div class="row buttons">
                {tool_button(Tool::Select, "Select / drag", "tool-select")}
                {tool_button(Tool::AddNode, "+ Node", "tool-node")}
                {tool_button(Tool::AddOther, "+ UAV", "tool-uav")}
                {tool_button(Tool::AddZone, "+ Zone", "tool-zone")}
            </div>
            {selection}
            <div class="row">
                <label>"seed "<input type="number" class="short" prop:value=move || ctx.seed.get().to_string()
                    on:change=move |ev| ctx.seed.set(event_target_value(&ev).parse().unwrap_or(7)) /></label>
                <button data-testid="random" on:click=random>"Random scenario"</button>
            </div>
            <label class="row">
                {move || format!("SNR threshold {:.1} dB (coverage {:.1})", ctx.scenario.get().snr_threshold_db,
                    uav_core::radio::Radio::new(&Default::default(), ctx.scenario.get().altitude, ctx.scenario.get().snr_threshold_db).coverage_radius())}
                <input type="range" min="-8" max="-3" step="0.5" prop:value=move || ctx.scenario.get().snr_threshold_db.to_string()
                    on:input=move |ev| { let v: f64 = event_target_value(&ev).parse().unwrap_or(-5.0); ctx.apply(editor::try_edit(&ctx.scenario.get_untracked(), |x| x.snr_threshold_db = v)); } />
            </label>
            <label class="row">
                {move || format!("Deadline {:.0} s", ctx.scenario.get().deadline_s)}
                <input type="range" min="30" max="300" step="10" prop:value=move || ctx.scenario.get().deadline_s.to_string()
                    on:input=move |ev| { let v: f64 = event_target_value(&ev).parse().unwrap_or(100.0); ctx.apply(editor::try_edit(&ctx.scenario.get_untracked(), |x| x.deadline_s = v)); } />
            </label>
            <label class="row">
                {move || format!("Other UAVs {}", ctx.scenario.get().others.len())}
                <input type="range" min="0" max="30" step="1" prop:value=move || ctx.scenario.get().others.len().to_string()
                    on:change=move |ev| set_others(event_target_value(&ev).parse().unwrap_or(0)) />
            </label>
        </div>
    }
}

/// Import, export and share links.
#[component]
fn FileControls(ctx: Ctx) -> impl IntoView {
    let export = move |_| {
        let text = ctx.scenario.get_untracked().to_json_pretty();
        if let Err(e) = download("scenario.json", &text) {
            ctx.error.set(Some(e));
        }
    };
    let import = move |ev: web_sys::Event| {
        let Some(input) = ev
            .target()
            .and_then(|t| t.dyn_into::<web_sys::HtmlInputElement>().ok())
        else {
            return;
        };
        let Some(file) = input.files().and_then(|f| f.get(0)) else {
            return;
        };
        let name = file.name();
        leptos::task::spawn_local(async move {
            let text = wasm_bindgen_futures::JsFuture::from(file.text())
                .await
                .ok()
                .and_then(|v| v.as_string());
            match text {
                Some(t) => ctx.apply(Scenario::from_json(&t).map_err(|e| format!("{name}: {e}"))),
                None => ctx.error.set(Some(format!("{name}: cannot read the file"))),
            }
        });
        input.set_value("");
    };
    let share = move |_| {
        let fragment = crate::share::encode(&ctx.scenario.get_untracked());
        let Some(w) = web_sys::window() else { return };
        let loc = w.location();
        let link = format!(
            "{}{}#{fragment}",
            loc.origin().unwrap_or_default(),
            loc.pathname().unwrap_or_default()
        );
        if let Ok(h) = w.history() {
            let _ = h.replace_state_with_url(
                &wasm_bindgen::JsValue::NULL,
                "",
                Some(&format!("#{fragment}")),
            );
        }
        let _ = w.navigator().clipboard().write_text(&link);
        ctx.share_link.set(link);
    };
    view! {
        <div class="section">
            <h2>"Scenario file"</h2>
            <div class="row buttons">
                <button data-testid="export" on:click=export>"Export JSON"</button>
                <label class="file-button">"Import JSON"<input type="file" accept=".json,application/json" data-testid="import" on:change=import /></label>
                <button data-testid="share" on:click=share>"Share link"</button>
            </div>
            <Show when=move || !ctx.share_link.get().is_empty()>
                <input class="link" readonly prop:value=move || ctx.share_link.get() />
                <div class="muted">"Copied to the clipboard; the address bar holds it too."</div>
            </Show>
        </div>
    }
}

fn download(name: &str, text: &str) -> Result<(), String> {
    let parts = js_sys::Array::of1(&wasm_bindgen::JsValue::from_str(text));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type("application/json");
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &opts)
        .map_err(|_| "cannot create the file")?;
    let url = web_sys::Url::create_object_url_with_blob(&blob)
        .map_err(|_| "cannot create a download link")?;
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let a: web_sys::HtmlAnchorElement = doc
        .create_element("a")
        .map_err(|_| "cannot create a link")?
        .dyn_into()
        .map_err(|_| "not a link")?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    let _ = web_sys::Url::revoke_object_url(&url);
    Ok(())
}

/// "Run 100 random missions".
#[component]
fn BatchControls(ctx: Ctx) -> impl IntoView {
    let start = move |_| {
        let Some(choice) = ctx.choice(&ctx.policy_a.get_untracked()) else {
            ctx.error.set(Some("the policy is still loading".into()));
            return;
        };
        let deadline = ctx.scenario.get_untracked().deadline_s;
        let g = GeneratorConfig {
            deadline_s: deadline,
            ..GeneratorConfig::default()
        };
        ctx.batch_result.set(None);
        ctx.sim.update_value(|s| {
            s.batch = Some(Batch::new(
                choice,
                ctx.world.get_untracked().config(),
                g,
                ctx.seed.get_untracked(),
                100,
            ))
        });
    };
    let pct = |x: f64| format!("{:.1} %", 100.0 * x);
    view! {
        <div class="section">
            <h2>"Batch"</h2>
            <button data-testid="batch" on:click=start disabled=move || ctx.batch_progress.get().is_some()>"Run 100 random missions"</button>
            {move || ctx.batch_progress.get().map(|(done, total)| view! {
                <progress max=total.to_string() value=done.to_string()></progress>
                <span class="muted">{format!(" {done} / {total}")}</span>
            })}
            {move || ctx.batch_result.get().map(|(label, s)| view! {
                <table class="results" data-testid="batch-result">
                    <tr><td colspan="2"><strong>{format!("{label}, {} missions (seed {})", s.episodes, ctx.seed.get())}</strong></td></tr>
                    <tr><td>"SR"</td><td>{pct(s.sr)}</td></tr>
                    <tr><td>"DR"</td><td>{if s.dr.is_nan() { "—".to_string() } else { pct(s.dr) }}</td></tr>
                    <tr><td>"CR"</td><td>{pct(s.cr)}</td></tr>
                    <tr><td>"zone entries"</td><td>{pct(s.zone_rate)}</td></tr>
                    <tr><td>"mission time"</td><td>{if s.mission_time_s.is_nan() { "—".to_string() } else { format!("{:.1} s", s.mission_time_s) }}</td></tr>
                </table>
            })}
        </div>
    }
}
