//! Sensing (paper section V): a simulated laser scanner and the perception that turns its hits
//! into closed, inflated obstacle contours for the panel method.

pub mod laser;
pub mod perception;
pub mod spec;
pub mod tracker;

pub use laser::{Hit, LaserSpec, Ray, Scan};
pub use perception::Perception;
pub use spec::{Memory, SensorSpec};
