//! Scenes made from scenarios: random scene families for benchmarks and tests, the wedge
//! formation of any size, the shortest path a scene allows, and the accuracy lesson's cylinder
//! case. (The built-in presets are the scenario's: [`crate::sim::presets`].)

pub mod cylinder_case;
pub mod random;
pub mod shortest_path;
pub mod wedge;
