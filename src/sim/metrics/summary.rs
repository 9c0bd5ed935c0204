//! What a run reports: its [`Summary`] (deterministic) and its wall-clock [`Timing`] (not).

use crate::sim::{PlannerKind, Status};
use serde::{Serialize, Serializer};

/// Summary of a run. Deterministic: a pure function of scenario, seed and planner.
///
/// Its JSON (`panelnav sim --json`) has the keys `scenario, planner, seed, reached,
/// leader_reached, robots_reached, max_follower_gap_m, stalled, end_reason, time_s, steps,
/// collisions, min_clearance_m, robot_collisions, min_robot_separation_m, collisions_at_fault,
/// passive_collisions, formation_rms_error_m, replans, replans_new_obstacle, rhs_solves, path_length_m,
/// max_panels, formation_rms_in_slots_m`, in that order: `reached`, `stalled` and `end_reason` spell out [`Summary::status`].
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Planner used by the leader.
    pub planner: PlannerKind,
    /// Seed.
    pub seed: u64,
    /// How the run ended ([`Status::Running`] while it goes on).
    pub status: Status,
    /// The leader reached the goal radius.
    pub leader_reached: bool,
    /// Robots at their goal at the end of the run (the leader at the target, followers at
    /// their goal points), out of all robots.
    pub robots_reached: u32,
    /// Largest distance of any follower from its goal point over the last 10 s of the run (m;
    /// 0 without followers).
    pub max_follower_gap_m: f64,
    /// Simulated time at the end (s).
    pub time_s: f64,
    /// Steps simulated.
    pub steps: u64,
    /// Contacts of any robot body with any true obstacle (each contact counted once).
    pub collisions: u32,
    /// Smallest gap between any robot body and any true obstacle (m; -1 without obstacles).
    pub min_clearance_m: f64,
    /// Contacts between two robot bodies (each contact of a pair counted once).
    pub robot_collisions: u32,
    /// Smallest gap between two robot bodies over the run (m; -1 with a single robot).
    pub min_robot_separation_m: f64,
    /// Contacts of either kind (of `collisions` and `robot_collisions`) that began while the
    /// robot's own velocity pointed into the surface it touched (for two robots: either's
    /// into the other), faster than
    /// [`AT_FAULT_SPEED_MPS`](crate::sim::metrics::AT_FAULT_SPEED_MPS).
    pub collisions_at_fault: u32,
    /// The rest of the contacts: the robot stood, slid along the surface or drove away from
    /// it when a moving surface (or robot) reached it. `collisions_at_fault +
    /// passive_collisions = collisions + robot_collisions`.
    pub passive_collisions: u32,
    /// RMS error of the formation sides from 20 s until the leader arrives (m).
    pub formation_rms_error_m: f64,
    /// The same over only the sides whose two robots both hold the formation (the leader, or
    /// followers heading for their slots, not standing in line where a slot is blocked) (m;
    /// 0 where no side was held).
    pub formation_rms_in_slots_m: f64,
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

impl Summary {
    /// The whole formation arrived: the leader within `goal_radius` of the target and every
    /// follower within [`ARRIVAL_TOLERANCE_M`](crate::sim::followers::ARRIVAL_TOLERANCE_M)
    /// (0.1 m) of its goal point (its formation slot, or its place in line where the slot is
    /// blocked), before `max_time`.
    pub fn reached(&self) -> bool {
        self.status == Status::Reached
    }

    /// The leader stopped short of the goal.
    pub fn stalled(&self) -> bool {
        self.status == Status::Stalled
    }

    /// Why the run ended, in words.
    pub fn end_reason(&self) -> &'static str {
        self.status.end_reason()
    }
}

/// The summary as `panelnav sim --json` prints it: the keys of old, in their order.
#[derive(Serialize)]
struct SummaryJson<'a> {
    scenario: &'a str,
    planner: &'static str,
    seed: u64,
    reached: bool,
    leader_reached: bool,
    robots_reached: u32,
    max_follower_gap_m: f64,
    stalled: bool,
    end_reason: &'static str,
    time_s: f64,
    steps: u64,
    collisions: u32,
    min_clearance_m: f64,
    robot_collisions: u32,
    min_robot_separation_m: f64,
    collisions_at_fault: u32,
    passive_collisions: u32,
    formation_rms_error_m: f64,
    replans: u32,
    replans_new_obstacle: u32,
    rhs_solves: u32,
    path_length_m: f64,
    max_panels: usize,
    formation_rms_in_slots_m: f64,
}

impl Serialize for Summary {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        SummaryJson {
            scenario: &self.scenario,
            planner: self.planner.name(),
            seed: self.seed,
            reached: self.reached(),
            leader_reached: self.leader_reached,
            robots_reached: self.robots_reached,
            max_follower_gap_m: self.max_follower_gap_m,
            stalled: self.stalled(),
            end_reason: self.end_reason(),
            time_s: self.time_s,
            steps: self.steps,
            collisions: self.collisions,
            min_clearance_m: self.min_clearance_m,
            robot_collisions: self.robot_collisions,
            min_robot_separation_m: self.min_robot_separation_m,
            collisions_at_fault: self.collisions_at_fault,
            passive_collisions: self.passive_collisions,
            formation_rms_error_m: self.formation_rms_error_m,
            replans: self.replans,
            replans_new_obstacle: self.replans_new_obstacle,
            rhs_solves: self.rhs_solves,
            path_length_m: self.path_length_m,
            max_panels: self.max_panels,
            formation_rms_in_slots_m: self.formation_rms_in_slots_m,
        }
        .serialize(serializer)
    }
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
