//! The Train panel: pick a recipe and a seed, press Train, and watch a network learn in a Web
//! Worker (`train/worker.js`, its own wasm, fetched only when training starts): the live
//! standing, the learning curve a round (or a validation) at a time, "Fly it now" (the network
//! of the last round or validation, on the mission on the canvas), "Export" (its policy file)
//! and "Import policy" (a policy file flown the same way).

use std::sync::Arc;

use leptos::prelude::*;
use uav_core::policy::PolicyChoice;
use uav_core::qnet::PolicyFile;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::Closure;

use crate::policies::Entry;
use crate::training::{
    FromWorker, RECIPES, SETTINGS, ToWorker, TrainState as State, controls_html,
};

use super::Ctx;
use super::files::{download, read_chosen_file};

/// The menu id of the network trained in this tab.
const TRAINED_ID: &str = "trained-here";

/// The panel's handles (all `Copy`).
#[derive(Clone, Copy)]
struct Train {
    open: RwSignal<bool>,
    recipe: RwSignal<String>,
    /// The paper's setting (`s1`, `s2`, `s3`).
    setting: RwSignal<String>,
    seed: RwSignal<u32>,
    state: RwSignal<State>,
    /// The run's figures as the worker rendered them: the status table and the curve (HTML).
    status: RwSignal<String>,
    curve: RwSignal<String>,
    error: RwSignal<Option<String>>,
    /// The run's student name (`browser-RECIPE-seedS`), for the exported file.
    name: RwSignal<String>,
    /// The network of the last finished round or validation (what it is, e.g. `round 3`,
    /// and its policy file's JSON).
    latest: RwSignal<Option<(String, Arc<str>)>>,
    worker: StoredValue<Option<web_sys::Worker>, LocalStorage>,
}

impl Train {
    fn send(&self, msg: &ToWorker) {
        let text = serde_json::to_string(msg).unwrap_or_default();
        self.worker.with_value(|w| {
            if let Some(w) = w {
                let _ = w.post_message(&wasm_bindgen::JsValue::from_str(&text));
            }
        });
    }

    /// The worker, started on first use.
    fn worker(&self) -> Result<(), String> {
        if self.worker.with_value(Option::is_some) {
            return Ok(());
        }
        let opts = web_sys::WorkerOptions::new();
        opts.set_type(web_sys::WorkerType::Module);
        let worker = web_sys::Worker::new_with_options("train/worker.js", &opts)
            .map_err(|_| "cannot start the training worker (train/worker.js)".to_string())?;
        let t = *self;
        let on_message =
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |ev: web_sys::MessageEvent| {
                match ev.data().as_string() {
                    Some(text) => t.on_message(FromWorker::parse(&text)),
                    None => t.on_message(Err(
                        "the training worker sent a message that is not text".into(),
                    )),
                }
            });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        // The worker lives as long as the page: its handler too.
        on_message.forget();
        let on_error = Closure::<dyn FnMut(web_sys::Event)>::new(move |_| {
            t.on_message(Err(
                "the training worker failed to load (train/worker.js and its wasm)".into(),
            ))
        });
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        on_error.forget();
        self.worker.set_value(Some(worker));
        Ok(())
    }

    fn on_message(&self, msg: Result<FromWorker, String>) {
        match msg {
            Ok(FromWorker::Started { status, curve }) => {
                self.status.set(status);
                self.curve.set(curve);
                self.state.set(State::Running);
            }
            // The buttons set the state (a message sent before a pause arrives after it).
            Ok(FromWorker::Progress { status, curve }) => {
                self.status.set(status);
                self.curve.set(curve);
            }
            Ok(FromWorker::Round { label, policy, .. }) => {
                if let Some(p) = policy {
                    self.latest.set(Some((label, Arc::from(p))));
                }
            }
            Ok(FromWorker::Done) => self.state.set(State::Done),
            Ok(FromWorker::Stopped) => self.state.set(State::Idle),
            Ok(FromWorker::Error { message }) | Err(message) => {
                self.error.set(Some(message));
                self.state.set(State::Idle);
            }
        }
    }

    fn start(&self) {
        self.error.set(None);
        if let Err(e) = self.worker() {
            self.error.set(Some(e));
            return;
        }
        self.state.set(State::Loading);
        self.status.set(String::new());
        self.curve.set(String::new());
        self.latest.set(None);
        self.name.set(format!(
            "browser-{}-{}-seed{}",
            self.recipe.get_untracked(),
            self.setting.get_untracked(),
            self.seed.get_untracked()
        ));
        self.send(&ToWorker::Start {
            recipe: self.recipe.get_untracked(),
            seed: self.seed.get_untracked(),
            setting: self.setting.get_untracked(),
        });
    }
}

/// A policy file's text on the canvas: listed under "Trained in this tab" as `label` and
/// chosen as policy A; the error names what is wrong with the file.
fn fly_file(ctx: Ctx, label: String, json: &str, notice: String) -> Result<(), String> {
    let file = PolicyFile::from_json(json).map_err(|e| e.to_string())?;
    let choice =
        PolicyChoice::learned(TRAINED_ID.to_string(), Arc::new(file)).map_err(|e| e.to_string())?;
    ctx.loaded.update(|l| {
        l.insert(TRAINED_ID.to_string(), choice);
    });
    ctx.manifest.update(|m| {
        m.retain(|e| e.id != TRAINED_ID);
        m.push(Entry {
            id: TRAINED_ID.to_string(),
            label,
            group: "Trained in this tab".to_string(),
            description: "A network trained in the Train panel or imported there (it flies without the shield unless the box is ticked).".to_string(),
            file: String::new(),
        });
    });
    ctx.policy_a.set(TRAINED_ID.to_string());
    ctx.reset();
    ctx.notice.set(Some(notice));
    Ok(())
}

/// The latest student on the canvas ("Fly it now").
fn fly_now(ctx: Ctx, t: Train) {
    let Some((label, json)) = t.latest.get_untracked() else {
        return;
    };
    let notice =
        format!("The network after {label} flies the mission on the map. Press ▶ Play (or Space).");
    if let Err(e) = fly_file(ctx, format!("Trained here ({label})"), &json, notice) {
        t.error.set(Some(format!("the trained network: {e}")));
    }
}

/// A policy file chosen in the panel's "Import policy" on the canvas.
fn import(ctx: Ctx, t: Train, ev: &web_sys::Event) {
    read_chosen_file(ev, move |name, text| {
        let result = match text {
            Some(json) => fly_file(
                ctx,
                format!("Imported: {name}"),
                &json,
                format!("{name} flies the mission on the map. Press ▶ Play (or Space)."),
            ),
            None => Err("cannot read the file".to_string()),
        };
        match result {
            Ok(()) => t.error.set(None),
            Err(e) => t.error.set(Some(format!("{name}: {e}"))),
        }
    });
}

impl Train {
    fn toggle_pause(&self) {
        if self.state.get_untracked() == State::Paused {
            self.send(&ToWorker::Resume);
            self.state.set(State::Running);
        } else {
            self.send(&ToWorker::Pause);
            self.state.set(State::Paused);
        }
    }

    fn export(&self) {
        if let Some((_, json)) = self.latest.get_untracked() {
            let name = self.name.get_untracked();
            if let Err(e) = download(&format!("{name}.json"), &json) {
                self.error.set(Some(e));
            }
        }
    }
}

/// The `data-testid` of the element an event came from (or its nearest marked ancestor).
fn target_id(ev: &web_sys::Event) -> Option<String> {
    ev.target()
        .and_then(|t| t.dyn_into::<web_sys::Element>().ok())
        .and_then(|e| e.closest("[data-testid]").ok().flatten())
        .and_then(|e| e.get_attribute("data-testid"))
}

/// The Train section. Its markup is HTML text from `crate::training` (tested natively), its
/// events handled where they bubble up: a panel of Leptos elements would add a tenth to the
/// app's wasm.
#[component]
pub(super) fn TrainControls(ctx: Ctx) -> impl IntoView {
    let t = Train {
        open: RwSignal::new(false),
        recipe: RwSignal::new(RECIPES[0].id.to_string()),
        setting: RwSignal::new(SETTINGS[0].0.to_string()),
        seed: RwSignal::new(1),
        state: RwSignal::new(State::Idle),
        status: RwSignal::new(String::new()),
        curve: RwSignal::new(String::new()),
        error: RwSignal::new(None),
        name: RwSignal::new(String::new()),
        latest: RwSignal::new(None),
        worker: StoredValue::new_local(None),
    };
    let controls = move || {
        controls_html(
            t.open.get(),
            t.state.get(),
            &t.recipe.get(),
            &t.setting.get(),
            t.seed.get(),
            t.latest.with(Option::is_some),
            t.error.get().as_deref(),
        )
    };
    let status = move || {
        if t.open.get() {
            t.status.get()
        } else {
            String::new()
        }
    };
    let curve = move || {
        if t.open.get() {
            t.curve.get()
        } else {
            String::new()
        }
    };
    let on_click = move |ev: web_sys::MouseEvent| match target_id(&ev).as_deref() {
        Some("train-open") => t.open.set(true),
        Some("train-start") => t.start(),
        Some("train-pause") => t.toggle_pause(),
        Some("train-stop") => t.send(&ToWorker::Stop),
        Some("train-fly") => fly_now(ctx, t),
        Some("train-export") => t.export(),
        _ => {}
    };
    let on_change = move |ev: web_sys::Event| match target_id(&ev).as_deref() {
        Some("train-recipe") => t.recipe.set(event_target_value(&ev)),
        Some("train-setting") => t.setting.set(event_target_value(&ev)),
        Some("train-import") => import(ctx, t, &ev),
        Some("train-seed") => {
            if let Ok(s) = event_target_value(&ev).trim().parse::<u32>() {
                t.seed.set(s);
            }
        }
        _ => {}
    };
    view! {
        <div class="section" data-testid="train" on:click=on_click on:change=on_change>
            <h2>"Train"</h2>
            <div inner_html=controls></div>
            <div inner_html=status></div>
            <div inner_html=curve></div>
        </div>
    }
}
