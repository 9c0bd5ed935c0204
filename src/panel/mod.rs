//! The real-time panel method (paper section II): bodies, elements, assembly, solve, field.
//!
//! Data flow: [`body::build_bodies`] turns obstacle shapes into counter-clockwise panelled
//! [`Body`]s; [`PanelSystem`] assembles and factorises the boundary-condition matrix once per
//! geometry; [`PanelSystem::solve`] takes the freestream, sink and circulations and returns a
//! [`Flow`] that evaluates velocity and stream function anywhere.

pub mod body;
pub mod circulation;
pub mod elements;
pub mod flow;
pub mod solver;
pub mod streamline;

pub use body::{Body, Shape, build_bodies};
pub use circulation::{CirculationName, CirculationPolicy};
pub use flow::{Element, Flow, Sink};
pub use solver::{FlowConditions, Method, PanelSystem, Planner};
