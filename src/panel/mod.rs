//! The real-time panel method (paper section II): bodies, elements, assembly, solve, field.
//!
//! Data flow: [`body::build_bodies`] turns obstacle shapes into counter-clockwise panelled
//! [`Body`]s; [`PanelSystem`] assembles and factorises the boundary-condition matrix once per
//! geometry; [`PanelSystem::solve`] takes the freestream, sink and circulations and returns a
//! [`Flow`] that evaluates velocity and stream function anywhere. [`Planner`] does the same for
//! a changing geometry, re-using the blocks of the bodies that did not change
//! ([`planner`]: matrix rows refilled by the assembly through the row kernels, GMRES on the
//! dense matrix-vector products, LU in [`dense`]; those internals are `pub(crate)`).

pub mod accuracy;
pub(crate) mod assembly;
pub mod body;
pub mod circulation;
pub mod dense;
pub mod elements;
pub(crate) mod fastmath;
pub mod flow;
pub(crate) mod gmres;
pub(crate) mod matvec;
pub mod motion;
pub mod parts;
pub mod planner;
pub(crate) mod row_kernel;
pub mod solver;
pub mod stagnation;
pub mod streamline;
pub mod topology;

pub use body::{Body, build_bodies};
pub use circulation::{CirculationName, CirculationPolicy};
pub use flow::{Element, Flow, Sink};
pub use motion::RigidMotion;
pub use planner::{PlanStats, Planner, SolvePath};
pub use solver::{FlowConditions, Method, PanelSystem};
