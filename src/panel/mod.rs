//! The real-time panel method (paper section II): bodies, elements, assembly, solve, field.
//!
//! Data flow: [`body::build_bodies`] turns obstacle shapes into counter-clockwise panelled
//! [`Body`]s; [`PanelSystem`] assembles and factorises the boundary-condition matrix once per
//! geometry; [`PanelSystem::solve`] takes the freestream, sink and circulations and returns a
//! [`Flow`] that evaluates velocity and stream function anywhere. [`Planner`] does the same for
//! a changing geometry, re-using the blocks of the bodies that did not change
//! ([`planner`]: matrix rows refilled by [`assembly`] through the kernels of [`row_kernel`],
//! GMRES in [`gmres`] on the products of [`matvec`], LU in [`dense`]); a drag re-plans on the
//! Schur complement of the moving bodies ([`schur`], couplings compressed by [`expansion`]).

pub mod accuracy;
pub mod assembly;
pub mod body;
pub mod circulation;
pub mod cluster;
pub mod dense;
pub mod direct;
pub mod elements;
pub mod expansion;
pub mod fastmath;
pub mod flow;
pub mod gmres;
pub mod hodlr;
pub mod lowrank;
pub mod matvec;
pub mod mixed;
pub mod motion;
pub mod parts;
pub mod planner;
pub mod row_kernel;
pub mod schur;
pub mod solver;
pub mod stagnation;
pub mod static_block;
pub mod streamline;
pub mod topology;

pub use body::{Body, build_bodies};
pub use circulation::{CirculationName, CirculationPolicy};
pub use flow::{Element, Flow, Sink};
pub use motion::RigidMotion;
pub use planner::{PlanStats, Planner, SolvePath};
pub use solver::{FlowConditions, Method, PanelSystem};
