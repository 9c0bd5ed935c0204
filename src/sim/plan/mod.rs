//! Planning: the re-planner that keeps the leader's flow solved for what the sensing observes
//! ([`Replanner`], with its [`ReplanEvent`]s, the shape comparison that decides a
//! refactorisation and the followers' delayed flows), the per-obstacle circulation, the flow
//! probes robots steer by, the APF baseline and the leader's predicted path.

pub mod apf;
pub mod circulation_override;
pub mod flow_history;
pub mod flow_probe;
pub mod predicted_path;
pub mod replan_event;
pub mod replanner;
pub mod shape_change;

pub use flow_probe::{SLIP_DEPTH_M, flow_or_escape, flow_or_slip};
pub use replan_event::{ReplanEvent, ReplanReason};
pub use replanner::{ContourMotions, Replanner};
pub use shape_change::{REPLAN_TOLERANCE_M, compare_shapes};
