//! The state that moves an obstacle step by step along its scenario motion
//! ([`MotionSpec`]): constant velocity reflecting off the arena walls, or a waypoint path
//! looped or bounced, either with a spin about the centroid.

use crate::geometry::Arena;
use crate::panel::RigidMotion;
use crate::sim::scenario::{MotionSpec, PathMode};
use glam::DVec2;

/// Where a moving obstacle is in its motion.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionState {
    /// Current translation velocity (m/s): the reflected one in velocity mode, along the
    /// current segment in waypoint mode.
    velocity_mps: DVec2,
    angular_velocity_radps: f64,
    /// Waypoint mode: the centroid's path (its start first) and the distance along it.
    path: Option<Path>,
}

#[derive(Clone, Debug, PartialEq)]
struct Path {
    points: Vec<DVec2>,
    mode: PathMode,
    speed_mps: f64,
    travelled_m: f64,
}

impl Path {
    /// Length of one lap: the closed polygon (loop) or there and back (bounce).
    fn lap_m(&self) -> f64 {
        let open: f64 = self.points.windows(2).map(|w| w[0].distance(w[1])).sum();
        match self.mode {
            PathMode::Loop => open + self.points[self.points.len() - 1].distance(self.points[0]),
            PathMode::Bounce => 2.0 * open,
        }
    }

    /// Position and unit direction after `s` metres.
    fn at(&self, s: f64) -> (DVec2, DVec2) {
        let lap = self.lap_m();
        if lap <= 0.0 {
            return (self.points[0], DVec2::ZERO);
        }
        let s = s.rem_euclid(lap);
        let legs: Vec<(DVec2, DVec2)> = match self.mode {
            PathMode::Loop => {
                let n = self.points.len();
                (0..n)
                    .map(|i| (self.points[i], self.points[(i + 1) % n]))
                    .collect()
            }
            PathMode::Bounce => {
                let forth = self.points.windows(2).map(|w| (w[0], w[1]));
                let back = self.points.windows(2).rev().map(|w| (w[1], w[0]));
                forth.chain(back).collect()
            }
        };
        let mut left = s;
        for &(a, b) in &legs {
            let len = a.distance(b);
            if left <= len && len > 0.0 {
                let dir = (b - a) / len;
                return (a + dir * left, dir);
            }
            left -= len;
        }
        let &(a, b) = legs.last().unwrap_or(&(self.points[0], self.points[0]));
        (b, (b - a).normalize_or_zero())
    }
}

impl MotionState {
    /// The state at the start of a run for an obstacle whose centroid is `centroid`.
    pub fn new(spec: &MotionSpec, centroid: DVec2) -> Self {
        let path = spec.waypoints.as_ref().map(|w| {
            let mut points = vec![centroid];
            points.extend(w.iter().map(|p| p.0));
            Path {
                points,
                mode: spec.mode.unwrap_or_default(),
                speed_mps: spec.speed.unwrap_or(0.0),
                travelled_m: 0.0,
            }
        });
        let velocity_mps = match &path {
            Some(p) => p.at(0.0).1 * p.speed_mps,
            None => spec.velocity.map_or(DVec2::ZERO, |v| v.0),
        };
        MotionState {
            velocity_mps,
            angular_velocity_radps: spec.angular_velocity,
            path,
        }
    }

    /// Advance one step of `dt_s` for an obstacle whose bounding box is `(lo, hi)` in `arena`.
    /// Returns the translation and the rotation (rad, about the centroid) to apply.
    pub fn advance(&mut self, dt_s: f64, bounds: (DVec2, DVec2), arena: &Arena) -> (DVec2, f64) {
        let turn = self.angular_velocity_radps * dt_s;
        if let Some(path) = &mut self.path {
            let (from, _) = path.at(path.travelled_m);
            path.travelled_m += path.speed_mps * dt_s;
            let (to, dir) = path.at(path.travelled_m);
            self.velocity_mps = dir * path.speed_mps;
            return (to - from, turn);
        }
        let (lo, hi) = arena.corners();
        let mut delta = self.velocity_mps * dt_s;
        // Reflect off a wall the box would cross, moving away from it instead.
        for axis in 0..2 {
            let (v, b_lo, b_hi, a_lo, a_hi) = (
                self.velocity_mps[axis],
                bounds.0[axis],
                bounds.1[axis],
                lo[axis],
                hi[axis],
            );
            if (v < 0.0 && b_lo + delta[axis] < a_lo) || (v > 0.0 && b_hi + delta[axis] > a_hi) {
                self.velocity_mps[axis] = -v;
                delta[axis] = -delta[axis];
            }
        }
        (delta, turn)
    }

    /// The wall motion for the boundary condition, the obstacle's centroid being `centroid`.
    pub fn rigid_motion(&self, centroid: DVec2) -> RigidMotion {
        RigidMotion {
            velocity_mps: self.velocity_mps,
            angular_velocity_radps: self.angular_velocity_radps,
            center: centroid,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P2;

    fn arena() -> Arena {
        Arena {
            min: P2(DVec2::ZERO),
            max: P2(DVec2::new(2.0, 3.0)),
        }
    }

    fn parse(json: &str) -> MotionSpec {
        serde_json::from_str(json).expect("motion JSON")
    }

    #[test]
    fn velocity_motion_reflects_off_the_walls() {
        let spec = parse(r#"{"velocity": [0.5, 0.0]}"#);
        spec.validate("obstacles[0]", &arena()).expect("valid");
        let mut m = MotionState::new(&spec, DVec2::new(1.7, 1.0));
        // A 0.2 m box whose right side is at 1.8 m: 0.25 m per step hits the wall at x = 2.
        let mut x = 1.7;
        let mut xs = Vec::new();
        for _ in 0..4 {
            let (d, turn) = m.advance(
                0.5,
                (DVec2::new(x - 0.1, 0.9), DVec2::new(x + 0.1, 1.1)),
                &arena(),
            );
            assert_eq!(turn, 0.0);
            x += d.x;
            xs.push(x);
        }
        assert!(xs.iter().all(|&x| x + 0.1 <= 2.0 + 1e-12), "{xs:?}");
        assert!(xs[3] < xs[0], "{xs:?}");
        assert_eq!(
            m.rigid_motion(DVec2::ZERO).velocity_mps,
            DVec2::new(-0.5, 0.0)
        );
    }

    #[test]
    fn waypoints_loop_and_bounce() {
        let start = DVec2::new(0.5, 0.5);
        let lap = |mode: &str| {
            let spec = parse(&format!(
                r#"{{"waypoints": [[1.5, 0.5]], "speed": 0.25, "mode": "{mode}"}}"#
            ));
            spec.validate("obstacles[1]", &arena()).expect("valid");
            let mut m = MotionState::new(&spec, start);
            let mut p = start;
            let mut trace = Vec::new();
            for _ in 0..12 {
                p += m.advance(1.0, (p, p), &arena()).0;
                trace.push((p, m.rigid_motion(p).velocity_mps));
            }
            trace
        };
        // Out and back along one 1 m leg at 0.25 m/s: at 4 s at the waypoint, at 8 s home.
        for mode in ["loop", "bounce"] {
            let t = lap(mode);
            assert!(
                (t[3].0 - DVec2::new(1.5, 0.5)).length() < 1e-12,
                "{mode}: {t:?}"
            );
            assert!((t[7].0 - start).length() < 1e-12, "{mode}: {t:?}");
            assert!(
                (t[5].1 - DVec2::new(-0.25, 0.0)).length() < 1e-12,
                "{mode}: {t:?}"
            );
        }
    }

    #[test]
    fn spin_turns_by_omega_dt() {
        let spec = parse(r#"{"angular_velocity": 0.5}"#);
        spec.validate("obstacles[0]", &arena()).expect("valid");
        let mut m = MotionState::new(&spec, DVec2::ONE);
        let (d, turn) = m.advance(0.2, (DVec2::ZERO, DVec2::ONE), &arena());
        assert_eq!(d, DVec2::ZERO);
        assert!((turn - 0.1).abs() < 1e-15);
        let wall = m
            .rigid_motion(DVec2::ONE)
            .wall_velocity(DVec2::new(2.0, 1.0));
        assert!((wall - DVec2::new(0.0, 0.5)).length() < 1e-15);
    }
}
