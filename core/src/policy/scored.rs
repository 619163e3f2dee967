//! Policies that score every action of the action set ([`Scored`]): what the safety shield
//! ([`crate::shield::Shielded`]) wraps, taking the best-scored action it allows. The learned
//! policy scores by its Q values (`impl Scored for QPolicy` is in `policy/learned.rs`), the
//! planner by its route, and [`GoalScores`] is the straight-line baseline as scores.

use crate::geometry::{Vec2, unit};
use crate::qnet::QPolicy;
use crate::world::World;

/// A policy that scores every action of the action set (higher is better); the shield takes
/// the best-scored allowed one.
pub trait Scored {
    /// Short name (the shielded policy is called `NAME+shield`).
    fn name(&self) -> &str;
    /// Called once after the world is reset.
    fn reset(&mut self, _world: &World) {}
    /// One score per action, in action order.
    fn scores(&mut self, world: &World) -> &[f32];
    /// After `scores`: where a planner is heading and its planned path.
    fn plan(&self, _world: &World) -> Option<(Vec2, Vec<Vec2>)> {
        None
    }
    /// The Q-network policy whose values are the scores, if they are one's (for
    /// [`super::Policy::q_decision`]); `None` by default.
    fn as_q_policy(&mut self) -> Option<&mut QPolicy> {
        None
    }
}

/// The straight-line baseline as scores: minus the distance from each action's end point to
/// the destination. Behind the shield it is a non-learning collision-avoiding baseline that
/// shows what the shield alone achieves (it collects only the data on its way).
#[derive(Clone, Debug, Default)]
pub struct GoalScores {
    scores: Vec<f32>,
}

impl Scored for GoalScores {
    fn name(&self) -> &str {
        "straight"
    }
    fn scores(&mut self, world: &World) -> &[f32] {
        let uav = world.uav();
        let dt = world.config().world.dt;
        self.scores.clear();
        for a in world.actions().actions() {
            let end = uav.position + a.speed * dt * unit(uav.heading + a.rotation);
            self.scores.push(-((uav.destination - end).length() as f32));
        }
        &self.scores
    }
}
