//! Contracts the project keeps with its users and with itself: the library's layering, the
//! scenario format as documented, and the module map of `docs/architecture.md`.

mod layers;
mod module_map;
mod scenario_format;
