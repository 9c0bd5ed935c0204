//! The short-range proximity guard's contacts: what each robot body senses around it of the
//! true obstacles, the arena walls and the other robots, as `(gap, away)` pairs (the gap in m,
//! negative in contact; `away` the unit direction from the surface to the robot), which the
//! guard and the steering law (`robot::control`) take.

use crate::geometry::{Arena, Shape};
use glam::DVec2;

/// Range of the short-range proximity (infrared) guard (m).
pub const GUARD_RANGE_M: f64 = 0.10;

/// Surfaces within [`GUARD_RANGE_M`] of a robot body of `radius_m` at `p`: `(clearance,
/// away)` pairs against `obstacles` (in their order) and then the walls of `arena`.
pub fn surface_contacts(
    obstacles: &[Shape],
    arena: &Arena,
    p: DVec2,
    radius_m: f64,
) -> Vec<(f64, DVec2)> {
    let mut out = Vec::new();
    for shape in obstacles {
        let (closest, dist) = shape.nearest_surface(p);
        let clearance = dist - radius_m;
        if clearance < GUARD_RANGE_M {
            let away = (p - closest).normalize_or_zero() * dist.signum();
            out.push((clearance, away));
        }
    }
    let (lo, hi) = arena.corners();
    for (d, away) in [
        (p.x - lo.x, DVec2::X),
        (hi.x - p.x, -DVec2::X),
        (p.y - lo.y, DVec2::Y),
        (hi.y - p.y, -DVec2::Y),
    ] {
        if d - radius_m < GUARD_RANGE_M {
            out.push((d - radius_m, away));
        }
    }
    out
}

/// What the guard of robot `i` (at `positions[i]`, all robots of `radius_m`) senses: the
/// surfaces of [`surface_contacts`] and every other robot body within [`GUARD_RANGE_M`], so
/// robots never drive into each other.
pub fn robot_contacts(
    obstacles: &[Shape],
    arena: &Arena,
    positions: &[DVec2],
    i: usize,
    radius_m: f64,
) -> Vec<(f64, DVec2)> {
    let p = positions[i];
    let mut out = surface_contacts(obstacles, arena, p, radius_m);
    let two_radii = 2.0 * radius_m;
    for (j, &other) in positions.iter().enumerate() {
        if j == i {
            continue;
        }
        let gap = p.distance(other) - two_radii;
        if gap < GUARD_RANGE_M {
            // Coincident robots push apart along a fixed, index-ordered direction.
            let away =
                (p - other)
                    .try_normalize()
                    .unwrap_or(if i < j { -DVec2::X } else { DVec2::X });
            out.push((gap, away));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P2;

    const R: f64 = 0.065;

    fn circle() -> Vec<Shape> {
        vec![Shape::Circle {
            center: DVec2::new(1.2, 1.7),
            radius: 0.2,
        }]
    }

    fn arena() -> Arena {
        Arena {
            min: P2(DVec2::ZERO),
            max: P2(DVec2::new(2.4, 4.4)),
        }
    }

    #[test]
    fn contacts_see_near_surfaces_and_walls_only() {
        // Just right of the circle: one contact pointing +x, no wall in range.
        let p = DVec2::new(1.2 + 0.2 + R + 0.03, 1.7);
        let c = surface_contacts(&circle(), &arena(), p, R);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!((c[0].0 - 0.03).abs() < 1e-12 && (c[0].1 - DVec2::X).length() < 1e-12);
        // Near the lower-left corner: both walls, pushing away from them.
        let c = surface_contacts(&circle(), &arena(), DVec2::splat(R + 0.05), R);
        assert_eq!(c.len(), 2, "{c:?}");
        assert!(
            c.iter()
                .any(|(d, a)| (d - 0.05).abs() < 1e-12 && *a == DVec2::X)
        );
        assert!(
            c.iter()
                .any(|(d, a)| (d - 0.05).abs() < 1e-12 && *a == DVec2::Y)
        );
    }

    #[test]
    fn robots_sense_each_other_and_coincident_ones_part_by_index() {
        let positions = [
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0 + 2.0 * R + 0.04, 1.0),
            DVec2::new(1.0, 1.0),
        ];
        let c = robot_contacts(&[], &arena(), &positions, 0, R);
        assert_eq!(c.len(), 2, "{c:?}");
        assert!((c[0].0 - 0.04).abs() < 1e-12 && (c[0].1 + DVec2::X).length() < 1e-12);
        // Robot 2 sits on robot 0: they part along -x for the lower index, +x for the higher.
        assert_eq!(c[1], (-2.0 * R, -DVec2::X));
        let c2 = robot_contacts(&[], &arena(), &positions, 2, R);
        assert!(c2.contains(&(-2.0 * R, DVec2::X)), "{c2:?}");
    }
}
