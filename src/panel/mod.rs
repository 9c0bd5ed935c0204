//! The real-time panel method (paper section II): bodies, elements, assembly, solve, field.
//!
//! Data flow: [`body::build_bodies`] turns obstacle shapes into counter-clockwise panelled
//! [`Body`]s; [`PanelSystem`] assembles and factorises the boundary-condition matrix once per
//! geometry; [`PanelSystem::solve`] takes the freestream, sink and circulations and returns a
//! [`Flow`] that evaluates velocity and stream function anywhere. [`Planner`] does the same for
//! a changing geometry, re-using the blocks of the bodies that did not change
//! ([`planner`]: matrix rows refilled by the assembly through the row kernels, GMRES on the
//! dense matrix-vector products, LU in [`dense`]; a drag re-plans on the Schur complement of
//! the moving bodies, its far couplings compressed by multipole expansions; full re-plans
//! factorise in `f32` and refine in `f64`; above a few thousand unknowns a hierarchical
//! (HODLR) factorisation replaces the dense one; those internals are `pub(crate)`).
//!
//! On its own, for any polygons and discs:
//!
//! ```
//! use panelnav::geometry::Shape;
//! use panelnav::glam::DVec2;
//! use panelnav::panel::{FlowConditions, Method, PanelSystem, Sink, build_bodies};
//!
//! let square = Shape::Polygon(vec![
//!     DVec2::new(0.0, 0.0),
//!     DVec2::new(1.0, 0.0),
//!     DVec2::new(1.0, 1.0),
//!     DVec2::new(0.0, 1.0),
//! ]);
//! let disc = Shape::Circle { center: DVec2::new(3.0, 0.5), radius: 0.4 };
//! // Panels of at most 5 cm, the shapes not inflated.
//! let bodies = build_bodies(&[("square".into(), square), ("disc".into(), disc)], 0.0, 0.05)?;
//! let system = PanelSystem::new(Method::LinearVortex, bodies)?;
//! let flow = system.solve(&FlowConditions {
//!     freestream: DVec2::X,
//!     sink: Some(Sink { position: DVec2::new(5.0, 0.5), strength: 1.0 }),
//!     circulations: vec![0.0, 0.5],
//!     wall_motions: Vec::new(),
//! })?;
//! // Velocity and stream function anywhere; no flow through the walls.
//! let (velocity, psi) = flow.eval(DVec2::new(-1.0, 0.5));
//! assert!(velocity.x > 0.0 && psi.is_finite());
//! assert!(system.relative_residual(&flow) < 1e-10);
//! # Ok::<(), panelnav::Error>(())
//! ```

pub mod accuracy;
pub(crate) mod assembly;
#[cfg(not(target_arch = "wasm32"))]
pub(crate) mod blocked_lu;
pub mod body;
pub mod circulation;
pub(crate) mod cluster;
pub mod dense;
pub(crate) mod direct;
pub mod elements;
pub(crate) mod expansion;
pub(crate) mod far_drag;
pub(crate) mod fastmath;
pub mod flow;
pub(crate) mod gmres;
pub(crate) mod hodlr;
pub(crate) mod lowrank;
pub(crate) mod matvec;
pub(crate) mod mixed;
pub mod motion;
pub mod parts;
pub mod planner;
pub(crate) mod refill;
pub(crate) mod row_kernel;
pub(crate) mod schur;
pub mod solver;
pub mod stagnation;
pub(crate) mod static_block;
pub mod streamline;
pub mod topology;
pub mod velocity_field;

pub use body::{Body, build_bodies};
pub use circulation::{CirculationName, CirculationPolicy};
pub use flow::{Element, Flow, Sink};
pub use motion::RigidMotion;
pub use planner::{PlanStats, Planner, SolvePath};
pub use solver::{FlowConditions, Method, PanelSystem};
pub use velocity_field::VelocityField;
