//! The follower-goals stage: each follower's goal for the leader's new pose (its slot, or its
//! place in line where the slot is blocked); once the leader waits at the target, followers
//! may trade slots and the formation frame turns toward them.

use crate::panel::Body;
use crate::sim::followers::{FollowerGoals, FrameTurn};
use crate::sim::world::World;
use glam::DVec2;

/// Update `goals` for `world` after the step (robot `positions`), the leader's `trail` and the
/// planning `bodies`, at `time_s`.
pub(crate) fn run(
    goals: &mut FollowerGoals,
    world: &World,
    positions: &[DVec2],
    trail: &[DVec2],
    bodies: &[Body],
    time_s: f64,
    leader_arrived: bool,
) {
    if leader_arrived {
        goals.trade_slots(world, positions, time_s);
    }
    let turn = if leader_arrived {
        FrameTurn::TowardFollowers
    } else {
        FrameTurn::LeaderHeading
    };
    goals.update(world, positions, trail, bodies, time_s, turn);
}
