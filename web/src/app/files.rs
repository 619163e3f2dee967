//! Import, export and share links of the scenario file, and the batch of random missions.

use leptos::prelude::*;
use uav_core::config::GeneratorConfig;
use uav_core::scenario::Scenario;
use wasm_bindgen::JsCast;

use crate::batch::Batch;

use super::*;

/// Import, export and share links.
#[component]
pub(super) fn FileControls(ctx: Ctx) -> impl IntoView {
    let export = move |_| {
        let text = ctx.scenario.get_untracked().to_json_pretty();
        if let Err(e) = download("scenario.json", &text) {
            ctx.error.set(Some(e));
        }
    };
    let import = move |ev: web_sys::Event| {
        read_chosen_file(&ev, move |name, text| match text {
            Some(t) => {
                ctx.apply(Scenario::from_json(&t).map_err(|e| crate::plain::plain_error(&name, &e)))
            }
            None => ctx.error.set(Some(format!("{name}: cannot read the file"))),
        });
    };
    // The paper's illustrated missions (static/scenarios/).
    let presets = RwSignal::new(Vec::<crate::presets::Preset>::new());
    leptos::task::spawn_local(async move {
        match crate::presets::fetch_index().await {
            Ok(index) => presets.set(index.scenarios),
            Err(e) => ctx.notice.set(Some(format!("No paper's figures: {e}"))),
        }
    });
    let load_preset = move |ev: web_sys::Event| {
        let id = event_target_value(&ev);
        let Some(p) = presets.with_untracked(|l| l.iter().find(|p| p.id == id).cloned()) else {
            return;
        };
        leptos::task::spawn_local(async move {
            match crate::presets::fetch_preset(&p).await {
                Ok(s) => {
                    let what = if s.team_size() > 1 {
                        format!(
                            "{} harvesters share the nodes; each flies its own copy of the policy, and the panel has a row for each",
                            s.team_size()
                        )
                    } else {
                        "the mission of the paper's figure, as the tables fly it".to_string()
                    };
                    ctx.apply(Ok(s));
                    ctx.notice.set(Some(format!(
                        "{}: {what}. Press ▶ Play (or Space).",
                        p.label
                    )));
                }
                Err(e) => ctx.error.set(Some(e)),
            }
        });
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
            <label class="row">
                <select data-testid="paper-figures" on:change=load_preset>
                    <option value="" selected=true disabled=true>"Paper's figures and teams…"</option>
                    {move || presets.get().into_iter().map(|p| view! { <option value=p.id.clone()>{p.label.clone()}</option> }).collect_view()}
                </select>
            </label>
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

pub(super) fn download(name: &str, text: &str) -> Result<(), String> {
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

/// "Run 100 random missions" (of the map's team size).
#[component]
pub(super) fn BatchControls(ctx: Ctx) -> impl IntoView {
    let start = move |_| {
        let Some(choice) = ctx.choice(&ctx.policy_a.get_untracked()) else {
            ctx.error.set(Some("the policy is still loading".into()));
            return;
        };
        // Random missions with the deadline and the team size of the mission on the map.
        let current = ctx.scenario.get_untracked();
        let k = current.team_size() as u32;
        let g = GeneratorConfig {
            deadline_s: current.deadline_s,
            team: uav_core::config::Range::new(k, k),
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
                    <tr><td colspan="2"><strong>{format!("{label}, {} missions (seed {}{})", s.episodes, ctx.seed.get(), { let k = ctx.scenario.get().team_size(); if k > 1 { format!(", teams of {k}") } else { String::new() } })}</strong></td></tr>
                    <tr><td>"SR"</td><td>{pct(s.sr)}</td></tr>
                    <tr><td>"DR"</td><td>{if s.dr.is_nan() { "—".to_string() } else { pct(s.dr) }}</td></tr>
                    <tr><td>"CR"</td><td>{pct(s.cr)}</td></tr>
                    <tr><td>"zone entries"</td><td>{pct(s.zone_rate)}</td></tr>
                    <tr><td>"mission time"</td><td>{if s.mission_time_s.is_nan() { "—".to_string() } else { format!("{:.1} s", s.mission_time_s) }}</td></tr>
                    <tr><td>"lower bound"</td><td>{if s.lower_bound_s.is_finite() { format!("{:.1} s", s.lower_bound_s) } else { "—".to_string() }}</td></tr>
                    <tr><td>"time / bound"</td><td data-testid="batch-ratio">{if s.bound_ratio.is_nan() { "—".to_string() } else { format!("{:.2}x", s.bound_ratio) }}</td></tr>
                </table>
            })}
        </div>
    }
}

/// The file chosen in the file input an event came from, read as text: `done` gets its name
/// and its text (none if it cannot be read). The input is cleared, so choosing the same file
/// again reads it again.
pub(super) fn read_chosen_file(
    ev: &web_sys::Event,
    done: impl FnOnce(String, Option<String>) + 'static,
) {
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
    input.set_value("");
    leptos::task::spawn_local(async move {
        let text = wasm_bindgen_futures::JsFuture::from(file.text())
            .await
            .ok()
            .and_then(|v| v.as_string());
        done(name, text);
    });
}
