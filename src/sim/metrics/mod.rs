//! What a run measures: the running totals folded in step by step ([`MetricsAccumulator`]),
//! the stall rule ([`StallDetector`]), the per-step log ([`StepRecord`]) and the run's
//! [`Summary`] and [`Timing`].

pub mod accumulator;
pub mod stall;
pub mod step_record;
pub mod summary;
pub mod time_window;

pub use accumulator::{
    FOLLOWER_GAP_WINDOW_S, FORMATION_TRANSIENT_S, MetricsAccumulator, StepSample,
};
pub use stall::{STALL_DISTANCE_M, STALL_WINDOW_S, StallDetector};
pub use step_record::StepRecord;
pub use summary::{Summary, Timing};
pub use time_window::TimeWindow;
