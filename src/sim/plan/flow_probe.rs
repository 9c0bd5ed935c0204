//! Reading a robot's flow velocity where the flow may be meaningless: inside a body (a contour
//! that grew or moved over the robot) the probes give a way out instead.

use crate::geometry;
use crate::panel::Flow;
use glam::DVec2;

/// Flow velocity at `p` (the raw potential flow, as drawn), or, when `p` lies inside a body
/// (the flow is meaningless there), a unit push straight out through the nearest boundary point.
pub fn flow_or_escape(flow: &Flow, p: DVec2) -> DVec2 {
    match flow.body_at(p) {
        None => flow.velocity(p),
        Some(b) => {
            let (q, _) = geometry::closest_on_boundary(&flow.bodies[b].contour, p);
            (q - p).normalize_or_zero()
        }
    }
}

/// Below this depth inside a body [`flow_or_slip`] keeps the flow's tangential motion (m).
pub const SLIP_DEPTH_M: f64 = 0.03;

/// Like [`flow_or_escape`], but just inside a body (a moving or freshly grown contour closing
/// over the robot) the robot keeps going the way the flow runs along the wall, leaning out:
/// the flow at the nearest boundary point plus an outward push. A plain push out would turn a
/// robot that rides the wall round at every step it crosses the contour, and it would chatter
/// on the contour instead of getting past. Deeper than [`SLIP_DEPTH_M`] it is the plain push.
pub fn flow_or_slip(flow: &Flow, p: DVec2) -> DVec2 {
    let Some(b) = flow.body_at(p) else {
        return flow.velocity(p);
    };
    let (q, depth) = geometry::closest_on_boundary(&flow.bodies[b].contour, p);
    let out = (q - p).normalize_or_zero();
    if depth >= SLIP_DEPTH_M || out == DVec2::ZERO {
        return out;
    }
    let along = flow.velocity(q + out * 1e-3);
    let along = along - out * along.dot(out);
    along + out * along.length().max(1.0)
}
