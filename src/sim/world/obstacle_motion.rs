//! Moving obstacles: how a scenario says an obstacle moves (`"motion"`), and the state that
//! moves it step by step.
//!
//! Two kinds of translation, either with an optional spin about the centroid:
//! - `{"velocity": [vx, vy]}`: constant velocity, reflecting off the arena walls;
//! - `{"waypoints": [[x, y], ...], "speed": s, "mode": "loop" | "bounce"}`: the centroid
//!   travels from where the obstacle starts through the waypoints at `s`, then back to the
//!   start (`loop`) or back along the same points (`bounce`).
//!
//! `"angular_velocity": w` (rad/s, counter-clockwise) spins the obstacle about its centroid.

use crate::error::{Error, Result};
use crate::geometry::{Arena, P2};
use crate::panel::RigidMotion;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Fastest obstacle speed a scenario may ask for (m/s): well above any robot's, low enough
/// that a step never jumps an obstacle across a robot.
pub const MAX_OBSTACLE_SPEED_MPS: f64 = 2.0;
/// Fastest spin a scenario may ask for (rad/s).
pub const MAX_ANGULAR_VELOCITY_RADPS: f64 = 10.0;
/// Most waypoints one obstacle may have.
pub const MAX_WAYPOINTS: usize = 256;

/// What the waypoint path does at its last point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PathMode {
    /// Go on to the start and round again.
    #[default]
    Loop,
    /// Turn round and go back the same way.
    Bounce,
}

/// An obstacle's `"motion"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Constant velocity (m/s), reflecting off the arena walls.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<P2>,
    /// Points the centroid travels through after its start (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<P2>>,
    /// Speed along the waypoints (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// What happens at the last waypoint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<PathMode>,
    /// Spin about the centroid (rad/s, counter-clockwise positive).
    #[serde(default)]
    pub angular_velocity: f64,
}

impl MotionSpec {
    /// The motion with its defaults made explicit (a waypoint path loops unless told).
    pub fn normalized(mut self) -> Self {
        if self.waypoints.is_some() && self.mode.is_none() {
            self.mode = Some(PathMode::Loop);
        }
        self
    }

    /// Check the motion of the obstacle at JSON path `path` (`obstacles[2]`) in `arena`;
    /// errors name the offending key.
    pub fn validate(&self, path: &str, arena: &Arena) -> Result<()> {
        let key = |k: &str| format!("{path}.motion.{k}");
        let w = self.angular_velocity;
        if !w.is_finite() || w.abs() > MAX_ANGULAR_VELOCITY_RADPS {
            return Err(Error::scenario(
                key("angular_velocity"),
                format!("must be finite and at most {MAX_ANGULAR_VELOCITY_RADPS} rad/s in size"),
            ));
        }
        match (&self.velocity, &self.waypoints) {
            (Some(_), Some(_)) => Err(Error::scenario(
                format!("{path}.motion"),
                "give either `velocity` or `waypoints`, not both",
            )),
            (Some(v), None) => {
                if self.speed.is_some() || self.mode.is_some() {
                    return Err(Error::scenario(
                        format!("{path}.motion"),
                        "`speed` and `mode` go with `waypoints`, not `velocity`",
                    ));
                }
                if v.0.length() > MAX_OBSTACLE_SPEED_MPS {
                    return Err(Error::scenario(
                        key("velocity"),
                        format!("faster than {MAX_OBSTACLE_SPEED_MPS} m/s"),
                    ));
                }
                Ok(())
            }
            (None, Some(points)) => {
                if points.is_empty() || points.len() > MAX_WAYPOINTS {
                    return Err(Error::scenario(
                        key("waypoints"),
                        format!("needs 1 to {MAX_WAYPOINTS} points"),
                    ));
                }
                for (i, p) in points.iter().enumerate() {
                    if !arena.contains(p.0) {
                        return Err(Error::scenario(
                            format!("{}[{i}]", key("waypoints")),
                            "is outside the arena",
                        ));
                    }
                }
                match self.speed {
                    Some(s) if s.is_finite() && s > 0.0 && s <= MAX_OBSTACLE_SPEED_MPS => Ok(()),
                    Some(_) => Err(Error::scenario(
                        key("speed"),
                        format!("must be above 0 and at most {MAX_OBSTACLE_SPEED_MPS} m/s"),
                    )),
                    None => Err(Error::scenario(
                        key("speed"),
                        "is required with `waypoints` (m/s)",
                    )),
                }
            }
            (None, None) => {
                if self.speed.is_some() || self.mode.is_some() {
                    return Err(Error::scenario(
                        format!("{path}.motion"),
                        "`speed` and `mode` need `waypoints`",
                    ));
                }
                if w == 0.0 {
                    return Err(Error::scenario(
                        format!("{path}.motion"),
                        "moves nothing: give `velocity`, `waypoints` or `angular_velocity`",
                    ));
                }
                Ok(())
            }
        }
    }
}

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

    #[test]
    fn bad_motions_name_the_key() {
        let cases = [
            (
                r#"{"velocity": [3.0, 0.0]}"#,
                "obstacles[2].motion.velocity",
            ),
            (
                r#"{"velocity": [0.1, 0.0], "waypoints": [[1, 1]]}"#,
                "obstacles[2].motion",
            ),
            (r#"{"waypoints": [[1, 1]]}"#, "obstacles[2].motion.speed"),
            (
                r#"{"waypoints": [[1, 1]], "speed": -1}"#,
                "obstacles[2].motion.speed",
            ),
            (
                r#"{"waypoints": [[1, 9]], "speed": 0.1}"#,
                "obstacles[2].motion.waypoints[0]",
            ),
            (
                r#"{"waypoints": [], "speed": 0.1}"#,
                "obstacles[2].motion.waypoints",
            ),
            (
                r#"{"angular_velocity": 50}"#,
                "obstacles[2].motion.angular_velocity",
            ),
            (r#"{}"#, "obstacles[2].motion"),
            (
                r#"{"velocity": [0.1, 0], "speed": 1}"#,
                "obstacles[2].motion",
            ),
        ];
        for (json, path) in cases {
            let e = parse(json)
                .validate("obstacles[2]", &arena())
                .expect_err(json)
                .to_string();
            assert!(e.contains(path), "{json}: {e}");
        }
        let e = serde_json::from_str::<MotionSpec>(r#"{"velocty": [0, 1]}"#).expect_err("typo");
        assert!(e.to_string().contains("velocty"), "{e}");
    }
}
