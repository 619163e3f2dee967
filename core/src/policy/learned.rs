//! The learned policy ([`QPolicy`], the network and its policy file are [`crate::qnet`]'s) as a
//! [`Policy`] and as a [`Scored`] policy for the shield: observe, standardise, forward, argmax.

use crate::actions::ActionIndex;
use crate::config::ObservationLayout;
use crate::policy::planner::team::node_owners;
use crate::policy::{Explanation, Policy, Scored};
use crate::qnet::{QPolicy, argmax};
use crate::world::World;

impl Policy for QPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    /// A policy of layout `team` learns its member's share of the nodes at take-off (the team
    /// planner's split, [`node_owners`]); any other layout has nothing to prepare.
    fn reset(&mut self, world: &World) {
        let owners = if self.env.sensing.layout == ObservationLayout::Team {
            node_owners(world)
        } else {
            None
        };
        self.observer.set_owners(owners);
    }

    fn act(&mut self, world: &World) -> ActionIndex {
        argmax(self.evaluate(world))
    }

    fn q_decision(&mut self) -> Option<&mut QPolicy> {
        Some(self)
    }

    fn act_on_q(&mut self, _world: &World, q: &[f32]) -> ActionIndex {
        self.act_on(q)
    }

    fn explain(&self, world: &World) -> Option<Explanation> {
        let scores = self.clone().evaluate(world).to_vec();
        Some(Explanation {
            chosen: argmax(&scores),
            scores,
            ..Default::default()
        })
    }
}

impl Scored for QPolicy {
    fn name(&self) -> &str {
        Policy::name(self)
    }
    fn reset(&mut self, world: &World) {
        Policy::reset(self, world);
    }
    fn scores(&mut self, world: &World) -> &[f32] {
        self.evaluate(world)
    }
    fn as_q_policy(&mut self) -> Option<&mut QPolicy> {
        Some(self)
    }
}
