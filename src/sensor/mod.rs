//! Sensing (paper section V): a simulated laser scanner, the perception that turns its hits
//! into closed, inflated obstacle contours for the panel method, the tracker that estimates how
//! seen obstacles move, the robots' short-range proximity ring and guard, and the [`Sensing`]
//! part that runs them all each scan and reports an [`Observation`].
//!
//! This layer reads only geometry: the simulation hands it what the sensors can reach of the
//! true world ([`Surroundings`]).

pub mod guard;
pub mod laser;
pub mod observation;
pub mod perception;
pub mod proximity;
pub mod registration;
pub mod sensing;
pub mod spec;
#[cfg(test)]
mod test_hits;
pub mod tracker;

pub use laser::{Hit, LaserSpec, Ray, Scan};
pub use observation::{ContourSource, Observation, Surroundings};
pub use perception::Perception;
pub use sensing::{Sensing, TRACK_CLUSTER_GAP_M};
pub use spec::{Memory, SensorSpec};
pub use tracker::TrackedMotion;
