//! Why a policy would take its next action, for the app's "why this move" view: its score for
//! every action, the actions the safety shield vetoes, the one it takes and, for a planner, its
//! target and planned path. Explaining never changes the policy: implementations work on a
//! copy, so a run with the view on flies exactly as one without.

use crate::actions::ActionIndex;
use crate::geometry::Vec2;

/// The next decision, explained.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Explanation {
    /// One score per action, in action order (higher is better): a network's Q values, the
    /// planner's steering scores.
    pub scores: Vec<f32>,
    /// Per action, whether the safety shield vetoes it (empty without a shield).
    pub vetoed: Vec<bool>,
    /// The action the policy takes.
    pub chosen: ActionIndex,
    /// Where a planner is heading now (its current collection point or the destination).
    pub target: Option<Vec2>,
    /// A planner's planned path to the target, from the UAV's position.
    pub path: Vec<Vec2>,
}
