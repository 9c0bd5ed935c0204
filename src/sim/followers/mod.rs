//! Followers: where each one should be (its formation slot, or a place in line behind the
//! leader where the slot is blocked), and the slot-flow law that takes it there around
//! obstacles.
//!
//! The paper's follower law (eq. 20) is the leader's flow plus the gradient of the formation
//! potential. When the leader is on the far side of a wall that gradient pulls the follower
//! into the wall: the local minimum the flow planner exists to avoid comes back. The slot-flow
//! law gives every follower a potential flow of its own, around the same bodies, whose sink
//! sits at the follower's goal point; a potential flow with a sink has no local minimum in
//! the fluid, so no wall can hold a follower. The panel factorisation is shared with the
//! leader, so each follower costs one right-hand-side solve. Near its goal point the follower
//! switches smoothly to tracking: the leader's velocity plus a proportional pull to the point,
//! plus the formation-potential gradient (eq. 20's second term) while it is in formation.
//!
//! Here (one file each): where each follower heads ([`Goal`], from its slots and kept step by
//! step by the follower goals), the laws that take it there, its own flow, the other robots in
//! that flow (the crowd) and its sight of the leader.

pub(crate) mod crowd;
mod goal;
pub(crate) mod goals;
pub(crate) mod law;
pub(crate) mod own_flow;
pub(crate) mod sight;
pub(crate) mod slots;

pub use goal::Goal;
pub use goals::ARRIVAL_TOLERANCE_M;
pub(crate) use goals::{FollowerGoals, FrameTurn};
pub(crate) use law::{LawInput, follower_velocity};
