//! Drawing a run on a 2-D canvas, in the colours of the paper's figures: departure (blue) and
//! landing (green) areas, no-fly zones (grey), IoT nodes (green triangles, with their data bar
//! and dashed coverage circle), the typical UAV (navy, trail with a dot per step, sensing
//! circle) and its harvesting team mates (each in its own colour), other UAVs (red, with
//! trails), the destination crosses, and a line to the node each member is served by.

use std::f64::consts::TAU;

use uav_core::config::GeneratorConfig;
use uav_core::geometry::{Vec2, Zone};
use uav_core::policy::Explanation;
use uav_core::scenario::Scenario;
use wasm_bindgen::JsValue;
use web_sys::CanvasRenderingContext2d;

use crate::editor::Entity;
use crate::mission::Run;
use crate::view::View;

const NAVY: &str = "#1f2a6b";

/// Each harvesting member's colour (member 0, the typical UAV, navy as in the paper's
/// figures), with its translucent tone for the sensing circle.
pub const MEMBER_COLOURS: [(&str, &str); 8] = [
    (NAVY, "rgba(31, 42, 107, 0.25)"),
    ("#7d3c98", "rgba(125, 60, 152, 0.25)"),
    ("#117a65", "rgba(17, 122, 101, 0.25)"),
    ("#b9770e", "rgba(185, 119, 14, 0.25)"),
    ("#2e86c1", "rgba(46, 134, 193, 0.25)"),
    ("#884ea0", "rgba(136, 78, 160, 0.25)"),
    ("#6e2c00", "rgba(110, 44, 0, 0.25)"),
    ("#1b4f72", "rgba(27, 79, 114, 0.25)"),
];
const RED: &str = "#c0392b";
const GREEN: &str = "#1e8449";
const ZONE: &str = "#9a9a9a";

/// What a frame shows besides the run.
pub struct Overlay<'a> {
    /// Selected entity (highlighted).
    pub selected: Option<Entity>,
    /// A zone being drawn: its two corners.
    pub drawing_zone: Option<(Vec2, Vec2)>,
    /// Interpolation between the previous and the current step, in [0, 1].
    pub alpha: f64,
    /// Device pixel ratio (line widths and text scale with it).
    pub dpr: f64,
    /// A title drawn in the top-left corner.
    pub title: &'a str,
    /// The next decision explained ("why this move"), drawn around the member it is for.
    pub explanation: Option<(usize, &'a Explanation)>,
}

fn lerp(a: Vec2, b: Vec2, t: f64) -> Vec2 {
    a + (b - a) * t
}

fn circle(ctx: &CanvasRenderingContext2d, c: Vec2, r: f64) {
    ctx.begin_path();
    let _ = ctx.arc(c.x, c.y, r.max(0.5), 0.0, TAU);
}

/// Starts a path through `points` (map coordinates), not yet stroked or closed.
fn polyline(ctx: &CanvasRenderingContext2d, view: &View, points: &[Vec2]) {
    ctx.begin_path();
    for (i, v) in points.iter().enumerate() {
        let p = view.to_canvas(*v);
        if i == 0 {
            ctx.move_to(p.x, p.y);
        } else {
            ctx.line_to(p.x, p.y);
        }
    }
}

/// Starts a path of an × of half-size `k` centred on the canvas point `c`, not yet stroked.
fn cross(ctx: &CanvasRenderingContext2d, c: Vec2, k: f64) {
    ctx.begin_path();
    ctx.move_to(c.x - k, c.y - k);
    ctx.line_to(c.x + k, c.y + k);
    ctx.move_to(c.x + k, c.y - k);
    ctx.line_to(c.x - k, c.y + k);
}

fn zone_path(ctx: &CanvasRenderingContext2d, view: &View, z: &Zone) {
    polyline(ctx, view, &z.vertices());
    ctx.close_path();
}

/// One frame's drawing context: the canvas, the map-to-canvas view and the device pixel ratio.
struct Painter<'a> {
    ctx: &'a CanvasRenderingContext2d,
    view: &'a View,
    /// Device pixel ratio (line widths and text scale with it).
    d: f64,
}

impl Painter<'_> {
    fn dashed(&self, on: f64) {
        let _ = self.ctx.set_line_dash(&JsValue::from(js_sys::Array::of2(
            &(on * self.d).into(),
            &(on * self.d).into(),
        )));
    }

    fn solid(&self) {
        let _ = self.ctx.set_line_dash(&JsValue::from(js_sys::Array::new()));
    }

    /// Writes `text` at the canvas point `p` (centred on it when `centred`), in 10 px type.
    fn label(&self, text: &str, p: Vec2, colour: &str, centred: bool) {
        let ctx = self.ctx;
        ctx.save();
        ctx.set_font(&format!("{}px sans-serif", (10.0 * self.d).round()));
        ctx.set_fill_style_str(colour);
        if centred {
            ctx.set_text_align("center");
            ctx.set_text_baseline("middle");
        }
        let _ = ctx.fill_text(text, p.x, p.y);
        ctx.restore();
    }

    /// Strokes the orange ring that marks the selection around the canvas point `c`.
    fn highlight(&self, c: Vec2, r: f64, width: f64) {
        self.ctx.set_stroke_style_str("#f39c12");
        self.ctx.set_line_width(width * self.d);
        circle(self.ctx, c, r);
        self.ctx.stroke();
    }

    /// The canvas rectangle of the mission area: (bottom-left, top-right) in canvas points.
    fn area(&self, scenario: &Scenario) -> (Vec2, Vec2) {
        (
            self.view.to_canvas(scenario.area.min),
            self.view.to_canvas(scenario.area.max),
        )
    }

    /// White page, the area with a grid every 10 units and its border.
    fn background(&self, width: f64, height: f64, scenario: &Scenario) {
        let (ctx, view, d) = (self.ctx, self.view, self.d);
        ctx.set_fill_style_str("#ffffff");
        ctx.fill_rect(0.0, 0.0, width, height);
        let (lo, hi) = self.area(scenario);
        ctx.set_fill_style_str("#fbfbf8");
        ctx.fill_rect(lo.x, hi.y, hi.x - lo.x, lo.y - hi.y);
        ctx.set_stroke_style_str("#ececec");
        ctx.set_line_width(1.0 * d);
        let size = scenario.area.size();
        for k in 0..=((size.x / 10.0) as i32) {
            let x = view
                .to_canvas(Vec2::new(scenario.area.min.x + 10.0 * k as f64, 0.0))
                .x;
            ctx.begin_path();
            ctx.move_to(x, hi.y);
            ctx.line_to(x, lo.y);
            ctx.stroke();
        }
        for k in 0..=((size.y / 10.0) as i32) {
            let y = view
                .to_canvas(Vec2::new(0.0, scenario.area.min.y + 10.0 * k as f64))
                .y;
            ctx.begin_path();
            ctx.move_to(lo.x, y);
            ctx.line_to(hi.x, y);
            ctx.stroke();
        }
        ctx.set_stroke_style_str("#555555");
        ctx.stroke_rect(lo.x, hi.y, hi.x - lo.x, lo.y - hi.y);
    }

    /// The departure (blue) and landing (green) areas.
    fn departure_and_landing(&self) {
        let g = GeneratorConfig::default();
        for (r, colour) in [
            (g.departure, "rgba(52, 120, 246, 0.22)"),
            (g.landing, "rgba(46, 160, 67, 0.22)"),
        ] {
            let (a, b) = (self.view.to_canvas(r.min), self.view.to_canvas(r.max));
            self.ctx.set_fill_style_str(colour);
            self.ctx.fill_rect(a.x, b.y, b.x - a.x, a.y - b.y);
        }
    }

    /// The no-fly zones, the selected one outlined, and a zone being drawn.
    fn zones(&self, scenario: &Scenario, o: &Overlay) {
        let (ctx, view, d) = (self.ctx, self.view, self.d);
        for (i, z) in scenario.no_fly_zones.iter().enumerate() {
            zone_path(ctx, view, z);
            ctx.set_fill_style_str(ZONE);
            ctx.fill();
            // The zone's number, as messages name it ("no-fly zone 2").
            let b = z.bounds();
            let c = view.to_canvas((b.min + b.max) / 2.0);
            self.label(&format!("zone {}", i + 1), c, "#ffffff", true);
            if o.selected == Some(Entity::Zone(i)) {
                ctx.set_stroke_style_str("#f39c12");
                ctx.set_line_width(3.0 * d);
                ctx.stroke();
            }
        }
        if let Some((a, b)) = o.drawing_zone {
            let (a, b) = (view.to_canvas(a), view.to_canvas(b));
            ctx.set_fill_style_str("rgba(154, 154, 154, 0.5)");
            ctx.fill_rect(
                a.x.min(b.x),
                a.y.min(b.y),
                (a.x - b.x).abs(),
                (a.y - b.y).abs(),
            );
        }
    }

    /// The IoT nodes: dashed coverage circles (clipped to the area), triangles, data bars.
    fn nodes(&self, scenario: &Scenario, run: &Run, o: &Overlay) {
        let (ctx, view, d) = (self.ctx, self.view, self.d);
        let w = &run.world;
        let (lo, hi) = self.area(scenario);
        let coverage = view.px(w.radio().coverage_radius());
        // Coverage circles reach far beyond small areas: keep them inside the map.
        ctx.save();
        ctx.begin_path();
        ctx.rect(lo.x, hi.y, hi.x - lo.x, lo.y - hi.y);
        ctx.clip();
        ctx.set_font(&format!("{}px sans-serif", (11.0 * d).round()));
        for n in w.nodes() {
            let c = view.to_canvas(n.position);
            self.dashed(5.0);
            ctx.set_stroke_style_str(if n.is_active() {
                "rgba(30, 132, 73, 0.55)"
            } else {
                "rgba(30, 132, 73, 0.15)"
            });
            ctx.set_line_width(1.0 * d);
            circle(ctx, c, coverage);
            ctx.stroke();
            self.solid();
        }
        ctx.restore();
        for (i, n) in w.nodes().iter().enumerate() {
            let c = view.to_canvas(n.position);
            let s = 7.0 * d;
            ctx.begin_path();
            ctx.move_to(c.x, c.y - s);
            ctx.line_to(c.x - s * 0.87, c.y + s * 0.5);
            ctx.line_to(c.x + s * 0.87, c.y + s * 0.5);
            ctx.close_path();
            ctx.set_fill_style_str(if n.is_active() { GREEN } else { "#a9cfb6" });
            ctx.fill();
            self.label(
                &(i + 1).to_string(),
                Vec2::new(c.x - 12.0 * d, c.y + 4.0 * d),
                "#1e8449",
                false,
            );
            // Remaining data as a bar.
            let frac = if n.initial > 0.0 {
                n.remaining / n.initial
            } else {
                0.0
            };
            let (bw, bh) = (18.0 * d, 4.0 * d);
            ctx.set_fill_style_str("#dfe6e0");
            ctx.fill_rect(c.x + 9.0 * d, c.y - 2.0 * d, bw, bh);
            ctx.set_fill_style_str(GREEN);
            ctx.fill_rect(c.x + 9.0 * d, c.y - 2.0 * d, bw * frac, bh);
            ctx.set_fill_style_str("#333333");
            let _ = ctx.fill_text(&format!("{:.1}", n.remaining), c.x + 9.0 * d, c.y - 5.0 * d);
            if o.selected == Some(Entity::Node(i)) {
                self.highlight(c, 11.0 * d, 2.0);
            }
        }
    }

    /// Each member's destination cross, in its colour, the selected one ringed.
    fn destinations(&self, run: &Run, o: &Overlay) {
        for (m, member) in run.world.team().iter().enumerate() {
            let dest = self.view.to_canvas(member.uav.destination);
            self.ctx
                .set_stroke_style_str(MEMBER_COLOURS[m % MEMBER_COLOURS.len()].0);
            self.ctx.set_line_width(2.5 * self.d);
            cross(self.ctx, dest, 7.0 * self.d);
            self.ctx.stroke();
            let selected = match o.selected {
                Some(Entity::Destination) => m == 0,
                Some(Entity::MateDestination(i)) => m == i + 1,
                _ => false,
            };
            if selected {
                self.highlight(dest, 10.0 * self.d, 2.0);
            }
        }
    }

    /// The other UAVs: trails, discs and (before the start) their first destinations.
    fn others(&self, run: &Run, o: &Overlay) {
        let (ctx, view, d) = (self.ctx, self.view, self.d);
        let w = &run.world;
        for (i, (o_uav, trail)) in w.others().iter().zip(&run.other_trails).enumerate() {
            ctx.set_stroke_style_str("rgba(192, 57, 43, 0.35)");
            ctx.set_line_width(1.2 * d);
            polyline(ctx, view, trail);
            ctx.stroke();
            let prev = run.prev_others.get(i).copied().unwrap_or(o_uav.position);
            let c = view.to_canvas(lerp(prev, o_uav.position, o.alpha));
            circle(ctx, c, view.px(o_uav.radius).max(3.0 * d));
            ctx.set_fill_style_str(RED);
            ctx.fill();
            let r = view.px(o_uav.radius).max(3.0 * d);
            self.label(
                &(i + 1).to_string(),
                Vec2::new(c.x + r + 2.0 * d, c.y - r),
                RED,
                false,
            );
            if w.steps() == 0 {
                let t = view.to_canvas(o_uav.destination);
                ctx.set_stroke_style_str("rgba(192, 57, 43, 0.5)");
                ctx.set_line_width(1.0 * d);
                cross(ctx, t, 4.0 * d);
                ctx.stroke();
            }
            if matches!(o.selected, Some(Entity::Other(j)) | Some(Entity::OtherDestination(j)) if j == i)
            {
                self.highlight(c, view.px(o_uav.radius).max(3.0 * d) + 4.0 * d, 2.0);
            }
        }
    }

    /// Each harvesting member in its colour: trail with a dot per step, sensing circle, link
    /// line, disc, heading (a landed member: its trail and a ring where it landed); with a
    /// team, its number beside it.
    fn members(&self, scenario: &Scenario, run: &Run, o: &Overlay) {
        let (ctx, view, d) = (self.ctx, self.view, self.d);
        let w = &run.world;
        let team = w.team().len() > 1;
        for (m, (member, track)) in w.team().iter().zip(&run.tracks).enumerate() {
            let (colour, tone) = MEMBER_COLOURS[m % MEMBER_COLOURS.len()];
            let uav = &member.uav;
            ctx.set_stroke_style_str(colour);
            ctx.set_line_width(1.8 * d);
            polyline(ctx, view, &track.trail);
            ctx.stroke();
            ctx.set_fill_style_str(colour);
            for p in &track.trail {
                let c = view.to_canvas(*p);
                circle(ctx, c, 2.0 * d);
                ctx.fill();
            }
            let pos = lerp(track.prev, uav.position, o.alpha);
            let c = view.to_canvas(pos);
            let r = view.px(uav.radius).max(4.0 * d);
            let landed_before = member.status.arrived && track.prev == uav.position;
            if landed_before {
                ctx.set_stroke_style_str(colour);
                ctx.set_line_width(2.0 * d);
                circle(ctx, c, r);
                ctx.stroke();
            } else {
                ctx.set_stroke_style_str(tone);
                ctx.set_line_width(1.0 * d);
                circle(ctx, c, view.px(w.config().sensing.radius));
                ctx.stroke();
                if let Some(n) = w
                    .last_team_step()
                    .get(m)
                    .and_then(|s| s.scheduled)
                    .and_then(|i| w.nodes().get(i))
                {
                    let t = view.to_canvas(n.position);
                    self.dashed(3.0);
                    ctx.set_stroke_style_str(GREEN);
                    ctx.set_line_width(1.5 * d);
                    ctx.begin_path();
                    ctx.move_to(c.x, c.y);
                    ctx.line_to(t.x, t.y);
                    ctx.stroke();
                    self.solid();
                }
                circle(ctx, c, r);
                ctx.set_fill_style_str(colour);
                ctx.fill();
                let h = uav_core::geometry::unit(uav.heading);
                ctx.set_stroke_style_str(colour);
                ctx.set_line_width(2.0 * d);
                ctx.begin_path();
                ctx.move_to(c.x, c.y);
                ctx.line_to(c.x + h.x * 12.0 * d, c.y - h.y * 12.0 * d);
                ctx.stroke();
            }
            if team {
                self.label(
                    &format!("H{}", m + 1),
                    Vec2::new(c.x + r + 2.0 * d, c.y + r + 6.0 * d),
                    colour,
                    false,
                );
            }
            let start_selected = match o.selected {
                Some(Entity::Start) => m == 0,
                Some(Entity::Mate(i)) => m == i + 1,
                _ => false,
            };
            if start_selected {
                let at = scenario
                    .members()
                    .nth(m)
                    .map_or(c, |u| view.to_canvas(u.start));
                self.highlight(at, 10.0 * d, 2.0);
            }
        }
    }

    /// "Why this move": the action values as a polar heat map around the typical UAV (a
    /// wedge per action: direction = heading + turn, ring = speed, darker = higher value), the
    /// chosen action outlined in orange, the shield's vetoes crossed out; a planner's target
    /// and planned path.
    fn explanation(&self, run: &Run, o: &Overlay, member: usize, e: &Explanation) {
        let (ctx, view, d) = (self.ctx, self.view, self.d);
        let w = &run.world;
        let uav = &w.team()[member].uav;
        let at = lerp(run.tracks[member].prev, uav.position, o.alpha);
        let c = view.to_canvas(at);
        if let Some(t) = e.target {
            let mut points = vec![at];
            points.extend(e.path.iter().copied());
            if e.path.last() != Some(&t) {
                points.push(t);
            }
            self.dashed(4.0);
            ctx.set_stroke_style_str("#e67e22");
            ctx.set_line_width(1.8 * d);
            polyline(ctx, view, &points);
            ctx.stroke();
            self.solid();
            self.highlight(view.to_canvas(t), 6.0 * d, 2.0);
        }
        let actions = w.actions().actions();
        if e.scores.len() != actions.len() || actions.is_empty() {
            return;
        }
        let mut speeds: Vec<f64> = actions.iter().map(|a| a.speed).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        let mut turns: Vec<f64> = actions.iter().map(|a| a.rotation).collect();
        turns.sort_by(f64::total_cmp);
        turns.dedup();
        let half = if turns.len() > 1 {
            (turns[turns.len() - 1] - turns[0]) / (turns.len() - 1) as f64 / 2.0
        } else {
            0.3
        };
        let (lo, hi) = e
            .scores
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), &s| {
                (l.min(s), h.max(s))
            });
        let span = (hi - lo).max(1e-6);
        let (inner, ring) = (12.0 * d, 9.0 * d);
        let heading = uav.heading;
        for (i, a) in actions.iter().enumerate() {
            let k = speeds.iter().position(|&s| s == a.speed).unwrap_or(0) as f64;
            let (r0, r1) = (inner + k * ring, inner + (k + 1.0) * ring);
            // Canvas angles run clockwise (y down): negate the map's.
            let mid = -(heading + a.rotation);
            let (a0, a1) = (mid - half, mid + half);
            ctx.begin_path();
            let _ = ctx.arc(c.x, c.y, r1, a0, a1);
            let _ = ctx.arc_with_anticlockwise(c.x, c.y, r0, a1, a0, true);
            ctx.close_path();
            let v = f64::from((e.scores[i] - lo) / span);
            let shade = (235.0 - 190.0 * v).round();
            ctx.set_fill_style_str(&format!(
                "rgba({shade}, {}, 255, 0.85)",
                (240.0 - 120.0 * v).round()
            ));
            ctx.fill();
            ctx.set_stroke_style_str("rgba(255, 255, 255, 0.9)");
            ctx.set_line_width(0.8 * d);
            ctx.stroke();
            if e.vetoed.get(i).copied().unwrap_or(false) {
                let rm = (r0 + r1) / 2.0;
                let p = Vec2::new(c.x + rm * mid.cos(), c.y + rm * mid.sin());
                ctx.set_stroke_style_str("#7b241c");
                ctx.set_line_width(1.2 * d);
                cross(ctx, p, 2.5 * d);
                ctx.stroke();
            }
        }
        // The chosen action, outlined last so it is on top.
        if let Some(a) = actions.get(e.chosen) {
            let k = speeds.iter().position(|&s| s == a.speed).unwrap_or(0) as f64;
            let (r0, r1) = (inner + k * ring, inner + (k + 1.0) * ring);
            let mid = -(heading + a.rotation);
            ctx.begin_path();
            let _ = ctx.arc(c.x, c.y, r1, mid - half, mid + half);
            let _ = ctx.arc_with_anticlockwise(c.x, c.y, r0, mid + half, mid - half, true);
            ctx.close_path();
            ctx.set_stroke_style_str("#e67e22");
            ctx.set_line_width(2.5 * d);
            ctx.stroke();
        }
    }

    fn title(&self, title: &str) {
        let d = self.d;
        self.ctx.set_fill_style_str("#222222");
        self.ctx
            .set_font(&format!("bold {}px sans-serif", (13.0 * d).round()));
        let _ = self.ctx.fill_text(title, 8.0 * d, 18.0 * d);
    }
}

/// Draws `run` (flying `scenario`) on `ctx`, which is `width × height` device pixels, a layer
/// at a time from the back: page and grid, departure and landing areas, zones, nodes, the
/// destinations, the other UAVs, the harvesting members, the title.
pub fn draw(
    ctx: &CanvasRenderingContext2d,
    width: f64,
    height: f64,
    view: &View,
    scenario: &Scenario,
    run: &Run,
    o: &Overlay,
) {
    let p = Painter {
        ctx,
        view,
        d: o.dpr,
    };
    p.background(width, height, scenario);
    p.departure_and_landing();
    p.zones(scenario, o);
    p.nodes(scenario, run, o);
    p.destinations(run, o);
    p.others(run, o);
    p.members(scenario, run, o);
    if let Some((member, e)) = o.explanation {
        p.explanation(run, o, member, e);
    }
    p.title(o.title);
}
