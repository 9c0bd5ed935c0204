//! Scenario types, parser and validation. The format below (`src/sim/scenario.md`: every field
//! with its unit, default and bounds) is kept true by `tests/contracts/scenario_format.rs`.
//!
#![doc = include_str!("../scenario.md")]

use crate::error::{Error, Result};
use crate::geometry::Shape;
pub use crate::geometry::arena::Arena;
pub use crate::geometry::point::{P2, Pose};
use crate::panel::{CirculationPolicy, Method};
pub use crate::sensor::spec::{Memory, SensorSpec};
use glam::DVec2;
use serde::{Deserialize, Serialize};
pub use validate::{
    MAX_ANGLE_DEG, MAX_DELAYED_FLOWS, MAX_FOLLOWER_DELAY_S, MAX_OBSTACLE_CIRCULATION, MAX_RAYS,
    MAX_ROBOT_STEPS, MAX_ROBOTS, MAX_SCAN_EVERY, MAX_STEPS, MIN_PANEL_LENGTH_M,
    check_obstacle_circulation,
};

pub use motion_spec::{
    MAX_ANGULAR_VELOCITY_RADPS, MAX_OBSTACLE_SPEED_MPS, MAX_WAYPOINTS, MotionSpec, PathMode,
};

mod motion_spec;
pub mod presets;
mod validate;

/// Circle obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Centre (m).
    pub center: P2,
    /// Radius (m).
    pub radius: f64,
}

/// An obstacle's outline: `{"polygon": [[x, y], ...]}` or
/// `{"circle": {"center": [x, y], "radius": r}}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Closed polygon, either orientation, at least 3 points.
    Polygon(Vec<P2>),
    /// Disc.
    Circle(CircleSpec),
}

/// One obstacle: its outline (`polygon` or `circle`) and, optionally, how it moves
/// (`motion`, see [`MotionSpec`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawObstacle", into = "RawObstacle")]
pub struct ObstacleSpec {
    /// The outline where the obstacle starts.
    pub outline: ShapeSpec,
    /// How it moves; `None`: it stands still.
    pub motion: Option<MotionSpec>,
    /// Net circulation of the body the planner makes of it (m^2/s, counter-clockwise
    /// positive), overriding `flow.circulation` for it; `None`: the policy's value.
    pub circulation: Option<f64>,
}

/// The obstacle object as JSON has it: exactly one of `polygon` and `circle`, and `motion`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    polygon: Option<Vec<P2>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    circle: Option<CircleSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    motion: Option<MotionSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    circulation: Option<f64>,
}

impl TryFrom<RawObstacle> for ObstacleSpec {
    type Error = String;
    fn try_from(raw: RawObstacle) -> std::result::Result<Self, String> {
        let outline = match (raw.polygon, raw.circle) {
            (Some(p), None) => ShapeSpec::Polygon(p),
            (None, Some(c)) => ShapeSpec::Circle(c),
            _ => return Err("an obstacle needs exactly one of `polygon` and `circle`".into()),
        };
        Ok(ObstacleSpec {
            outline,
            motion: raw.motion.map(MotionSpec::normalized),
            circulation: raw.circulation,
        })
    }
}

impl From<ObstacleSpec> for RawObstacle {
    fn from(o: ObstacleSpec) -> Self {
        let (polygon, circle) = match o.outline {
            ShapeSpec::Polygon(p) => (Some(p), None),
            ShapeSpec::Circle(c) => (None, Some(c)),
        };
        RawObstacle {
            polygon,
            circle,
            motion: o.motion,
            circulation: o.circulation,
        }
    }
}

impl From<ShapeSpec> for ObstacleSpec {
    fn from(outline: ShapeSpec) -> Self {
        ObstacleSpec {
            outline,
            motion: None,
            circulation: None,
        }
    }
}

impl ObstacleSpec {
    /// A still disc.
    pub fn from_circle(circle: CircleSpec) -> Self {
        ShapeSpec::Circle(circle).into()
    }

    /// A still polygon.
    pub fn from_polygon(points: Vec<P2>) -> Self {
        ShapeSpec::Polygon(points).into()
    }

    /// The geometric shape.
    pub fn shape(&self) -> Shape {
        match &self.outline {
            ShapeSpec::Polygon(p) => Shape::Polygon(p.iter().map(|q| q.0).collect()),
            ShapeSpec::Circle(c) => Shape::Circle {
                center: c.center.0,
                radius: c.radius,
            },
        }
    }

    /// The centroid (a circle's centre) (m).
    pub fn centroid(&self) -> DVec2 {
        match &self.outline {
            ShapeSpec::Polygon(p) => {
                let pts: Vec<DVec2> = p.iter().map(|q| q.0).collect();
                crate::geometry::centroid(&pts)
            }
            ShapeSpec::Circle(c) => c.center.0,
        }
    }

    /// Rotate the obstacle by `angle` (rad) about its centroid (a circle is unchanged).
    pub fn rotate(&mut self, angle: f64) {
        let c = self.centroid();
        if let ShapeSpec::Polygon(p) = &mut self.outline {
            let rot = DVec2::from_angle(angle);
            p.iter_mut().for_each(|q| q.0 = c + rot.rotate(q.0 - c));
        }
    }

    /// Move the obstacle by `delta` (m).
    pub fn translate(&mut self, delta: DVec2) {
        match &mut self.outline {
            ShapeSpec::Polygon(p) => p.iter_mut().for_each(|q| q.0 += delta),
            ShapeSpec::Circle(c) => c.center.0 += delta,
        }
    }
}

/// Formation: desired side lengths `D_ij` and gains `a_ij` of eq. (13).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Formation {
    /// `[i, j, D_ij]` in metres.
    #[serde(default)]
    pub distances: Vec<(usize, usize, f64)>,
    /// `[i, j, a_ij]`; pairs not listed have `a_ij = 0`.
    #[serde(default)]
    pub gains: Vec<(usize, usize, f64)>,
}

/// How followers choose their velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FollowerLaw {
    /// Eq. (20): the leader's flow plus the gradient of the formation potential. A wall
    /// between a follower and the leader can trap the follower.
    Paper,
    /// Each follower rides a flow of its own with its sink at its formation slot (or, where
    /// the slot is blocked, at its place in line behind the leader), blended near the slot
    /// into tracking plus the formation potential (see `sim::followers`).
    #[default]
    SlotFlow,
}

/// Controller gains and limits (eqs. 17-23).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Control {
    /// `K_l`, leader heading gain (1/s).
    pub k_leader: f64,
    /// `K_i`, follower heading gain (1/s).
    pub k_follower: f64,
    /// Speed limit of every robot (m/s).
    pub max_speed: f64,
    /// Turn-rate limit (rad/s).
    pub max_turn_rate: f64,
    /// Scale from flow velocity (and eq. 20's sum) to commanded robot velocity (1).
    pub speed_gain: f64,
    /// The leader's speed limit as a fraction of `max_speed`, so followers can catch up (1).
    pub leader_speed_fraction: f64,
    /// Follower law: `"slot-flow"` (default) or `"paper"` (eq. 20).
    pub follower_law: FollowerLaw,
}

impl Default for Control {
    fn default() -> Self {
        Control {
            k_leader: 1.0,
            k_follower: 0.225,
            max_speed: 0.05,
            max_turn_rate: 2.0,
            speed_gain: 0.04,
            leader_speed_fraction: 0.7,
            follower_law: FollowerLaw::default(),
        }
    }
}

/// Panel-method settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlowSpec {
    /// Singularity distribution.
    pub method: Method,
    /// Longest panel (m).
    pub panel_length: f64,
    /// Freestream speed `|Q_inf|` (m/s).
    pub freestream_speed: f64,
    /// Fixed freestream direction; `null`: from the leader to the target at each re-plan.
    pub freestream_dir: Option<P2>,
    /// Sink strength at the target (m^2/s); 0 removes the sink.
    pub sink_strength: f64,
    /// Per-body circulation: `"none"`, `"auto"` or a number (m^2/s, counter-clockwise positive).
    pub circulation: CirculationPolicy,
    /// Growth of every obstacle before panelling (m); `null`: robot radius + [`SAFETY_MARGIN_M`].
    pub inflation: Option<f64>,
}

/// Margin added to the robot radius when `flow.inflation` is `null` (m).
pub const SAFETY_MARGIN_M: f64 = 0.03;

impl Default for FlowSpec {
    fn default() -> Self {
        FlowSpec {
            method: Method::default(),
            panel_length: 0.04,
            freestream_speed: 1.0,
            freestream_dir: None,
            sink_strength: 1.0,
            circulation: CirculationPolicy::default(),
            inflation: None,
        }
    }
}

/// Time stepping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    /// Fixed step (s).
    pub dt: f64,
    /// Give up after this much simulated time (s).
    pub max_time: f64,
    /// The leader has arrived within this distance of the target (m).
    pub goal_radius: f64,
    /// Seed of the sensor-noise generator.
    pub seed: u64,
    /// Delay of the flow solution received by followers (s), as the paper's 0.007-0.5 s links.
    pub follower_delay: f64,
}

impl Default for SimSpec {
    fn default() -> Self {
        SimSpec {
            dt: 0.05,
            max_time: 600.0,
            goal_radius: 0.05,
            seed: 0,
            follower_delay: 0.0,
        }
    }
}

fn default_name() -> String {
    "untitled".into()
}

fn default_robot_radius() -> f64 {
    0.065
}

/// A complete scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name shown in outputs.
    #[serde(default = "default_name")]
    pub name: String,
    /// Arena bounds.
    #[serde(default)]
    pub arena: Arena,
    /// Target (m).
    pub target: P2,
    /// Robot poses; `robots[0]` is the leader.
    pub robots: Vec<Pose>,
    /// Robot body radius (m).
    #[serde(default = "default_robot_radius")]
    pub robot_radius: f64,
    /// True obstacles.
    pub obstacles: Vec<ObstacleSpec>,
    /// Formation (none: robots act independently).
    #[serde(default)]
    pub formation: Formation,
    /// Controller gains.
    #[serde(default)]
    pub control: Control,
    /// Panel method.
    #[serde(default)]
    pub flow: FlowSpec,
    /// Laser.
    #[serde(default)]
    pub sensor: SensorSpec,
    /// Time stepping.
    #[serde(default)]
    pub sim: SimSpec,
}

impl Scenario {
    /// The preset called `name_or_path` (see [`presets::names`]),
    /// else the scenario file at that path, parsed and validated.
    ///
    /// ```
    /// let sc = panelnav::Scenario::load("u-trap")?;
    /// assert_eq!(sc.name, "u-trap");
    /// assert!(panelnav::Scenario::load("no-such-scene.json").is_err());
    /// # Ok::<(), panelnav::Error>(())
    /// ```
    pub fn load(name_or_path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = name_or_path.as_ref();
        let names = presets::names();
        if let Some(name) = path.to_str().filter(|n| names.contains(n)) {
            return presets::preset(name);
        }
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::io(
                format!("'{}'", path.display()),
                format!(
                    "neither a preset ({}) nor a readable file ({e})",
                    names.join(", ")
                ),
            )
        })?;
        Self::from_json(&text)
    }

    /// Check values the types cannot: ranges, indices, size bounds, robots and target clear of
    /// obstacles. Every error names the JSON path of the value at fault.
    pub fn validate(&self) -> Result<()> {
        validate::validate(self)
    }

    /// Parse and validate a scenario from JSON text.
    pub fn from_json(text: &str) -> Result<Self> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let path = if path == "." {
                "(top level)".to_string()
            } else {
                path
            };
            Error::scenario(path, strip_position(&inner.to_string()))
        })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Pretty JSON text of this scenario.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// Obstacle inflation in effect (m).
    pub fn inflation(&self) -> f64 {
        self.flow
            .inflation
            .unwrap_or(self.robot_radius + SAFETY_MARGIN_M)
    }

    /// True obstacles with their names (`obstacle k`).
    pub fn shapes(&self) -> Vec<(String, Shape)> {
        self.obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| (format!("obstacle {k}"), o.shape()))
            .collect()
    }
}

/// serde_json appends " at line L column C"; the JSON path says more, so drop it.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str =
        r#"{"target": [1.2, 3.0], "robots": [[1.2, 0.3, 1.57]], "obstacles": []}"#;

    #[test]
    fn minimal_scenario_gets_defaults() {
        let s = Scenario::from_json(MINIMAL).unwrap();
        assert_eq!(s.flow.method, Method::LinearVortex);
        assert_eq!(s.sensor.scan_every, 10);
        assert!((s.inflation() - 0.095).abs() < 1e-12);
    }

    #[test]
    fn errors_name_the_json_path() {
        let bad = r#"{"target": [1.2, 3.0], "robots": [[1.2, 0.3, 1.57]],
            "obstacles": [{"circle": {"center": [1, 1], "radius": 0.1}},
                          {"polygon": [[0, 0], [1, 0, 5], [1, 1]]}]}"#;
        let e = Scenario::from_json(bad).unwrap_err().to_string();
        assert!(
            e.contains("obstacles[1].polygon[1]") && e.contains("[x, y]"),
            "{e}"
        );
        let typo = MINIMAL.replace("\"obstacles\"", "\"obstacels\"");
        let e = Scenario::from_json(&typo).unwrap_err().to_string();
        assert!(e.contains("obstacels"), "{e}");
        let nested = r#"{"target": [1.2, 3.0], "robots": [[1.2, 0.3, 1.57]], "obstacles": [], "flow": {"methd": "x"}}"#;
        let e = Scenario::from_json(nested).unwrap_err().to_string();
        assert!(e.contains("flow") && e.contains("methd"), "{e}");
    }

    #[test]
    fn robot_inside_obstacle_is_rejected() {
        let bad = r#"{"target": [1.2, 3.0], "robots": [[1.0, 1.0, 0]],
            "obstacles": [{"circle": {"center": [1, 1], "radius": 0.2}}]}"#;
        let e = Scenario::from_json(bad).unwrap_err().to_string();
        assert!(e.contains("robots[0]") && e.contains("obstacle 0"), "{e}");
    }

    #[test]
    fn round_trip_through_json() {
        let s = Scenario::from_json(MINIMAL).unwrap();
        let again = Scenario::from_json(&s.to_json()).unwrap();
        assert_eq!(s, again);
    }
}
