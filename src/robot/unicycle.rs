//! Non-holonomic unicycle dynamics, eqs. (14)-(16), integrated exactly over a fixed step.

use crate::geometry::wrap_angle;
use glam::DVec2;

/// State of one differential-drive robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unicycle {
    /// Position (m).
    pub position: DVec2,
    /// Heading (rad).
    pub theta: f64,
}

impl Unicycle {
    /// Advance by `dt_s` under constant linear speed `v_mps` and turn rate `w_radps`: the exact
    /// solution of eqs. (14)-(16) (an arc; a straight line when `w` vanishes).
    pub fn step(&mut self, v_mps: f64, w_radps: f64, dt_s: f64) {
        let th0 = self.theta;
        let th1 = th0 + w_radps * dt_s;
        if (w_radps * dt_s).abs() < 1e-9 {
            let mid = th0 + 0.5 * w_radps * dt_s;
            self.position += v_mps * dt_s * DVec2::new(mid.cos(), mid.sin());
        } else {
            let r = v_mps / w_radps;
            self.position += r * DVec2::new(th1.sin() - th0.sin(), th0.cos() - th1.cos());
        }
        self.theta = wrap_angle(th1);
    }

    /// Unit heading vector.
    pub fn heading(&self) -> DVec2 {
        DVec2::new(self.theta.cos(), self.theta.sin())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_matches_fine_euler() {
        let mut exact = Unicycle {
            position: DVec2::ZERO,
            theta: 0.3,
        };
        exact.step(0.5, 1.2, 0.7);
        let mut euler = Unicycle {
            position: DVec2::ZERO,
            theta: 0.3,
        };
        for _ in 0..70000 {
            euler.position += 0.5 * 1e-5 * euler.heading();
            euler.theta += 1.2 * 1e-5;
        }
        assert!(exact.position.distance(euler.position) < 1e-5);
        assert!((exact.theta - wrap_angle(euler.theta)).abs() < 1e-9);
    }

    #[test]
    fn wrap_is_in_range() {
        for a in [
            -10.0,
            -3.2,
            -3.1,
            0.0,
            3.1,
            3.2,
            10.0,
            std::f64::consts::PI,
            -std::f64::consts::PI,
        ] {
            let w = wrap_angle(a);
            assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI);
            assert!(
                ((a - w) / std::f64::consts::TAU).fract().abs() < 1e-9
                    || ((a - w) / std::f64::consts::TAU).fract().abs() > 1.0 - 1e-9
            );
        }
    }
}
