//! Scenes: the built-in presets, random scene families for benchmarks and tests, the wedge
//! formation of any size, the shortest path a scene allows, and the accuracy lesson's cylinder
//! case.

pub mod cylinder_case;
pub mod presets;
pub mod random;
pub mod shortest_path;
pub mod wedge;
