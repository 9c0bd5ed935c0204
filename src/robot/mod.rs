//! Robots (paper section IV): unicycle dynamics, the leader and follower controllers, the
//! formation potential of section III, and the backup-horizon safety filter every robot's
//! command goes through ([`safety`]).

pub mod control;
pub mod formation;
pub mod safety;
pub mod unicycle;

pub use control::{Command, safe_speed, slide, steer, steer_either_way};
pub use formation::FormationPotential;
pub use unicycle::Unicycle;
