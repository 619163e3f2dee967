//! The mission editor's controls: tools, the selection's fields, the random scenario and the sliders.

use leptos::prelude::*;
use uav_core::config::{GeneratorConfig, Range};
use uav_core::rng::stream;
use uav_core::scenario::{generate, generate_others};

use crate::editor::{self, Entity};

use super::*;

pub(super) fn number_input(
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
pub(super) fn EditorControls(ctx: Ctx) -> impl IntoView {
    let tool_button = move |tool: Tool, label: &'static str, id: &'static str| {
        view! {
            <button data-testid=id class:active=move || ctx.tool.get() == tool on:click=move |_| ctx.tool.set(tool)>{label}</button>
        }
    };
    // A random mission of the seed for a team of `k` (the paper's for one UAV; a team shares
    // 5K to 10K nodes, the paper's load per member).
    let random_team = move |k: u32| {
        let g = GeneratorConfig {
            deadline_s: ctx.scenario.get_untracked().deadline_s,
            team: Range::new(k, k),
            nodes: if k > 1 {
                Range::new(5 * k, 10 * k)
            } else {
                GeneratorConfig::default().nodes
            },
            ..GeneratorConfig::default()
        };
        match generate(&g, &mut stream(ctx.seed.get_untracked(), 0)) {
            Ok(s) => ctx.apply(Ok(s)),
            Err(e) => ctx.error.set(Some(e.to_string())),
        }
        ctx.selected.set(None);
    };
    let random = move |_| random_team(ctx.scenario.get_untracked().team_size() as u32);
    let set_others = move |n: usize| {
        let s = ctx.scenario.get_untracked();
        let g = GeneratorConfig {
            no_fly_zones: s.no_fly_zones.clone(),
            area: s.area,
            others: Range::new(n as u32, n as u32),
            ..GeneratorConfig::default()
        };
        let starts: Vec<_> = s.members().map(|u| u.start).collect();
        match generate_others(&g, &starts, n, &mut stream(ctx.seed.get_untracked(), 1)) {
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
            Entity::Mate(i) | Entity::MateDestination(i) => {
                let r = s.mates.get(i)?.radius;
                view! {
                    <label class="row">"radius "{number_input(move || r, move |v| ctx.apply(editor::try_edit(&ctx.scenario.get_untracked(), |x| if let Some(m) = x.mates.get_mut(i) { m.radius = v })))}</label>
                    <div class="muted">"Drag its × to move where it lands."</div>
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
                {tool_button(Tool::AddHarvester, "+ Harvester", "tool-harvester")}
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
                {move || format!("Harvesters {} (a random mission)", ctx.scenario.get().team_size())}
                <input type="range" min="1" max="8" step="1" data-testid="harvesters-range" prop:value=move || ctx.scenario.get().team_size().to_string()
                    on:change=move |ev| random_team(event_target_value(&ev).parse().unwrap_or(1)) />
            </label>
            <label class="row">
                {move || format!("Other UAVs {}", ctx.scenario.get().others.len())}
                <input type="range" min="0" max="30" step="1" prop:value=move || ctx.scenario.get().others.len().to_string()
                    on:change=move |ev| set_others(event_target_value(&ev).parse().unwrap_or(0)) />
            </label>
        </div>
    }
}
