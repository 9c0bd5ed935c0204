//! What a run measures: the running totals folded in step by step, the stall rule, the
//! per-step log ([`StepRecord`]) and the run's [`Summary`] and [`Timing`].

pub(crate) mod accumulator;
pub(crate) mod stall;
mod step_record;
mod summary;
pub(crate) mod time_window;

pub use accumulator::{
    AT_FAULT_SPEED_MPS, FOLLOWER_GAP_WINDOW_S, FORMATION_TRANSIENT_S, contact_at_fault,
};
pub(crate) use accumulator::{MetricsAccumulator, StepSample};
pub(crate) use stall::StallDetector;
pub use stall::{STALL_DISTANCE_M, STALL_WINDOW_S};
pub use step_record::StepRecord;
pub use summary::{Summary, Timing};
