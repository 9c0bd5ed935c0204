//! The deterministic simulation (paper sections III-VI), stepped at a fixed `dt`.
//!
//! A [`Simulation`] (`sim/simulation.rs`) is assembled from parts that each live in the module named
//! after them:
//! - [`world`]: the true world, the scenario as edited, the obstacles' motion and the robots'
//!   evasion of moving obstacles;
//! - the robots' [`Sensing`](crate::sensor::Sensing) (laser, perception, tracker), which turns
//!   the world into an [`Observation`](crate::sensor::Observation);
//! - [`plan`]: the re-planner that keeps the leader's flow solved for what
//!   was observed, the flow probes, the APF baseline, the predicted path;
//! - [`followers`]: the followers' goals and slots, their laws and own flows;
//! - [`metrics`]: the running totals, the stall rule, the log and the [`Summary`];
//! - [`scenes`]: random scene families, wedges, shortest paths, the accuracy lesson's case.
//!
//! One [`Simulation::step`] runs its stages ([`Stage`], one file each in `sim/step/`) in order
//! over one per-step context: intents, guard and steer, integrate, sense and re-plan, follower
//! goals, measure, status.
//! The scenario format and the built-in presets are [`scenario`]'s.
//!
//! ```
//! use panelnav::{Options, Scenario, Simulation, Status};
//! let summary = Simulation::new(Scenario::load("corridor")?, Options::default())?.run()?;
//! assert_eq!(summary.status, Status::Reached);
//! # Ok::<(), panelnav::Error>(())
//! ```

pub mod followers;
pub mod metrics;
mod options;
pub mod plan;
pub mod scenario;
pub mod scenes;
mod simulation;
mod status;
pub(crate) mod step;
pub mod world;

pub use followers::Goal;
pub use metrics::{StepRecord, Summary, Timing};
pub use options::{Clock, Options, PlannerKind};
pub use plan::{
    CirculationReadout, ReplanEvent, ReplanReason, SLIP_DEPTH_M, flow_or_escape, flow_or_slip,
};
pub use scenario::Scenario;
pub use scenario::presets;
pub use scenes::{cylinder_case, random, shortest_path, wedge};
pub use simulation::Simulation;
pub use status::Status;
pub use step::{FOLLOWER_ARRIVAL_WAIT_S, GUARD_MIN_CLEARANCE_M, Stage, StageTimes};
pub use world::World;
