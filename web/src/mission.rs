//! The simulation behind the page: one run per policy being watched (one, or two side by
//! side), each a `uav-core` world, a policy and the history the canvas draws. Nothing here
//! knows the DOM; the app drives it and reads it.

use uav_core::bound::{MissionBound, mission_bound};
use uav_core::config::OthersConfig;
use uav_core::decisions::DecisionWorkload;
use uav_core::geometry::Vec2;
pub use uav_core::policy::PolicyChoice;
use uav_core::policy::{Explanation, Policy};
use uav_core::scenario::Scenario;
use uav_core::trajectory::Outcome;
use uav_core::world::{World, WorldError};

/// Decisions timed by [`Run::measure_decisions`].
pub const DECISIONS: usize = 1000;

/// A decision time measured over many decisions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecisionTiming {
    /// Mean µs per decision (observation, forward pass, choice; the shield's checks too).
    pub mean_us: f64,
    /// Decisions timed.
    pub decisions: usize,
}

/// One harvesting member's history, as the canvas draws it (the typical UAV is member 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Its position before the last step (the canvas interpolates from it).
    pub prev: Vec2,
    /// Its positions, one per step.
    pub trail: Vec<Vec2>,
    /// Its smallest clearance so far to another UAV or a team mate (centre distance minus
    /// radii; the other UAVs' from the world's closest approach, a mate's from the steps'
    /// end points).
    pub min_separation: f64,
}

/// One policy flying one copy of the scenario: one copy of it per harvesting member (SPEC.md,
/// "Teams"), each deciding from its member's view.
pub struct Run {
    /// What flies.
    pub choice: PolicyChoice,
    /// The world.
    pub world: World,
    policies: Vec<Box<dyn Policy>>,
    /// Each member's history, the typical UAV's first.
    pub tracks: Vec<Track>,
    /// Other UAVs' positions before the last step.
    pub prev_others: Vec<Vec2>,
    /// The other UAVs' positions, one per step.
    pub other_trails: Vec<Vec<Vec2>>,
    /// The scenario's first member alone (the decision benchmark replays its mission).
    start: World,
    /// The decision time measured on this mission, once measured.
    pub decision: Option<DecisionTiming>,
    /// The member whose decisions "why this move" explains.
    pub explained_member: usize,
    /// The next decision explained: the step and the member it was explained for.
    explained: Option<(u32, usize, Explanation)>,
    /// The mission's lower bound on its time (flight or link, whichever is longer).
    pub bound: MissionBound,
}

impl Run {
    /// A fresh run of `scenario` in the world of `others`.
    pub fn new(
        choice: PolicyChoice,
        scenario: &Scenario,
        others: &OthersConfig,
    ) -> Result<Self, String> {
        let env = choice.env(None, others);
        let mut world = World::new_team(&env, scenario).map_err(|e: WorldError| e.to_string())?;
        let mut policies: Vec<Box<dyn Policy>> = Vec::new();
        for m in 0..world.team().len() {
            world.view_as(m);
            let mut p: Box<dyn Policy> = choice.build();
            p.reset(&world);
            policies.push(p);
        }
        world.view_as(0);
        let mut alone = scenario.clone();
        alone.mates.clear();
        let start = World::new(&env, &alone).map_err(|e: WorldError| e.to_string())?;
        let prev_others: Vec<Vec2> = world.others().iter().map(|o| o.position).collect();
        Ok(Self {
            choice,
            tracks: world
                .team()
                .iter()
                .map(|m| Track {
                    prev: m.uav.position,
                    trail: vec![m.uav.position],
                    min_separation: f64::INFINITY,
                })
                .collect(),
            other_trails: prev_others.iter().map(|p| vec![*p]).collect(),
            prev_others,
            start,
            world,
            policies,
            decision: None,
            explained_member: 0,
            explained: None,
            bound: mission_bound(&env, scenario),
        })
    }

    /// Advances one Δt unless the episode is over.
    pub fn step(&mut self) -> bool {
        if self.world.is_done() {
            return false;
        }
        for (t, m) in self.tracks.iter_mut().zip(self.world.team()) {
            t.prev = m.uav.position;
        }
        self.prev_others.clear();
        self.prev_others
            .extend(self.world.others().iter().map(|o| o.position));
        let mut actions = Vec::with_capacity(self.policies.len());
        for (m, p) in self.policies.iter_mut().enumerate() {
            let airborne = !self.world.team()[m].status.arrived;
            self.world.view_as(m);
            actions.push(if airborne { p.act(&self.world) } else { 0 });
        }
        self.world.view_as(0);
        let outs = self.world.step_team(&actions).to_vec();
        let team = self.world.team();
        for (m, (t, out)) in self.tracks.iter_mut().zip(&outs).enumerate() {
            let me = &team[m];
            t.min_separation = t.min_separation.min(out.min_clearance);
            if !me.status.arrived || out.arrived {
                for (j, mate) in team.iter().enumerate() {
                    if j != m && (!mate.status.arrived || outs[j].arrived) {
                        let gap = (mate.uav.position - me.uav.position).length()
                            - mate.uav.radius
                            - me.uav.radius;
                        t.min_separation = t.min_separation.min(gap);
                    }
                }
            }
            t.trail.push(me.uav.position);
        }
        for (t, o) in self.other_trails.iter_mut().zip(self.world.others()) {
            t.push(o.position);
        }
        true
    }

    /// The typical UAV's history.
    pub fn typical(&self) -> &Track {
        &self.tracks[0]
    }

    /// Times [`DECISIONS`] decisions of this run's policy (a fresh copy) on the states of its
    /// mission, flown from the start (again, if shorter), after an untimed warm-up pass: one
    /// pair of readings of the millisecond clock `now` (the page's `performance.now()`, coarse
    /// in browsers) around them all, so the mean means something.
    pub fn measure_decisions(&mut self, now: &dyn Fn() -> f64) {
        let mut policy = self.choice.build();
        let workload = DecisionWorkload::record_from(
            std::slice::from_ref(&self.start),
            &mut *policy,
            DECISIONS,
        );
        if workload.is_empty() {
            return;
        }
        workload.decide(&mut *policy);
        let t0 = now();
        workload.decide(&mut *policy);
        let ms = now() - t0;
        self.decision = Some(DecisionTiming {
            mean_us: ms * 1000.0 / workload.len() as f64,
            decisions: workload.len(),
        });
    }

    /// Explains the next decision of [`Run::explained_member`] when `on` (once per step; the
    /// policy itself is untouched), or forgets the explanation.
    pub fn refresh_explanation(&mut self, on: bool) {
        let m = self.explained_member.min(self.policies.len() - 1);
        if !on || self.world.is_done() || self.world.team()[m].status.arrived {
            self.explained = None;
            return;
        }
        let step = self.world.steps();
        if self
            .explained
            .as_ref()
            .is_some_and(|(s, who, _)| *s == step && *who == m)
        {
            return;
        }
        self.world.view_as(m);
        self.explained = self.policies[m].explain(&self.world).map(|e| (step, m, e));
        self.world.view_as(0);
    }

    /// The explanation of the next decision, if asked for and the policy gives one, and the
    /// member it is for.
    pub fn explanation(&self) -> Option<(usize, &Explanation)> {
        self.explained.as_ref().map(|(_, m, e)| (*m, e))
    }

    /// The outcome once the episode is over.
    pub fn outcome(&self) -> Option<Outcome> {
        self.world.is_done().then(|| Outcome::of(&self.world))
    }

    /// ` (1.92x the lower bound)`, or nothing where the bound is 0 or infinite.
    fn ratio_text(&self, mission_time_s: f64) -> String {
        let b = self.bound.seconds();
        if b > 0.0 && b.is_finite() {
            format!(" ({:.2}x the lower bound)", mission_time_s / b)
        } else {
            String::new()
        }
    }

    /// The banner text of an ended episode.
    pub fn banner(&self) -> Option<(&'static str, String)> {
        let o = self.outcome()?;
        let data = format!("{:.1} of {:.1} data units", o.collected, o.total);
        Some(if o.success {
            (
                "success",
                if self.tracks.len() > 1 {
                    format!(
                        "Success: all {} landed by {:.1} s{} with {data}",
                        self.tracks.len(),
                        o.mission_time_s,
                        self.ratio_text(o.mission_time_s)
                    )
                } else {
                    format!(
                        "Success: landed at {:.1} s{} with {data}",
                        o.mission_time_s,
                        self.ratio_text(o.mission_time_s)
                    )
                },
            )
        } else if o.collided_mate {
            (
                "collision",
                format!("Collision between two harvesting UAVs ({data})"),
            )
        } else if o.collided_uav {
            ("collision", format!("Collision with another UAV ({data})"))
        } else if o.collided_zone {
            (
                "zone",
                format!("Entered a no-fly zone or left the area ({data})"),
            )
        } else {
            (
                "deadline",
                format!("Deadline missed at {:.0} s ({data})", o.mission_time_s),
            )
        })
    }
}

/// Everything being watched: the scenario and one or two runs of it.
pub struct Mission {
    /// The scenario as edited.
    pub scenario: Scenario,
    /// One run per policy shown.
    pub runs: Vec<Run>,
}

impl Mission {
    /// Runs of `scenario` for each policy, in the world of `others`.
    pub fn new(
        scenario: Scenario,
        choices: &[PolicyChoice],
        others: &OthersConfig,
    ) -> Result<Self, String> {
        let runs = choices
            .iter()
            .map(|c| Run::new(c.clone(), &scenario, others))
            .collect::<Result<_, _>>()?;
        Ok(Self { scenario, runs })
    }

    /// Whether every run has ended.
    pub fn all_done(&self) -> bool {
        self.runs.iter().all(|r| r.world.is_done())
    }

    /// One step of every run that is still going.
    pub fn step(&mut self) -> bool {
        let mut any = false;
        for r in &mut self.runs {
            any |= r.step();
        }
        any
    }

    /// Measures the decision time of every run not yet measured ([`Run::measure_decisions`]).
    pub fn measure_decisions(&mut self, now: &dyn Fn() -> f64) {
        for r in self.runs.iter_mut().filter(|r| r.decision.is_none()) {
            r.measure_decisions(now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::config::GeneratorConfig;
    use uav_core::policy::PolicyKind;
    use uav_core::rng::stream;
    use uav_core::scenario::generate;

    #[test]
    fn runs_fly_to_the_end_and_report() {
        let s = generate(&GeneratorConfig::default(), &mut stream(1, 0)).unwrap();
        let choices = [
            PolicyChoice::plain(PolicyKind::Straight),
            PolicyChoice::plain(PolicyKind::Waypoints),
            PolicyChoice::planner(),
        ];
        let mut m = Mission::new(s, &choices, &OthersConfig::default()).unwrap();
        let mut steps = 0;
        while m.step() {
            steps += 1;
            assert!(steps < 1000);
        }
        assert!(m.all_done());
        for r in &m.runs {
            assert_eq!(r.typical().trail.len() as u32, r.world.steps() + 1);
            assert!(r.banner().is_some());
            assert_eq!(r.other_trails.len(), r.world.others().len());
        }
        assert!(!m.step(), "nothing moves after the end");
        // The decision benchmark replays the mission from its start: a clock that advances
        // 1 ms a reading gives 1 ms over the timed pass.
        let ticks = std::cell::Cell::new(0.0);
        let clock = || {
            ticks.set(ticks.get() + 1.0);
            ticks.get()
        };
        m.measure_decisions(&clock);
        for r in &m.runs {
            let d = r.decision.expect("measured");
            assert_eq!(d.decisions, DECISIONS);
            assert!(
                (d.mean_us - 1000.0 / DECISIONS as f64).abs() < 1e-9,
                "{d:?}"
            );
        }
    }

    #[test]
    fn a_team_flies_one_policy_copy_per_member_and_tracks_each() {
        let g = GeneratorConfig {
            team: uav_core::config::Range::new(3, 3),
            ..GeneratorConfig::default()
        };
        let s = generate(&g, &mut stream(4, 0)).unwrap();
        let mut m = Mission::new(
            s.clone(),
            &[PolicyChoice::team_planner()],
            &OthersConfig::default(),
        )
        .unwrap();
        let run = &mut m.runs[0];
        assert_eq!(run.tracks.len(), 3);
        run.explained_member = 2;
        run.refresh_explanation(true);
        assert_eq!(run.explanation().map(|(who, _)| who), Some(2));
        while m.step() {}
        let run = &m.runs[0];
        for (t, member) in run.tracks.iter().zip(run.world.team()) {
            assert_eq!(t.trail.len() as u32, run.world.steps() + 1);
            assert_eq!(t.trail.last(), Some(&member.uav.position));
            assert!(t.min_separation.is_finite());
        }
        let (kind, text) = run.banner().unwrap();
        assert_eq!(kind, "success", "{text}");
        assert!(text.starts_with("Success: all 3 landed by"), "{text}");
        // The decision benchmark replays the first member's mission alone.
        let ticks = std::cell::Cell::new(0.0);
        let clock = || {
            ticks.set(ticks.get() + 1.0);
            ticks.get()
        };
        m.measure_decisions(&clock);
        assert!(m.runs[0].decision.is_some());
    }
}
