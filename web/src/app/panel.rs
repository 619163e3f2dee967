//! The panel's messages, the policy and player controls, the outcome banners and the live numbers of each run.

use leptos::prelude::*;
use uav_core::config::OthersPreset;
use uav_core::policy::choice::SHIELD_SUFFIX;

use super::*;

/// Errors and notices.
#[component]
pub(super) fn Messages(ctx: Ctx) -> impl IntoView {
    view! {
        <Show when=move || ctx.error.get().is_some()>
            <div class="error" data-testid="error">
                {move || ctx.error.get()}
                <button class="dismiss" on:click=move |_| { ctx.error.set(None); ctx.fix.set(None); }>"×"</button>
                {move || ctx.fix.get().map(|(label, fixed)| view! {
                    <div><button data-testid="fix" on:click=move |_| ctx.apply(Ok(fixed.clone()))>{label}</button></div>
                })}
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

/// A policy id's base (the menu's value) and whether it flies behind the shield.
fn split_shield(id: &str) -> (&str, bool) {
    match id.strip_suffix(SHIELD_SUFFIX) {
        Some(base) => (base, true),
        None => (id, false),
    }
}

/// Whether `base` is one of the planners (they always fly behind the shield).
fn is_planner_id(base: &str) -> bool {
    matches!(base, "planner" | "planner-hover" | "planner-team")
}

/// The id that flies `base`, behind the shield or not (the planners always fly behind it).
fn with_shield(base: &str, shield: bool) -> String {
    if shield && !is_planner_id(base) {
        format!("{base}{SHIELD_SUFFIX}")
    } else {
        base.to_string()
    }
}

/// The menu: the lineup in its groups, then the baselines.
pub(super) fn policy_options(ctx: Ctx, selected: RwSignal<String>) -> impl IntoView {
    move || {
        let current = selected.get();
        let (current, _) = split_shield(&current);
        let option = |id: &str, label: &str| {
            let sel = id == current;
            view! { <option value=id.to_string() selected=sel>{label.to_string()}</option> }
        };
        let mut groups: Vec<(String, Vec<_>)> = Vec::new();
        for e in ctx.manifest.get().iter() {
            let group = if e.group.is_empty() {
                "Learned".to_string()
            } else {
                e.group.clone()
            };
            let o = option(&e.id, &e.label);
            match groups.iter_mut().find(|(g, _)| *g == group) {
                Some((_, options)) => options.push(o),
                None => groups.push((group, vec![o])),
            }
        }
        let baselines: Vec<_> = baseline_entries()
            .iter()
            .map(|(id, label, _)| option(id, label))
            .collect();
        groups.push(("Baselines".to_string(), baselines));
        groups
            .into_iter()
            .map(|(g, options)| view! { <optgroup label=g>{options}</optgroup> })
            .collect::<Vec<_>>()
    }
}

/// The one-sentence description of the policy `id` (its base).
fn description(ctx: Ctx, id: &str) -> String {
    let (base, _) = split_shield(id);
    ctx.manifest
        .with(|m| {
            m.iter()
                .find(|e| e.id == base)
                .map(|e| e.description.clone())
        })
        .or_else(|| {
            baseline_entries()
                .iter()
                .find(|(b, _, _)| *b == base)
                .map(|(_, _, d)| d.to_string())
        })
        .unwrap_or_default()
}

/// A policy menu with its "+ safety shield" box; `which` names it for the tests (`a`, `b`).
fn policy_picker(
    ctx: Ctx,
    selected: RwSignal<String>,
    which: &'static str,
    enabled: Signal<bool>,
) -> impl IntoView {
    let choose = move |base: String, shield: bool| {
        let id = with_shield(&base, shield);
        let before = selected.get_untracked();
        selected.set(id.clone());
        ctx.ensure_loaded(id, Some((selected, before)));
    };
    let on_menu = move |ev| {
        let shield = split_shield(&selected.get_untracked()).1;
        choose(event_target_value(&ev), shield);
    };
    let on_shield = move |ev| {
        let current = selected.get_untracked();
        let (base, _) = split_shield(&current);
        choose(base.to_string(), event_target_checked(&ev));
    };
    let is_planner = move || is_planner_id(split_shield(&selected.get()).0);
    view! {
        <select data-testid=format!("policy-{which}") on:change=on_menu disabled=move || !enabled.get()>{policy_options(ctx, selected)}</select>
        <label class="shield" title="Before each decision, drop the actions whose next step would come too close to a sensed UAV or end in a no-fly zone or off the map">
            <input type="checkbox" data-testid=format!("shield-{which}")
                prop:checked=move || split_shield(&selected.get()).1 || is_planner()
                disabled=move || !enabled.get() || is_planner()
                on:change=on_shield />
            " + safety shield"
        </label>
    }
}

/// Policy choice, play / pause / step / reset, speed.
#[component]
pub(super) fn PlayerControls(ctx: Ctx) -> impl IntoView {
    let toggle_play = move |_| ctx.toggle_play();
    let step = move |_| ctx.step_once();
    view! {
        <div class="section">
            <h2>"Policy"</h2>
            <div class="row picker">
                {policy_picker(ctx, ctx.policy_a, "a", Signal::derive(|| true))}
            </div>
            <div class="muted description" data-testid="description">{move || description(ctx, &ctx.policy_a.get())}</div>
            <div class="row picker">
                <label>
                    <input type="checkbox" data-testid="compare" prop:checked=move || ctx.compare.get()
                        on:change=move |ev| { ctx.compare.set(event_target_checked(&ev)); ctx.reset(); } />
                    " compare with"
                </label>
            </div>
            <div class="row picker">
                {policy_picker(ctx, ctx.policy_b, "b", Signal::derive(move || ctx.compare.get()))}
            </div>
            <Show when=move || ctx.compare.get()>
                <div class="muted description" data-testid="description-b">{move || description(ctx, &ctx.policy_b.get())}</div>
            </Show>
            <div class="row buttons">
                <button data-testid="play" on:click=toggle_play title="Space">{move || if ctx.playing.get() { "⏸ Pause" } else { "▶ Play" }}</button>
                <button data-testid="step" on:click=step title="→">"Step"</button>
                <button data-testid="reset" on:click=move |_| ctx.reset() title="R">"Reset"</button>
            </div>
            <label class="row">
                <input type="checkbox" data-testid="explain" prop:checked=move || ctx.explain.get()
                    on:change=move |ev| ctx.explain.set(event_target_checked(&ev)) />
                " why this move"
            </label>
            <div class="muted" data-testid="keys">"Keys: Space play / pause, → step, R reset"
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

/// The lower bound's cell: the bound, which of the two it is, and the other.
fn bound_text(b: &uav_core::bound::MissionBound) -> String {
    if b.link_s.is_infinite() {
        return "none: no node can send".to_string();
    }
    if b.flight_s >= b.link_s {
        format!("{:.1} s (flight; link {:.1} s)", b.flight_s, b.link_s)
    } else {
        format!("{:.1} s (link; flight {:.1} s)", b.link_s, b.flight_s)
    }
}

/// Outcome banners over the canvases.
#[component]
pub(super) fn Banners(ctx: Ctx) -> impl IntoView {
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
pub(super) fn RunStatus(ctx: Ctx) -> impl IntoView {
    move || {
        ctx.tick.get();
        let explain = ctx.explain.get();
        let scenario = ctx.scenario.get();
        ctx.sim.update_value(|s| {
            if let Some(m) = s.mission.as_mut() {
                m.runs
                    .iter_mut()
                    .for_each(|r| r.refresh_explanation(explain));
            }
        });
        ctx.sim.with_value(|s| {
            let Some(m) = s.mission.as_ref() else { return Vec::new() };
            m.runs
                .iter()
                .enumerate()
                .map(|(run_index, r)| {
                    let w = &r.world;
                    let rate = w.last_step().map_or(0.0, |o| o.mean_rate);
                    let sep_text = |x: f64| if x.is_finite() { format!("{x:.2}") } else { "—".into() };
                    let sep = sep_text(r.typical().min_separation);
                    // A team: one row per harvester (its data, its link, its smallest
                    // separation); a click on a row explains that member's moves.
                    let team = (w.team().len() > 1).then(|| {
                        let rows = w
                            .team()
                            .iter()
                            .zip(&r.tracks)
                            .enumerate()
                            .map(|(k, (member, track))| {
                                let colour = crate::render::MEMBER_COLOURS[k % crate::render::MEMBER_COLOURS.len()].0;
                                let link = if member.status.arrived {
                                    format!("landed at {:.1} s", member.status.mission_time_s.unwrap_or(0.0))
                                } else {
                                    w.last_team_step()
                                        .get(k)
                                        .and_then(|o| o.scheduled.map(|n| format!("node {} at {:.3} units/s", n + 1, o.mean_rate)))
                                        .unwrap_or_else(|| "no link".into())
                                };
                                let explained = r.explained_member == k;
                                view! {
                                    <tr data-testid="harvester" class:explained=explained
                                        title="click: explain this harvester's moves"
                                        on:click=move |_| {
                                            ctx.sim.update_value(|s| {
                                                if let Some(run) = s.mission.as_mut().and_then(|m| m.runs.get_mut(run_index)) {
                                                    run.explained_member = k;
                                                }
                                            });
                                            ctx.tick.update(|t| *t += 1);
                                        }>
                                        <td><span class="swatch" style=format!("background:{colour}")></span>{format!("H{}", k + 1)}</td>
                                        <td data-testid="harvester-data">{format!("{:.2}", member.collected)}</td>
                                        <td>{link}</td>
                                        <td>{sep_text(track.min_separation)}</td>
                                    </tr>
                                }
                            })
                            .collect::<Vec<_>>();
                        view! {
                            <table class="harvesters" data-testid="harvesters">
                                <tr><th>"harvester"</th><th>"data"</th><th>"link"</th><th>"min sep."</th></tr>
                                {rows}
                            </table>
                        }
                    });
                    let warning = r.choice.map_warning(&scenario);
                    let deadline_note = r.choice.deadline_note(&scenario).map(|(text, trained)| view! {
                        <div class="warning" data-testid="deadline-note">
                            {text}" "
                            <button data-testid="use-trained-deadline" on:click=move |_| {
                                ctx.apply(crate::editor::try_edit(&ctx.scenario.get_untracked(), |x| x.deadline_s = trained));
                            }>{format!("Use {trained:.0} s")}</button>
                        </div>
                    });
                    let why = r.explanation().map(|(who, e)| {
                        let actions = w.actions().actions();
                        let vetoed = e.vetoed.iter().filter(|&&v| v).count();
                        let chosen = actions.get(e.chosen).map_or(String::new(), |a| {
                            format!("speed {:.0}, turn {:+.0}°", a.speed, a.rotation.to_degrees())
                        });
                        let text = if e.vetoed.is_empty() {
                            chosen
                        } else {
                            format!("{chosen}; {vetoed} of {} vetoed by the shield", actions.len())
                        };
                        let text = if w.team().len() > 1 { format!("H{}: {text}", who + 1) } else { text };
                        view! {
                            <tr><td>"why this move"</td><td data-testid="why" data-cells=e.scores.len().to_string() data-vetoed=vetoed.to_string() data-target=e.target.is_some().to_string()>{text}</td></tr>
                        }
                    });
                    let (decision, decision_us) = match r.decision {
                        Some(d) => (
                            format!("{:.1} µs (mean of {} on this mission)", d.mean_us, d.decisions),
                            format!("{:.3}", d.mean_us),
                        ),
                        None => ("measured when the episode ends".to_string(), String::new()),
                    };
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
                            {deadline_note}
                            <table>
                                <tr><td>"time"</td><td data-testid="time">{format!("{:.0} / {:.0} s", w.time_s(), w.deadline_s())}</td></tr>
                                <tr><td>"lower bound"</td><td data-testid="bound" data-s=format!("{:.3}", r.bound.seconds()) title="no policy lands with all the data sooner: the straight flight at full speed, or every node's data one node at a time at the rate directly above it, whichever is longer">{bound_text(&r.bound)}</td></tr>
                                <tr><td>"data"</td><td data-testid="data">{format!("{:.2} of {:.2}", w.collected(), w.total_data())}</td></tr>
                                <tr><td>"link rate"</td><td>{format!("{rate:.3} units/s")}</td></tr>
                                <tr><td>"min separation"</td><td>{sep}</td></tr>
                                <tr><td>"decision"</td><td data-testid="decision" data-us=decision_us title="observation, forward pass and choice, timed together over this mission's states after a warm-up pass">{decision}</td></tr>
                                {why}
                            </table>
                            {team}
                            <details><summary>"per node"</summary><ul>{nodes}</ul></details>
                        </div>
                    }
                })
                .collect::<Vec<_>>()
        })
    }
}
