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
    circulations_keeping(policy, bodies, robot, freestream, sink, arena, &[])
}

/// [`circulations`] for a robot that last used `previous` on the same bodies (ignored unless
/// it has one value per body): `auto` keeps its sides (see [`auto_circulation_keeping`]).
pub fn circulations_keeping(
    policy: CirculationPolicy,
    bodies: &[Body],
    robot: DVec2,
    freestream: DVec2,
    sink: Option<Sink>,
    arena: Option<(DVec2, DVec2)>,
    previous: &[f64],
) -> Vec<f64> {
    let previous = |k: usize| {
        if previous.len() == bodies.len() {
            previous[k]
        } else {
            0.0
        }
    };
    match policy {
        CirculationPolicy::Named(CirculationName::None) => vec![0.0; bodies.len()],
        CirculationPolicy::Fixed(g) => vec![g; bodies.len()],
        CirculationPolicy::Named(CirculationName::Auto) => bodies
            .iter()
            .enumerate()
            .map(|(k, b)| auto_circulation_keeping(b, robot, freestream, sink, arena, previous(k)))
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
    auto_circulation_keeping(body, robot, freestream, sink, arena, 0.0)
}

/// A side of a body is kept while the other detour is shorter by less than this fraction of
/// the body's width (see [`auto_circulation_keeping`]).
pub const AUTO_SIDE_HYSTERESIS: f64 = 0.25;

/// [`auto_circulation_in`] for a robot that last used circulation `previous` on this body
/// (0: none yet): while the two detours differ by less than [`AUTO_SIDE_HYSTERESIS`] of the
/// body's width it keeps the side `previous` picked. A robot pressed against a body's front,
/// on the line where the shorter side changes, would otherwise flip sides at every step and
/// go nowhere.
pub fn auto_circulation_keeping(
    body: &Body,
    robot: DVec2,
    freestream: DVec2,
    sink: Option<Sink>,
    arena: Option<(DVec2, DVec2)>,
    previous: f64,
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
        _ if previous != 0.0 && (right - left).abs() < AUTO_SIDE_HYSTERESIS * width => {
            previous > 0.0
        }
        _ => right <= left,
    };
    let sign = if go_right { 1.0 } else { -1.0 };
    // A closed side needs the full shift even when the approach line misses the body.
    let weight = if left_open != right_open { 1.0 } else { weight };
    sign * magnitude * weight
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Body {
        Body {
            name: "square".into(),
            sources: Vec::new(),
            contour: vec![
                DVec2::new(-0.2, 1.0),
                DVec2::new(0.2, 1.0),
                DVec2::new(0.2, 1.4),
                DVec2::new(-0.2, 1.4),
            ],
            interior: DVec2::new(0.0, 1.2),
        }
    }

    #[test]
    fn a_robot_near_the_dividing_line_keeps_its_side_until_the_other_is_clearly_shorter() {
        let body = square();
        let stream = DVec2::new(0.0, 1.0);
        // A hair right of the body's middle: the right detour is shorter (positive circulation).
        let right_of_middle = DVec2::new(0.01, 0.0);
        let fresh = auto_circulation_in(&body, right_of_middle, stream, None, None);
        assert!(fresh > 0.0, "{fresh}");
        // Having gone left before, it stays left there ...
        let kept = auto_circulation_keeping(&body, right_of_middle, stream, None, None, -fresh);
        assert!((kept + fresh).abs() < 1e-12, "{kept} vs {fresh}");
        // ... but not where the right side is shorter by more than the hysteresis (the two
        // detours differ by twice the offset: 0.12 m of a 0.4 m width is over a quarter).
        let well_right = DVec2::new(0.06, 0.0);
        let switched = auto_circulation_keeping(&body, well_right, stream, None, None, -fresh);
        assert!(switched > 0.0, "{switched}");
        // A wrong-length memory is ignored.
        let all = circulations_keeping(
            CirculationPolicy::default(),
            &[body],
            right_of_middle,
            stream,
            None,
            None,
            &[-1.0, -1.0],
        );
        assert!((all[0] - fresh).abs() < 1e-12);
    }
}
