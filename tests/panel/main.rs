//! The panel method on its own: accuracy against exact potential flows, moving walls, the
//! incremental planner, and the solver's residuals, invariants and robustness.
//!
//! `cargo test --test panel accuracy -- --nocapture` prints the accuracy table of every method.

mod accuracy;
mod common;
mod moving;
mod planner;
mod solver;
