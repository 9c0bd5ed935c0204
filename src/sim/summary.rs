//! What a run reports: its [`Summary`] and re-plan [`Timing`].

use super::metrics::{ReplanReason, Summary, Timing};
use super::{Simulation, Status};

impl Simulation {
    /// Summary of the run so far.
    pub fn summary(&self) -> Summary {
        let end_reason = match self.status {
            Status::Running => "running",
            Status::Reached => "the whole formation reached the goal",
            Status::Stalled => "the leader stalled (moved < 2 cm in 20 s)",
            Status::FollowersLate => {
                "the leader reached the goal; a follower was not at its slot 60 s later"
            }
            Status::Timeout => "max_time reached",
        };
        Summary {
            scenario: self.world.scenario.name.clone(),
            planner: self.planner_kind.name().into(),
            seed: self.world.scenario.sim.seed,
            reached: self.status == Status::Reached,
            leader_reached: self.leader_arrived_s.is_some(),
            robots_reached: self.robots_at_goal(),
            max_follower_gap_m: self.totals.max_follower_gap_m(),
            stalled: self.status == Status::Stalled,
            end_reason: end_reason.into(),
            time_s: self.time_s,
            steps: self.step_index,
            collisions: self.totals.collisions(),
            robot_collisions: self.totals.robot_collisions(),
            min_robot_separation_m: self.totals.min_robot_separation_m().unwrap_or(-1.0),
            min_clearance_m: self.totals.min_clearance_m().unwrap_or(-1.0),
            formation_rms_error_m: self.totals.formation_rms_error_m(),
            replans: self.events.len() as u32,
            replans_new_obstacle: self
                .events
                .iter()
                .filter(|e| {
                    matches!(e.reason, ReplanReason::NewObstacle | ReplanReason::Initial)
                        && e.panels > 0
                })
                .count() as u32,
            rhs_solves: self.replanner.rhs_solves(),
            path_length_m: self.totals.path_length_m(),
            max_panels: self.replanner.max_panels(),
        }
    }

    /// Re-plan timing so far.
    pub fn timing(&self, wall_ms: f64) -> Timing {
        let n = self.events.len().max(1) as f64;
        Timing {
            mean_replan_ms: self.events.iter().map(|e| e.solve_ms).sum::<f64>() / n,
            max_replan_ms: self.events.iter().map(|e| e.solve_ms).fold(0.0, f64::max),
            wall_ms,
        }
    }

    /// Robots at their goal now: the leader within the goal radius, followers within
    /// [`followers::ARRIVAL_TOLERANCE_M`] of their goal points.
    fn robots_at_goal(&self) -> u32 {
        let sc = &self.world.scenario;
        let leader_home =
            self.world.robots[0].position.distance(sc.target.0) <= sc.sim.goal_radius + 1e-9;
        u32::from(leader_home) + self.goals.followers_home(&self.world.positions()) as u32
    }
}
