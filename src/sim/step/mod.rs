//! One step of the simulation, stage by stage ([`Stage`]), over one per-step context
//! ([`context::StepContext`]: what the stages read, gathered once at the step's start):
//!
//! 1. [`context`]: positions, the followers' delayed flow, the walls' motion, the evasions and
//!    the guard's contacts;
//! 2. [`intents`]: what each robot wants (the leader's planner, the followers' law with their
//!    own-flow solves);
//! 3. [`guard`]: the proximity guard and the steering law turn intents into commands (a pure
//!    function);
//! 4. [`safety`]: the backup-horizon safety filter changes each command as little as keeps
//!    it safe (`docs/safety.md`);
//! 5. [`integrate`]: unicycle dynamics and the obstacles' motion;
//! 6. [`replan`]: sense (when a scan is due) and re-plan;
//! 7. [`goals`]: the followers' goals for the leader's new pose;
//! 8. [`measure`]: the metrics and the per-step log;
//! 9. [`status`]: arrival, stall, time-out.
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
pub(crate) mod safety;
pub mod stage;
pub(crate) mod status;

pub use guard::GUARD_MIN_CLEARANCE_M;
pub use stage::{Stage, StageTimes};
pub use status::FOLLOWER_ARRIVAL_WAIT_S;
