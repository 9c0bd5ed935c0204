//! Rigid motion of a body's walls: a moving obstacle's boundary condition is no penetration
//! relative to the wall, `v . n = V_wall . n`, with `V_wall = velocity + omega x (p - center)`.
//!
//! Potential flow has no memory: the flow at an instant depends only on that instant's
//! boundary conditions, so a moving body changes the right-hand side, never the matrix.
//! A body that only moved rigidly ([`rigid_match`]) also keeps its self-influence block.

use crate::geometry::perp;
use glam::DVec2;

/// Rigid motion of one body: translation plus rotation about `center`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidMotion {
    /// Translation velocity (m/s).
    pub velocity_mps: DVec2,
    /// Angular velocity, counter-clockwise positive (rad/s).
    pub angular_velocity_radps: f64,
    /// Centre of rotation (m).
    pub center: DVec2,
}

impl RigidMotion {
    /// A body at rest.
    pub const STILL: RigidMotion = RigidMotion {
        velocity_mps: DVec2::ZERO,
        angular_velocity_radps: 0.0,
        center: DVec2::ZERO,
    };

    /// A pure translation at `velocity_mps`.
    pub fn translation(velocity_mps: DVec2) -> Self {
        RigidMotion {
            velocity_mps,
            ..Self::STILL
        }
    }

    /// Velocity of the wall point `p` (m/s).
    #[inline]
    pub fn wall_velocity(&self, p: DVec2) -> DVec2 {
        self.velocity_mps + self.angular_velocity_radps * perp(p - self.center)
    }
}

/// The motion of body `b` in `motions` (an empty list, or a body past its end, is at rest).
#[inline]
pub fn motion_of(motions: &[RigidMotion], b: usize) -> RigidMotion {
    motions.get(b).copied().unwrap_or(RigidMotion::STILL)
}

/// Whether `new` is `old` moved rigidly (translated and rotated), to a tolerance far below any
/// panel size; then the body's self-influence block is unchanged.
pub fn rigid_match(old: &[DVec2], old_interior: DVec2, new: &[DVec2], new_interior: DVec2) -> bool {
    if old.len() != new.len() || old.is_empty() {
        return false;
    }
    let (a, b) = (old[0] - old_interior, new[0] - new_interior);
    if a.length_squared() == 0.0 || (a.length() - b.length()).abs() > 1e-9 * (1.0 + a.length()) {
        return false;
    }
    // Rotation taking a to b, as a unit complex number.
    let rot = DVec2::new(a.dot(b), a.perp_dot(b)) / (a.length() * b.length());
    let extent = old
        .iter()
        .map(|p| p.distance(old_interior))
        .fold(0.0, f64::max);
    let tol = 1e-9 * (1.0 + extent);
    old.iter()
        .zip(new)
        .all(|(&p, &q)| (new_interior + rot.rotate(p - old_interior)).distance(q) <= tol)
}

/// Whether `new` is `old` moved rigidly to rounding: every vertex within `1e-14` m per metre
/// of the body's extent (plus that much) of its place under the move that takes the vertices'
/// mean and first vertex along, and the interior point within `1e-12` (it is found by a search,
/// not moved, and only the smooth field of the flux source sitting there depends on it). Then
/// the body's assembled self-influence entries still hold to about 1e-11 relative at
/// millimetre panels, where [`rigid_match`] (1e-9, for preconditioners) would not.
pub fn rigid_to_rounding(
    old: &[DVec2],
    old_interior: DVec2,
    new: &[DVec2],
    new_interior: DVec2,
) -> bool {
    if old.len() != new.len() || old.is_empty() {
        return false;
    }
    let mean = |c: &[DVec2]| c.iter().copied().sum::<DVec2>() / c.len() as f64;
    let (co, cn) = (mean(old), mean(new));
    let (a, b) = (old[0] - co, new[0] - cn);
    if a.length_squared() == 0.0 || b.length_squared() == 0.0 {
        return false;
    }
    let rot = DVec2::new(a.dot(b), a.perp_dot(b)) / (a.length() * b.length());
    let extent = old.iter().map(|p| p.distance(co)).fold(0.0, f64::max);
    let place = |p: DVec2| cn + rot.rotate(p - co);
    let tol = 1e-14 * (1.0 + extent);
    old.iter()
        .zip(new)
        .all(|(&p, &q)| place(p).distance(q) <= tol)
        && place(old_interior).distance(new_interior) <= 1e-12 * (1.0 + extent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_velocity_adds_rotation_about_the_centre() {
        let m = RigidMotion {
            velocity_mps: DVec2::new(0.1, 0.0),
            angular_velocity_radps: 2.0,
            center: DVec2::new(1.0, 1.0),
        };
        // A point 0.5 m right of the centre moves up at omega r on top of the translation.
        let v = m.wall_velocity(DVec2::new(1.5, 1.0));
        assert!((v - DVec2::new(0.1, 1.0)).length() < 1e-15);
        assert_eq!(motion_of(&[], 3), RigidMotion::STILL);
        assert_eq!(motion_of(&[m], 0), m);
    }

    #[test]
    fn rigid_match_accepts_moves_and_rotations_only() {
        let square = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        let c = DVec2::splat(0.5);
        let rot = DVec2::from_angle(0.3);
        let moved: Vec<DVec2> = square
            .iter()
            .map(|&p| DVec2::new(2.0, -1.0) + c + rot.rotate(p - c))
            .collect();
        assert!(rigid_match(&square, c, &moved, DVec2::new(2.0, -1.0) + c));
        let mut stretched = moved.clone();
        stretched[2].x += 1e-3;
        assert!(!rigid_match(
            &square,
            c,
            &stretched,
            DVec2::new(2.0, -1.0) + c
        ));
        assert!(!rigid_match(&square, c, &moved[..3], c));
    }

    #[test]
    fn rigid_to_rounding_admits_rounding_and_nothing_more() {
        let ring: Vec<DVec2> = (0..40)
            .map(|k| DVec2::from_angle(0.157 * k as f64) * 0.3 + DVec2::new(1.2, 2.3))
            .collect();
        let c = DVec2::new(1.2, 2.3);
        let (shift, rot) = (DVec2::new(0.013, -0.007), DVec2::from_angle(0.05));
        let moved: Vec<DVec2> = ring
            .iter()
            .map(|&p| shift + c + rot.rotate(p - c))
            .collect();
        assert!(rigid_to_rounding(&ring, c, &moved, c + shift));
        // The interior point is found by a search: off by 1e-13 it still passes.
        assert!(rigid_to_rounding(
            &ring,
            c,
            &moved,
            c + shift + DVec2::splat(1e-13)
        ));
        assert!(!rigid_to_rounding(
            &ring,
            c,
            &moved,
            c + shift + DVec2::splat(1e-10)
        ));
        // A vertex off by 1e-12 m is a new shape (rigid_match, for preconditioners, takes it).
        let mut bent = moved.clone();
        bent[7].y += 1e-12;
        assert!(!rigid_to_rounding(&ring, c, &bent, c + shift));
        assert!(rigid_match(&ring, c, &bent, c + shift));
    }
}
