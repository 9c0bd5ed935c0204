//! One step of the simulation, stage by stage ([`Stage`]), over one per-step context
//! ([`context::StepContext`]: what the stages read, gathered once at the step's start):
//!
//! 1. [`context`]: positions, the followers' delayed flow, the walls' motion, the evasions and
//!    the guard's contacts;
//! 2. [`intents`]: what each robot wants (the leader's planner, the followers' law with their
//!    own-flow solves);
//! 3. [`guard`]: the proximity guard and the steering law turn intents into commands (a pure
//!    function; a filter of the commands would go right after it);
//! 4. [`integrate`]: unicycle dynamics and the obstacles' motion;
//! 5. [`replan`]: sense (when a scan is due) and re-plan;
//! 6. [`goals`]: the followers' goals for the leader's new pose;
//! 7. [`measure`]: the metrics and the per-step log;
//! 8. [`status`]: arrival, stall, time-out.
//!
//! [`Simulation::step`](super::Simulation::step) runs them in that order and times each with
//! the caller's clock ([`StageTimes`]).

pub(crate) mod context;
pub(crate) mod goals;
pub(crate) mod guard;
pub(crate) mod integrate;
pub(crate) mod intents;
pub(crate) mod measure;
pub(crate) mod replan;
pub mod stage;
pub(crate) mod status;

pub use guard::GUARD_MIN_CLEARANCE_M;
pub use stage::{Stage, StageTimes};
pub use status::FOLLOWER_ARRIVAL_WAIT_S;
