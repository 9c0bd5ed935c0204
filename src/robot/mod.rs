//! Robots (paper section IV): unicycle dynamics, the leader and follower controllers, and the
//! formation potential of section III.

pub mod control;
pub mod formation;
pub mod unicycle;

pub use control::{Command, safe_speed, slide, steer, steer_either_way};
pub use formation::FormationPotential;
pub use unicycle::Unicycle;
