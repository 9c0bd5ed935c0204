//! # panelnav
//!
//! Potential-flow navigation of a robot formation with a real-time panel method, after
//! *Implementation of Robot Formation Control and Navigation Using Real-Time Panel Method*.
//!
//! Data flows one way:
//! scenario ([`sim::scenario`]) -> laser ([`sensor::laser`]) -> perception ([`sensor::perception`])
//! -> panel method ([`panel`]) -> control ([`robot`]) -> dynamics -> metrics ([`sim`]);
//! the renderer ([`render`]) reads the flow and the world and never owns simulation state.
//! Everything above the renderer is plain deterministic Rust.
//!
//! Features: the core above builds with `--no-default-features` (no wgpu, winit or web-sys);
//! `render` adds the wgpu renderer, `native` the CLI, window and plots, `web` the browser entry.

pub mod error;
pub mod geometry;
pub mod panel;
#[cfg(all(feature = "native", not(target_arch = "wasm32")))]
pub mod plot;
pub mod rng;

pub use error::{Error, Result};
#[cfg(feature = "render")]
pub mod render;
pub mod robot;
pub mod sensor;
pub mod session;
pub mod sim;
#[cfg(all(feature = "native", not(target_arch = "wasm32")))]
pub mod viewer;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod web;
