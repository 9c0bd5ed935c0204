//! Per-step log and run summary.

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

/// Summary of a run. Deterministic: a pure function of scenario, seed and planner.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Planner used by the leader (`flow` or `apf`).
    pub planner: String,
    /// Seed.
    pub seed: u64,
    /// The whole formation arrived: the leader within `goal_radius` of the target and every
    /// follower within `followers::ARRIVAL_TOLERANCE_M` (0.1 m) of its goal point (its
    /// formation slot, or its place in line where the slot is blocked), before `max_time`.
    pub reached: bool,
    /// The leader reached the goal radius.
    pub leader_reached: bool,
    /// Robots at their goal at the end of the run (the leader at the target, followers at
    /// their goal points), out of all robots.
    pub robots_reached: u32,
    /// Largest distance of any follower from its goal point over the last 10 s of the run (m;
    /// 0 without followers).
    pub max_follower_gap_m: f64,
    /// The leader stopped short of the goal.
    pub stalled: bool,
    /// Why the run ended.
    pub end_reason: String,
    /// Simulated time at the end (s).
    pub time_s: f64,
    /// Steps simulated.
    pub steps: u64,
    /// Contacts of any robot body with any true obstacle (each contact counted once).
    pub collisions: u32,
    /// Smallest gap between any robot body and any true obstacle (m).
    pub min_clearance_m: f64,
    /// Contacts between two robot bodies (each contact of a pair counted once).
    pub robot_collisions: u32,
    /// Smallest gap between two robot bodies over the run (m; -1 with a single robot).
    pub min_robot_separation_m: f64,
    /// RMS error of the formation sides from 20 s until the leader arrives (m).
    pub formation_rms_error_m: f64,
    /// Re-plans with refactorisation.
    pub replans: u32,
    /// Of which caused by newly seen obstacles.
    pub replans_new_obstacle: u32,
    /// Right-hand-side-only re-solves.
    pub rhs_solves: u32,
    /// Leader path length (m).
    pub path_length_m: f64,
    /// Largest panel count.
    pub max_panels: usize,
}

/// Wall-clock timing of a run (not deterministic, so kept out of [`Summary`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    /// Mean refactorising re-plan (ms).
    pub mean_replan_ms: f64,
    /// Slowest refactorising re-plan (ms).
    pub max_replan_ms: f64,
    /// Wall time of the whole run (ms).
    pub wall_ms: f64,
}
