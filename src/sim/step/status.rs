//! The status stage: whether the run goes on. The leader's arrival is noted here, at the end
//! of the step, and the next step's stages read it (its intents, the follower goals, the
//! measure's en-route flag).

use crate::sim::Status;
use crate::sim::followers::FollowerGoals;
use crate::sim::metrics::StallDetector;
use crate::sim::world::World;
use glam::DVec2;

/// After the leader arrives, the followers have this long to reach their goals (s).
pub const FOLLOWER_ARRIVAL_WAIT_S: f64 = 60.0;

/// The run's state after step `step_index` (time `time_s`), robots at `positions`;
/// `leader_arrived_s` is set when the leader first comes within the goal radius.
pub(crate) fn run(
    world: &World,
    goals: &FollowerGoals,
    stall: &mut StallDetector,
    positions: &[DVec2],
    leader_arrived_s: &mut Option<f64>,
    step_index: u64,
    time_s: f64,
) -> Status {
    let sc = &world.scenario;
    let leader = positions[0];
    if leader_arrived_s.is_none() && leader.distance(sc.target.0) <= sc.sim.goal_radius {
        *leader_arrived_s = Some(time_s);
    }
    if let Some(arrived) = *leader_arrived_s {
        if goals.all_home(positions) {
            return Status::Reached;
        } else if time_s - arrived >= FOLLOWER_ARRIVAL_WAIT_S - 1e-9 {
            return Status::FollowersLate;
        } else if time_s >= sc.sim.max_time - 1e-9 {
            return Status::Timeout;
        }
        return Status::Running;
    }
    if time_s >= sc.sim.max_time - 1e-9 {
        return Status::Timeout;
    }
    // Waiting for a moving obstacle to clear the target is not a stall.
    if world.has_moving_obstacles() && world.target_covered_by_moving_obstacle() {
        stall.restart();
    } else if stall.observe(step_index, time_s, leader) {
        return Status::Stalled;
    }
    Status::Running
}
