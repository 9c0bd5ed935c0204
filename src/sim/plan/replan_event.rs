//! What the re-planner reports of a re-plan that refactorised the panel system: when, why
//! and how large ([`ReplanEvent`]).

use serde::Serialize;

/// Why the flow was re-solved with a new factorisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReplanReason {
    /// First plan of the run.
    Initial,
    /// Perception found an obstacle it had not seen.
    NewObstacle,
    /// A known contour changed shape (more of it seen, or noise).
    ShapeChanged,
    /// A contour left perception (out of view with `current-scan` memory).
    ObstacleLost,
    /// The true world was edited (an obstacle dragged).
    WorldChanged,
}

/// One re-plan with refactorisation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplanEvent {
    /// Simulated time (s).
    pub time_s: f64,
    /// Why.
    pub reason: ReplanReason,
    /// Panels in the new system.
    pub panels: usize,
    /// Wall time of assemble + factor + solve (ms); 0 when no clock was supplied.
    pub solve_ms: f64,
}
