//! Robots (paper section IV): unicycle dynamics, the leader and follower controllers, the
//! formation potential of section III, and the backup-horizon safety filter every robot's
//! command goes through ([`safety`]).

pub mod control;
pub mod formation;
pub mod heading_rate;
pub mod safety;
pub mod unicycle;

pub use control::{Command, safe_speed, slide, steer, steer_either_way, steer_turning};
pub use formation::FormationPotential;
pub use heading_rate::HeadingRate;
pub use unicycle::Unicycle;
