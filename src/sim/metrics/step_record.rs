//! One step of a recorded run's log ([`StepRecord`]): the poses, commands, formation sides and
//! clearance after the step.

use serde::Serialize;

/// One step of the log.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepRecord {
    /// Simulated time (s).
    pub time_s: f64,
    /// `[x, y, theta]` of each robot.
    pub poses: Vec<[f64; 3]>,
    /// `[v, w]` command of each robot.
    pub commands: Vec<[f64; 2]>,
    /// Current length of each formation pair (m), in `formation.distances` order.
    pub distances_m: Vec<f64>,
    /// Smallest gap between any robot body and any true obstacle (m).
    pub clearance_m: f64,
    /// A refactorising re-plan happened this step.
    pub replanned: bool,
}
