//! `uav-core`: the world of Wang et al. (IEEE IoT Journal 2022), "Learning-Based UAV Path
//! Planning for Data Collection with Integrated Collision Avoidance", as `../shared/SPEC.md`
//! fixes it.
//!
//! A typical UAV flies from a departure area to a landing area, collects data from ground IoT
//! nodes over a TDMA link, and must not touch the other UAVs, which move by ORCA and never
//! communicate. The crate is pure: no IO, no clock, no threads; every random draw comes from a
//! seeded [`rng::WorldRng`] passed in or owned by the [`world::World`]. The same code runs
//! natively (trainer, CLI) and in `wasm32-unknown-unknown` (the browser app) and gives
//! bit-identical results on both (transcendental functions come from `libm`).
//!
//! Map of the crate:
//! - [`config`]: one serde config per concern, `Default` = SPEC values.
//! - [`geometry`]: vectors, rectangles, polygons, closest approach, ray casts.
//! - [`radio`]: path loss, antenna gain, SNR, rate, TDMA scheduling, link indicator.
//! - [`orca`]: a port of RVO2 (agents and static polygon obstacles).
//! - [`roadmap`]: the other UAVs' visibility roadmap around the no-fly zones.
//! - [`actions`]: the kinematically permissible action set.
//! - [`world`]: reset from a scenario, `step(action) -> StepOutcome`.
//! - [`lookahead`]: each action's next step: zone entry and clearance to the sensed UAVs.
//! - [`observation`]: the parameterised state of III-B (`paper` and `mapped` layouts).
//! - [`reward`]: the six reward terms and the optional progress term.
//! - [`scenario`]: the JSON scenario format (version 1) and the random generator.
//! - [`trajectory`]: the trajectory file and rollouts.
//! - [`lockstep`]: many missions flown side by side, one batched forward pass a step.
//! - [`policy`]: the policy trait, the policies that need no learning, the safety shield
//!   ([`shield`]) and the choice of what flies.
//! - [`qnet`]: the D3QN network's inference and the policy file format.
//! - [`metrics`]: SR / DR / DSR / CR / mission time aggregation and Wilson intervals.

pub mod actions;
pub mod bound;
pub mod clip;
pub mod config;
pub mod decisions;
pub mod digest;
pub mod geometry;
pub mod lockstep;
pub mod lookahead;
pub mod metrics;
pub mod observation;
pub mod orca;
pub mod policy;
pub mod qnet;
pub mod radio;
pub mod reward;
pub mod rng;
pub mod roadmap;
pub mod scenario;
pub mod scratch;
pub mod trajectory;
pub mod world;

pub use config::{EnvConfig, Setting};
pub use geometry::Vec2;
/// The safety shield ([`policy::shield`]), a policy wrapper, at the crate's top level.
pub use policy::shield;
pub use scenario::{Scenario, ScenarioError};
pub use world::{StepOutcome, World};
