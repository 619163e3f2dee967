//! A map canvas and its pointer handling (select, drag, add nodes, UAVs and zones).

use leptos::html;
use leptos::prelude::*;
use uav_core::geometry::Vec2;

use crate::editor::{self};

use super::*;

pub(super) fn world_point(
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
pub(super) fn MapCanvas(ctx: Ctx, node_ref: NodeRef<html::Canvas>, index: usize) -> impl IntoView {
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
            Tool::AddHarvester => ctx.apply(editor::add_harvester(&scenario, p)),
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
            let scenario = ctx.scenario.get_untracked();
            ctx.apply(editor::add_zone(&scenario, from, to));
            if ctx.error.get_untracked().is_some() {
                ctx.fix.set(editor::zone_fix(&scenario, from, to));
            }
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
