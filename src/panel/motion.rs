//! Rigid motion of a body's walls: a moving obstacle's boundary condition is no penetration
//! relative to the wall, `v . n = V_wall . n`, with `V_wall = velocity + omega x (p - center)`.
//!
//! Potential flow has no memory: the flow at an instant depends only on that instant's
//! boundary conditions, so a moving body changes the right-hand side, never the matrix.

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
}
