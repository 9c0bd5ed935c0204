//! A follower's sight of the leader: whether a body lies between them ([`sight_blocked`]),
//! and how far the line of sight runs inside bodies, measured exactly, so the weight of its
//! own flow can rise smoothly as a body comes between them ([`sight_weight`]). A switch at the
//! blocking length alone flips a follower that rides the edge of a body between two commands
//! every step, and it chatters on the spot.

use super::law::flow_weight;
use crate::geometry;
use crate::panel::Body;
use glam::DVec2;

/// A line that runs inside bodies for longer than this is blocked (m): it may graze the
/// corner of an (inflated) body, where the formation squeezes past, but not cross a wall.
pub const BLOCKED_INSIDE_M: f64 = 0.15;

/// Whether a body lies between `a` and `b`: the segment runs more than [`BLOCKED_INSIDE_M`]
/// inside bodies (sampled every 2 cm).
pub fn sight_blocked(a: DVec2, b: DVec2, bodies: &[Body]) -> bool {
    let length = a.distance(b);
    let samples = ((length / 0.02).ceil() as usize).clamp(1, 1000);
    let step = length / samples as f64;
    let mut inside_m = 0.0;
    for k in 0..samples {
        let q = a.lerp(b, (k as f64 + 0.5) / samples as f64);
        if bodies
            .iter()
            .any(|body| geometry::contains(&body.contour, q))
        {
            inside_m += step;
            if inside_m > BLOCKED_INSIDE_M {
                return true;
            }
        }
    }
    false
}

/// The own-flow weight from sight starts to rise this much before the line is blocked (m).
pub const SIGHT_BLEND_M: f64 = 0.05;

/// Length of the segment `a`-`b` that lies inside `bodies`, summed over the bodies (m): each
/// contour cuts the segment at its edge crossings, and the pieces whose midpoints lie inside
/// count.
pub fn inside_length(a: DVec2, b: DVec2, bodies: &[Body]) -> f64 {
    let length = a.distance(b);
    if length <= 0.0 {
        return 0.0;
    }
    let mut total = 0.0;
    for body in bodies {
        let c = &body.contour;
        let mut cuts = vec![0.0, 1.0];
        for k in 0..c.len() {
            if let Some(t) = segment_crossing(a, b, c[k], c[(k + 1) % c.len()]) {
                cuts.push(t);
            }
        }
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            if w[1] > w[0] && geometry::contains(c, a.lerp(b, 0.5 * (w[0] + w[1]))) {
                total += (w[1] - w[0]) * length;
            }
        }
    }
    total
}

/// Where the segment `a`-`b` crosses the segment `c`-`d`, as the fraction along `a`-`b`.
fn segment_crossing(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<f64> {
    let r = b - a;
    let s = d - c;
    let denom = r.perp_dot(s);
    if denom.abs() < 1e-15 {
        return None;
    }
    let t = (c - a).perp_dot(s) / denom;
    let u = (c - a).perp_dot(r) / denom;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

/// Weight of a follower's own flow owed to its sight of the leader: 1 when a body blocks it
/// ([`sight_blocked`]), rising smoothly from 0 over the last [`SIGHT_BLEND_M`]
/// before that as the line of sight runs deeper inside bodies.
pub fn sight_weight(follower: DVec2, leader: DVec2, bodies: &[Body]) -> f64 {
    if sight_blocked(follower, leader, bodies) {
        return 1.0;
    }
    flow_weight(
        inside_length(follower, leader, bodies),
        BLOCKED_INSIDE_M - SIGHT_BLEND_M,
        BLOCKED_INSIDE_M,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(center: DVec2, half: f64) -> Body {
        let c = vec![
            center + DVec2::new(-half, -half),
            center + DVec2::new(half, -half),
            center + DVec2::new(half, half),
            center + DVec2::new(-half, half),
        ];
        Body {
            name: "square".into(),
            sources: Vec::new(),
            contour: c,
            interior: center,
        }
    }

    #[test]
    fn the_inside_length_is_the_chord_through_each_body() {
        let bodies = [square(DVec2::ZERO, 0.1), square(DVec2::new(1.0, 0.0), 0.05)];
        let a = DVec2::new(-0.5, 0.02);
        let b = DVec2::new(1.5, 0.02);
        assert!((inside_length(a, b, &bodies) - 0.3).abs() < 1e-12);
        // From inside a body only the part within it counts.
        let from_inside = inside_length(DVec2::new(0.05, 0.0), DVec2::new(0.5, 0.0), &bodies);
        assert!((from_inside - 0.05).abs() < 1e-12, "{from_inside}");
        // A line that misses every body is clear.
        assert_eq!(
            inside_length(DVec2::new(-0.5, 0.5), DVec2::new(1.5, 0.5), &bodies),
            0.0
        );
    }

    #[test]
    fn the_sight_weight_rises_smoothly_to_one_where_sight_is_blocked() {
        let bodies = [square(DVec2::ZERO, 0.2)];
        // Lines at height y through the square cut a chord of 0.4 m; the corner region gives
        // short chords: use a diagonal line to sweep the chord length.
        let weight_at = |y: f64| {
            let a = DVec2::new(-1.0, y - 1.0);
            let b = DVec2::new(1.0, y + 1.0);
            (inside_length(a, b, &bodies), sight_weight(a, b, &bodies))
        };
        let mut last = (0.0, 0.0);
        for k in 0..=200 {
            let y = 0.4 - 0.4 * k as f64 / 200.0;
            let (len, w) = weight_at(y);
            assert!((0.0..=1.0).contains(&w));
            if len < BLOCKED_INSIDE_M - SIGHT_BLEND_M {
                assert_eq!(w, 0.0, "{len}");
            }
            // Deeper inside never weighs less, and no step jumps by more than the sampling
            // of the blocking test allows.
            if len >= last.0 {
                assert!(w >= last.1 - 1e-12, "{len} {w} after {last:?}");
            }
            assert!(w - last.1 < 0.75, "{len} {w} after {last:?}");
            last = (len, w);
        }
        assert_eq!(last.1, 1.0);
    }
}
