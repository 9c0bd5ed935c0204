//! Built-in scenarios: the paper's experiments and teaching scenes.

use super::Scenario;
use crate::error::{Error, Result};

/// `(name, JSON text)` of every preset, the demo's default first.
pub const PRESETS: &[(&str, &str)] = &[
    ("paper-fig4", include_str!("presets/paper-fig4.json")),
    ("paper-fig3", include_str!("presets/paper-fig3.json")),
    ("corridor", include_str!("presets/corridor.json")),
    ("u-trap", include_str!("presets/u-trap.json")),
    ("cluttered", include_str!("presets/cluttered.json")),
    ("thin-wall", include_str!("presets/thin-wall.json")),
    ("narrow-gap", include_str!("presets/narrow-gap.json")),
    ("crossing", include_str!("presets/crossing.json")),
    ("moving-gate", include_str!("presets/moving-gate.json")),
    ("swarm-7", include_str!("presets/swarm-7.json")),
    ("cylinder", include_str!("presets/cylinder.json")),
    ("forest", include_str!("presets/forest.json")),
];

/// Names of all presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.0).collect()
}

/// The preset called `name`.
pub fn preset(name: &str) -> Result<Scenario> {
    let (_, text) = PRESETS.iter().find(|p| p.0 == name).ok_or_else(|| {
        Error::InvalidArgument(format!(
            "unknown preset '{name}' (known: {})",
            names().join(", ")
        ))
    })?;
    Scenario::from_json(text)
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_preset_parses() {
        for name in super::names() {
            super::preset(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}
