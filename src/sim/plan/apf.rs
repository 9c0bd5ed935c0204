//! The classic artificial potential field (Khatib 1986) baseline for the leader.
//!
//! `v = U * unit(goal - p) + sum eta (1/rho - 1/rho0) / rho^2 * n` over bodies closer than
//! `rho0`, where `rho` is the distance to the (inflated) body and `n` points away from it.
//! It has local minima in front of obstacles that lie across the goal direction, which is the
//! point of comparing it with the flow.

use crate::geometry;
use crate::panel::Body;
use glam::DVec2;

/// Influence distance of the repulsion (m).
pub const APF_RHO0_M: f64 = 0.3;
/// Repulsion gain (m^2 * m/s).
pub const APF_ETA: f64 = 0.02;

/// Desired velocity at `p` (m/s in flow units, scaled by the caller).
pub fn velocity(p: DVec2, goal: DVec2, bodies: &[Body], attract_speed: f64) -> DVec2 {
    let mut v = (goal - p).normalize_or_zero() * attract_speed;
    for b in bodies {
        let (q, d) = geometry::closest_on_boundary(&b.contour, p);
        let inside = geometry::contains(&b.contour, p);
        let rho = if inside { 1e-3 } else { d.max(1e-3) };
        if rho < APF_RHO0_M {
            let n = if inside {
                (q - p).normalize_or_zero()
            } else {
                (p - q).normalize_or_zero()
            };
            v += n * (APF_ETA * (1.0 / rho - 1.0 / APF_RHO0_M) / (rho * rho));
        }
    }
    v
}
