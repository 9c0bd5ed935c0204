//! # panelnav
//!
//! Potential-flow navigation of a robot formation with a real-time panel method, after
//! *Implementation of Robot Formation Control and Navigation Using Real-Time Panel Method*:
//! a leader senses obstacles with a simulated laser, a 2-D panel method turns what it has seen
//! into a potential flow (freestream, a sink at the target, singularities on panels around
//! every obstacle), the leader rides its streamlines and the followers hold a formation with
//! flows of their own.
//!
//! ## The front door
//!
//! Load a scenario (a preset name or a JSON file), run it, read the [`Summary`]:
//!
//! ```
//! use panelnav::{Options, PlannerKind, Scenario, Simulation, Status};
//!
//! let scenario = Scenario::load("paper-fig4")?;
//! let summary = Simulation::new(scenario.clone(), Options::default())?.run()?;
//! assert_eq!(summary.status, Status::Reached);
//! // The same scene with the classic potential field stalls in front of an obstacle.
//! let apf = Simulation::new(scenario, Options::default().with_planner(PlannerKind::Apf))?.run()?;
//! assert_eq!(apf.status, Status::Stalled);
//! # Ok::<(), panelnav::Error>(())
//! ```
//!
//! A run is a pure function of scenario and seed. Step by step, [`Simulation::step`] exposes
//! the robots, the flow and the per-step log; [`panel`] is the panel method on its own (bodies
//! from any polygons, solved for any freestream, sink and circulation, evaluated anywhere).
//!
//! ## Layers
//!
//! Data flows one way, and a module imports only the layers below it:
//! [`geometry`] -> [`sensor`], [`panel`], [`robot`] -> [`sim`] -> [`session`] -> `render` ->
//! `viewer` and `web`. The renderer reads the flow and the world and never owns simulation
//! state; everything up to [`session`] is plain deterministic Rust.
//!
//! ## Features
//!
//! With `default-features = false` the library is the core above, with no GPU, window, CLI or
//! plotting crate. `render` adds the wgpu renderer (headless natively, the page's canvas in the
//! browser), `window` the native window (`panelnav::viewer`), `native` the `panelnav` command
//! line, `web` the browser entry (wasm32).

#![deny(missing_docs)]

mod error;
pub mod geometry;
pub mod panel;
#[cfg(feature = "render")]
pub mod render;
pub mod rng;
pub mod robot;
pub mod sensor;
pub mod session;
pub mod sim;
#[cfg(all(feature = "window", not(target_arch = "wasm32")))]
pub mod viewer;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod web;

pub use error::{Error, Result};
/// The vector types of every position and velocity in the API (`DVec2`), re-exported so a user
/// needs no matching `glam` version.
pub use glam;
pub use sim::{Options, PlannerKind, Scenario, Simulation, Status, Summary};

/// The Rust samples of the README and `docs/architecture.md`, run as doc tests so they stay
/// true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
#[doc = include_str!("../docs/architecture.md")]
struct DocSamples;
