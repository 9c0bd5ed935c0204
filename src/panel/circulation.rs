//! Per-body circulation: the free parameter a closed body's potential flow leaves open.
//!
//! Without circulation every body has a front stagnation point on the dividing streamline, and
//! a robot that starts on that streamline (the leader does, since the freestream points from it
//! to the target) drives into it and stalls: the stagnation-point problem of Kim and Khosla.
//! The `auto` rule moves that stagnation point off the robot's approach line.

use super::body::Body;
use super::flow::{Flow, Sink};
use crate::geometry::perp;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// How each body's net circulation is chosen (scenario key `flow.circulation`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CirculationPolicy {
    /// Zero net circulation on every body (`"none"`) or the `auto` rule (`"auto"`).
    Named(CirculationName),
    /// The same prescribed circulation (m^2/s, counter-clockwise positive) on every body.
    Fixed(f64),
}

impl Default for CirculationPolicy {
    fn default() -> Self {
        CirculationPolicy::Named(CirculationName::Auto)
    }
}

/// Named circulation policies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CirculationName {
    /// Zero net circulation.
    None,
    /// Stagnation point moved off the approach line (see [`auto_circulation`]).
    Auto,
}

/// Angle (rad) by which the `auto` rule moves the front stagnation point off the approach line.
pub const AUTO_STAGNATION_SHIFT_RAD: f64 = 35.0 * std::f64::consts::PI / 180.0;

/// The circulation of each body under `policy`, for a robot at `robot` heading along the
/// freestream. With `arena` (`(min, max)` corners), `auto` never sends the flow round the
/// side of a body that reaches past the arena's boundary (a spur from a wall): there is no
/// way round there.
pub fn circulations(
    policy: CirculationPolicy,
    bodies: &[Body],
    robot: DVec2,
    freestream: DVec2,
    sink: Option<Sink>,
    arena: Option<(DVec2, DVec2)>,
) -> Vec<f64> {
    match policy {
        CirculationPolicy::Named(CirculationName::None) => vec![0.0; bodies.len()],
        CirculationPolicy::Fixed(g) => vec![g; bodies.len()],
        CirculationPolicy::Named(CirculationName::Auto) => bodies
            .iter()
            .map(|b| auto_circulation_in(b, robot, freestream, sink, arena))
            .collect(),
    }
}

/// The `auto` rule for one body.
///
/// Let `d` be the local flow direction (freestream + sink at the body) and the approach line the
/// line through the robot along `d`. The body's extents to the left (`l`) and right (`r`) of that
/// line are the two detours. The circulation sends the flow round the shorter side: on a cylinder
/// of radius `R` in a stream `U`, circulation `G` moves the stagnation points by `asin(G / 4 pi U R)`,
/// so `|G| = 4 pi U R_eff sin(shift)` with `R_eff = (l + r) / 2` and shift
/// [`AUTO_STAGNATION_SHIFT_RAD`]. It fades linearly to zero as the line misses the body by more
/// than one body width, and is zero for bodies behind the robot.
pub fn auto_circulation(body: &Body, robot: DVec2, freestream: DVec2, sink: Option<Sink>) -> f64 {
    auto_circulation_in(body, robot, freestream, sink, None)
}

/// [`auto_circulation`] in an arena `(min, max)`: a detour whose side of the body reaches past
/// the boundary is closed, so the flow goes round the other side.
pub fn auto_circulation_in(
    body: &Body,
    robot: DVec2,
    freestream: DVec2,
    sink: Option<Sink>,
    arena: Option<(DVec2, DVec2)>,
) -> f64 {
    let local = Flow::free(freestream, sink).external(body.interior).0;
    let speed = local.length();
    if speed < 1e-12 {
        return 0.0;
    }
    let d = local / speed;
    let side = perp(d);
    let mut left = f64::NEG_INFINITY;
    let mut right = f64::NEG_INFINITY;
    let mut ahead = f64::NEG_INFINITY;
    for &p in &body.contour {
        let w = p - robot;
        left = left.max(w.dot(side));
        right = right.max(-w.dot(side));
        ahead = ahead.max(w.dot(d));
    }
    if ahead <= 0.0 {
        return 0.0;
    }
    let width = left + right;
    if width <= 0.0 {
        return 0.0;
    }
    let outside = |p: DVec2| {
        arena.is_some_and(|(lo, hi)| p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y)
    };
    // The side of the body (seen along the flow) where it reaches past the boundary: where
    // the part outside the arena lies relative to the body's interior point.
    let (mut beyond, mut count) = (DVec2::ZERO, 0usize);
    for &p in body.contour.iter().filter(|&&p| outside(p)) {
        beyond += p;
        count += 1;
    }
    let (left_open, right_open) = if count == 0 {
        (true, true)
    } else {
        let lean = (beyond / count as f64 - body.interior).dot(side);
        (lean < 0.0, lean >= 0.0)
    };
    let miss = (-left).max(-right).max(0.0);
    let weight = (1.0 - miss / width).clamp(0.0, 1.0);
    let magnitude =
        4.0 * std::f64::consts::PI * speed * 0.5 * width * AUTO_STAGNATION_SHIFT_RAD.sin();
    // Counter-clockwise circulation speeds the flow on the right of `d`: use it when the right
    // detour is the shorter one.
    let go_right = match (left_open, right_open) {
        (true, false) => false,
        (false, true) => true,
        _ => right <= left,
    };
    let sign = if go_right { 1.0 } else { -1.0 };
    // A closed side needs the full shift even when the approach line misses the body.
    let weight = if left_open != right_open { 1.0 } else { weight };
    sign * magnitude * weight
}
