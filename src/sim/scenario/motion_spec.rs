//! How a scenario says an obstacle moves: its `"motion"` ([`MotionSpec`]). The state that
//! moves it step by step is the world's ([`crate::sim::world::obstacle_motion`]).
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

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
