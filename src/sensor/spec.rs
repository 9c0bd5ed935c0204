//! What configures the sensing layer: the laser scanner and the obstacle memory.

use serde::{Deserialize, Serialize};

/// What perception keeps between scans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Memory {
    /// Only what the latest scan sees (the paper's behaviour).
    CurrentScan,
    /// Everything seen so far.
    #[default]
    Accumulate,
}

/// The range noise of the paper's laser, the Hokuyo URG-04LX (its data sheet: ±10 mm to 1 m,
/// 1 % of the range beyond), taken as one standard deviation of 1 cm. The still and
/// dynamic benchmarks and every preset keep their outcomes with it (`docs/physics.md`).
pub const URG_04LX_NOISE_STD_M: f64 = 0.01;

/// Laser scanner (Hokuyo URG-04LX by default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// Give the planner every obstacle from the start (no laser).
    pub known_map: bool,
    /// Maximum range (m).
    pub range: f64,
    /// Field of view (deg).
    pub fov_deg: f64,
    /// Angular step (deg).
    pub resolution_deg: f64,
    /// Width of the cone toward the target whose rays are used (deg).
    pub cone_deg: f64,
    /// Scan once every this many steps.
    pub scan_every: u32,
    /// Standard deviation of Gaussian range noise (m); by default the URG-04LX's 1 cm
    /// ([`URG_04LX_NOISE_STD_M`]).
    pub noise_std: f64,
    /// Obstacle memory.
    pub memory: Memory,
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec {
            known_map: false,
            range: 4.0,
            fov_deg: 240.0,
            resolution_deg: 0.36,
            cone_deg: 45.0,
            scan_every: 10,
            noise_std: URG_04LX_NOISE_STD_M,
            memory: Memory::default(),
        }
    }
}
