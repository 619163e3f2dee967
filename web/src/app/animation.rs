//! The animation loop: steps the runs at the chosen speed, runs batch slices, draws the canvases.

use std::cell::RefCell;
use std::rc::Rc;

use leptos::html;
use leptos::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::Closure;

use crate::render::{self, Overlay};
use crate::view::View;

use super::*;

/// The animation loop: steps the runs at the chosen speed, runs batch slices, draws.
pub(super) fn start_animation(ctx: Ctx, canvases: [NodeRef<html::Canvas>; 2]) {
    /// The frame callback, which re-registers itself every frame.
    type FrameCallback = Rc<RefCell<Option<Closure<dyn FnMut(f64)>>>>;
    let callback: FrameCallback = Rc::new(RefCell::new(None));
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

pub(super) fn frame(ctx: Ctx, canvases: &[NodeRef<html::Canvas>; 2], t: f64) {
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
                m.step();
                refresh = true;
            }
            if m.all_done() {
                // Once the episode is over, time the decisions on its states (once a run).
                m.measure_decisions(&now);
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

pub(super) fn draw_canvas(ctx: Ctx, node: &NodeRef<html::Canvas>, index: usize) {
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
    let explain = ctx.explain.get_untracked();
    ctx.sim.update_value(|s| {
        let Some(m) = s.mission.as_mut() else { return };
        let Some(run) = m.runs.get_mut(index) else {
            return;
        };
        run.refresh_explanation(explain);
        let run = &*run;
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
            explanation: run.explanation(),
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
