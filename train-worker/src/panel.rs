//! The Train panel's figures as HTML, rendered here in the worker, which holds the run: the
//! status table (state, phase, missions, steps, loss, time, the last round's validation and
//! the run's facts) and the learning curve. The page only shows them, so the app's own wasm
//! carries none of this code (nor a parser of the run's figures).

use skyharvest_trainer::distil::{Phase, RoundReport, Standing};

/// The run's facts, shown under the status table.
pub struct Facts {
    /// Rounds in all.
    pub rounds: u32,
    /// Validation missions a round.
    pub validate: u64,
    /// Their seed.
    pub validation_seed: u64,
    /// The untrained network's validation SR.
    pub untrained_sr: f64,
    /// The `trainer-cli` command line that trains the same student.
    pub command: String,
    /// The `trainer-cli eval` that repeats a round's validation on its exported file.
    pub eval_command: String,
}

/// A finished round: its figures, the minibatch steps and the seconds of training up to its
/// end.
pub struct RoundPoint {
    /// The figures.
    pub report: RoundReport,
    /// Steps up to the round's end.
    pub steps: u64,
    /// Seconds of training up to it.
    pub elapsed_s: f64,
}

/// The live figures: where the run stands and how fast it goes.
pub struct Live<'a> {
    /// Where it stands.
    pub standing: &'a Standing,
    /// Seconds of training.
    pub elapsed_s: f64,
    /// Minibatch steps a second.
    pub steps_per_s: f64,
    /// Missions flown for data a second.
    pub missions_per_s: f64,
}

/// A share as a percentage, or a dash for a NaN.
pub fn pct(x: f64) -> String {
    if x.is_nan() {
        "—".to_string()
    } else {
        format!("{:.1} %", 100.0 * x)
    }
}

/// Text made safe for HTML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The status table's row of a validation, `label` (e.g. `validation, round 3`): its SR,
/// DR and CR, and the steps and seconds of training before it as data.
pub fn validation_row(label: &str, summary: (f64, f64, f64), steps: u64, elapsed_s: f64) -> String {
    let (sr, dr, cr) = summary;
    format!(
        r#"<tr><td>{label}</td><td data-testid="train-val" data-sr="{sr}" data-steps="{steps}" data-elapsed="{elapsed_s}">SR {} · DR {} · CR {}</td></tr>"#,
        pct(sr),
        pct(dr),
        pct(cr)
    )
}

/// The learning curve's box, [`CURVE_W`] × [`CURVE_H`]: the axes, the dashed 90 % line and the
/// SR scale, with `body` (its lines and dots) inside, `attrs` on the svg element, `x_label`
/// under the x axis from `x_label_at`, and `legend` below.
pub fn curve_frame(
    attrs: &str,
    x_label: &str,
    x_label_at: f64,
    body: &str,
    legend: &str,
) -> String {
    const W: f64 = CURVE_W;
    const H: f64 = CURVE_H;
    format!(
        r#"<svg class="curve" data-testid="train-curve" {attrs} viewBox="-28 -8 {vw} {vh}"><line x1="0" y1="{g:.1}" x2="{W}" y2="{g:.1}" class="goal"></line><text x="-26" y="4">100</text><text x="-26" y="{gt:.1}">90</text><text x="-26" y="{bt:.1}">0 %</text><line x1="0" y1="0" x2="0" y2="{H}" class="axis"></line><line x1="0" y1="{H}" x2="{W}" y2="{H}" class="axis"></line><text x="{x_label_at}" y="{ly}">{x_label}</text>{body}</svg><div class="muted legend-line">{legend}</div>"#,
        vw = W + 36.0,
        vh = H + 28.0,
        g = H * 0.1,
        gt = H * 0.1 + 4.0,
        bt = H + 4.0,
        ly = H + 16.0,
    )
}

/// The learning curve's width.
pub const CURVE_W: f64 = 300.0;
/// Its height.
pub const CURVE_H: f64 = 120.0;

/// The status table and the run's facts; `state` is `running`, `paused`, `stopped` or `done`.
pub fn status_html(state: &str, live: &Live, facts: &Facts, last: Option<&RoundPoint>) -> String {
    let s = live.standing;
    let mut h = format!(
        r#"<table class="results" data-testid="train-status" data-state="{state}" data-steps="{}" data-elapsed="{}" data-steps-per-s="{}">"#,
        s.steps, live.elapsed_s, live.steps_per_s
    );
    let row =
        |h: &mut String, k: &str, v: &str| *h += &format!("<tr><td>{k}</td><td>{v}</td></tr>");
    row(
        &mut h,
        "state",
        if state == "running" {
            "training"
        } else {
            state
        },
    );
    let what = match s.phase {
        Phase::Collect => "flying missions for data",
        Phase::Fit => "fitting the network",
        Phase::Validate => "validating",
        Phase::Done => "done",
    };
    let now = if s.phase == Phase::Done {
        what.to_string()
    } else {
        format!(
            "round {} of {}: {what} ({} / {})",
            s.round + 1,
            facts.rounds,
            s.done,
            s.total
        )
    };
    row(&mut h, "now", &now);
    row(
        &mut h,
        "missions",
        &format!("{} ({:.1} / s)", s.missions, live.missions_per_s),
    );
    row(
        &mut h,
        "steps",
        &format!("{} ({:.0} / s)", s.steps, live.steps_per_s),
    );
    let loss = if s.loss.is_nan() {
        "—".to_string()
    } else {
        format!("{:.4}", s.loss)
    };
    row(&mut h, "loss", &loss);
    row(&mut h, "time", &format!("{:.0} s", live.elapsed_s));
    row(&mut h, "ε", "0.05");
    if let Some(p) = last {
        let r = &p.report;
        h += &validation_row(
            &format!("validation, round {}", r.round + 1),
            (r.val_sr, r.val_dr, r.val_cr),
            p.steps,
            p.elapsed_s,
        );
    }
    h += "</table>";
    h += &format!(
        r#"<div class="muted" data-testid="train-about" data-untrained-sr="{}">Validation: {} missions of seed {} after each round (the untrained network: SR {}). The same run in a terminal: <code>{}</code> · an exported round's validation again: <code>{}</code></div>"#,
        facts.untrained_sr,
        facts.validate,
        facts.validation_seed,
        pct(facts.untrained_sr),
        escape(&facts.command),
        escape(&facts.eval_command)
    );
    h
}

/// The learning curve as an SVG polyline's points: `values` (in [0, 1], one a round; a NaN
/// skipped) over `rounds` rounds in a `w` × `h` box, round 0 at the left, 1 at the top.
pub fn curve_points(values: &[f64], rounds: u32, w: f64, h: f64) -> String {
    let span = f64::from(rounds.max(2) - 1);
    values
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.is_nan())
        .map(|(i, v)| {
            format!(
                "{:.1},{:.1}",
                w * i as f64 / span,
                h * (1.0 - v.clamp(0.0, 1.0))
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The learning curve as SVG: validation SR (with a dot a round) and DR, and the SR of the
/// missions flown for data, per round of `rounds`, the 90 % line dashed.
pub fn curve_svg(points: &[RoundPoint], rounds: u32) -> String {
    const W: f64 = CURVE_W;
    const H: f64 = CURVE_H;
    let line = |f: fn(&RoundReport) -> f64| {
        curve_points(
            &points.iter().map(|p| f(&p.report)).collect::<Vec<_>>(),
            rounds,
            W,
            H,
        )
    };
    let span = f64::from(rounds.max(2) - 1);
    let dots: String = points
        .iter()
        .filter(|p| !p.report.val_sr.is_nan())
        .map(|p| {
            format!(
                r#"<circle cx="{:.1}" cy="{:.1}" r="3" class="sr"></circle>"#,
                W * f64::from(p.report.round) / span,
                H * (1.0 - p.report.val_sr.clamp(0.0, 1.0))
            )
        })
        .collect();
    let body = format!(
        r#"<polyline points="{}" class="collect"></polyline><polyline points="{}" class="dr"></polyline><polyline points="{}" class="sr"></polyline>{dots}"#,
        line(|r| r.collect_sr),
        line(|r| r.val_dr),
        line(|r| r.val_sr),
    );
    curve_frame(
        &format!(r#"data-points="{}""#, points.len()),
        &format!("round (of {rounds})"),
        W / 2.0 - 20.0,
        &body,
        r#"<span class="key sr">━ validation SR</span> <span class="key dr">━ DR</span> <span class="key collect">━ SR while collecting (ε 0.05)</span>"#,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(round: u32, sr: f64) -> RoundPoint {
        RoundPoint {
            report: RoundReport {
                round,
                driver: "student",
                added: 10,
                total: 10,
                collect_sr: 0.5,
                agreement: f64::NAN,
                regret: f64::NAN,
                random_regret: f64::NAN,
                loss: 1.0,
                val_sr: sr,
                val_dr: 0.9,
                val_cr: 0.01,
                val_zone: 0.0,
            },
            steps: 100 * u64::from(round + 1),
            elapsed_s: 10.0 * f64::from(round + 1),
        }
    }

    #[test]
    fn the_status_names_the_round_and_escapes_the_command() {
        let facts = Facts {
            rounds: 10,
            validate: 300,
            validation_seed: 25481486621,
            untrained_sr: 0.0,
            command: "trainer-cli distil <x> & y".into(),
            eval_command: "trainer-cli eval".into(),
        };
        let standing = Standing {
            round: 2,
            phase: Phase::Fit,
            done: 10,
            total: 90,
            missions: 450,
            steps: 1200,
            loss: 0.5,
        };
        let live = Live {
            standing: &standing,
            elapsed_s: 12.0,
            steps_per_s: 100.0,
            missions_per_s: 37.5,
        };
        let h = status_html("running", &live, &facts, Some(&point(1, 0.9133)));
        assert!(
            h.contains(r#"data-state="running" data-steps="1200""#),
            "{h}"
        );
        assert!(
            h.contains("round 3 of 10: fitting the network (10 / 90)"),
            "{h}"
        );
        assert!(
            h.contains(r#"data-sr="0.9133" data-steps="200" data-elapsed="20""#),
            "{h}"
        );
        assert!(h.contains("SR 91.3 % · DR 90.0 % · CR 1.0 %"), "{h}");
        assert!(h.contains("missions of seed 25481486621"), "{h}");
        assert!(
            h.contains("<code>trainer-cli distil &lt;x&gt; &amp; y</code>"),
            "{h}"
        );
        assert!(!h.contains("<x>"));
        let first = status_html("paused", &live, &facts, None);
        assert!(
            first.contains(r#"data-state="paused""#) && !first.contains("train-val"),
            "{first}"
        );
    }

    #[test]
    fn the_curve_svg_has_a_dot_a_round() {
        let svg = curve_svg(&[point(0, 0.5), point(1, 1.0)], 3);
        assert!(svg.contains(r#"data-points="2""#));
        assert_eq!(svg.matches("<circle").count(), 2);
        assert!(
            svg.contains(r#"<polyline points="0.0,60.0 150.0,0.0" class="sr">"#),
            "{svg}"
        );
        assert!(svg.contains("round (of 3)"));
    }

    #[test]
    fn the_curve_spans_the_box_and_skips_missing_rounds() {
        assert_eq!(
            curve_points(&[0.0, f64::NAN, 1.0], 3, 200.0, 100.0),
            "0.0,100.0 200.0,0.0"
        );
        assert_eq!(curve_points(&[0.5], 10, 90.0, 10.0), "0.0,5.0");
        assert_eq!(curve_points(&[2.0], 1, 90.0, 10.0), "0.0,0.0");
    }
}
