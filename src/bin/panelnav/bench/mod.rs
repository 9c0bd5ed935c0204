//! `panelnav bench`: each benchmark in the file named after it. They print tables (and JSON
//! with `--json` where it says so), time with the binary's wall clock ([`crate::wall_ms`]) and
//! compare against a baseline measured in the same run.

pub mod accuracy;
pub mod ghost;
pub mod nav;
pub mod render;
pub mod solve;
