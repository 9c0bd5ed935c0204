//! Planning: the re-planner that keeps the leader's flow solved for what the sensing observes
//! (with its [`ReplanEvent`]s, the shape comparison that decides a refactorisation and the
//! followers' delayed flows), the per-obstacle circulation, the flow probes robots steer by,
//! the APF baseline ([`apf`]) and the leader's predicted path.

pub mod apf;
pub(crate) mod circulation_override;
pub(crate) mod flow_history;
pub(crate) mod flow_probe;
pub(crate) mod predicted_path;
mod replan_event;
pub(crate) mod replanner;
pub(crate) mod shape_change;

pub use circulation_override::{CirculationReadout, SENSED_MATCH_M};
pub use flow_probe::{SLIP_DEPTH_M, flow_or_escape, flow_or_slip};
pub use predicted_path::PREDICTED_MAX_LENGTH_M;
pub use replan_event::{ReplanEvent, ReplanReason};
pub(crate) use replanner::{ContourMotions, Replanner};
pub use shape_change::REPLAN_TOLERANCE_M;
