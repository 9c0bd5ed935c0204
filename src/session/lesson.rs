//! What a lesson step asks of the session, in data (`www/lessons.json` holds the lessons; the
//! page hands these parts to the app as JSON): the scene a step sets ([`SceneSpec`]), the
//! question a task or a prediction asks of the simulation's own state ([`Check`], compared
//! by [`Want`]), and edits a step's worked example makes ([`Edit`]). The page and the tests
//! read the same definitions through the same code, so a prediction's stated answer is checked
//! against what the simulation then does (`tests/lessons.rs`).

use super::elements::{ElementKind, FreeElement};
use super::superposition::FieldParts;
use super::{Layer, Layers, Session};
use crate::error::{Error, Result};
use crate::panel::stagnation::StagnationKind;
use crate::sim::Status;
use crate::sim::accuracy::{cylinder_case, scene_panels};
use crate::sim::presets;
use crate::sim::scenario::Scenario;
use glam::DVec2;
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// The longest run a step or an edit may ask for (s of simulated time).
pub const MAX_RUN_S: f64 = 600.0;

/// The scene a lesson step sets. With `preset` or `scenario` a new scene is loaded (with the
/// `params` changed) and the view starts afresh: default layers, the full flow, no free
/// elements, no ghost; otherwise only what is given changes.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// A built-in scenario.
    pub preset: Option<String>,
    /// A scenario written out in full (the scenario format).
    pub scenario: Option<Value>,
    /// Scenario values by JSON path (`flow.circulation`, `control.follower_law`).
    #[serde(default)]
    pub params: BTreeMap<String, Value>,
    /// Layers switched on or off by name.
    #[serde(default)]
    pub layers: BTreeMap<String, bool>,
    /// Which parts of the flow the field shows (`sum`, `freestream`, `freestream+sink`, ...).
    pub parts: Option<String>,
    /// Pause or run.
    pub paused: Option<bool>,
    /// Simulation steps per frame.
    pub speed: Option<u32>,
    /// The APF ghost on or off.
    pub ghost: Option<bool>,
    /// The free flow elements (replacing any there are).
    pub elements: Option<Vec<FreeElement>>,
    /// Whether keys may add free elements (the first lesson).
    pub allow_elements: Option<bool>,
    /// Advance the run this long after setting the rest (s).
    pub run_s: Option<f64>,
}

impl SceneSpec {
    /// Whether the spec loads a new scene.
    pub fn loads(&self) -> bool {
        self.preset.is_some() || self.scenario.is_some()
    }

    /// The scenario the spec loads, if it loads one.
    pub fn scenario(&self) -> Result<Option<Scenario>> {
        let mut json = match (&self.preset, &self.scenario) {
            (Some(name), None) => serde_json::to_value(presets::preset(name)?)
                .map_err(|e| Error::InvalidArgument(format!("preset to JSON: {e}")))?,
            (None, Some(v)) => v.clone(),
            (None, None) => return Ok(None),
            (Some(_), Some(_)) => {
                return Err(Error::InvalidArgument(
                    "a scene gives a preset or a scenario, not both".into(),
                ));
            }
        };
        for (path, value) in &self.params {
            let slot = super::json_path_mut(&mut json, path)
                .ok_or_else(|| Error::scenario(path, "no such setting"))?;
            *slot = value.clone();
        }
        Scenario::from_json(&json.to_string()).map(Some)
    }
}

impl Session {
    /// Set the scene of a lesson step (see [`SceneSpec`]). Checked as a whole first: a bad spec
    /// changes nothing.
    pub fn apply_scene(&mut self, spec: &SceneSpec) -> Result<()> {
        let parts = spec.parts.as_deref().map(FieldParts::parse).transpose()?;
        let mut layers = if spec.loads() {
            Layers::default().without(Layer::Stagnation)
        } else {
            self.layers
        };
        for (name, on) in &spec.layers {
            layers.set(name, *on)?;
        }
        if let Some(run) = spec.run_s
            && !(0.0..=MAX_RUN_S).contains(&run)
        {
            return Err(Error::InvalidArgument(format!(
                "a scene runs for 0 to {MAX_RUN_S} s, not {run}"
            )));
        }
        if let Some(sc) = spec.scenario()? {
            self.load(sc)?;
            self.field_parts = FieldParts::SUM;
            self.allow_free_elements = false;
            self.set_ghost(false)?;
        } else if !spec.params.is_empty() {
            // Scenario values on the current scene: one load with all of them.
            let mut json = serde_json::to_value(self.current_scenario())
                .map_err(|e| Error::InvalidArgument(format!("scenario to JSON: {e}")))?;
            for (path, value) in &spec.params {
                let slot = super::json_path_mut(&mut json, path)
                    .ok_or_else(|| Error::scenario(path, "no such setting"))?;
                *slot = value.clone();
            }
            let elements = self.free_elements().to_vec();
            self.load(Scenario::from_json(&json.to_string())?)?;
            self.set_free_elements(elements)?;
        }
        self.layers = layers;
        if let Some(p) = parts {
            self.field_parts = p;
        }
        if let Some(p) = spec.paused {
            self.paused = p;
        }
        if let Some(s) = spec.speed {
            self.steps_per_frame = s.clamp(1, super::action::MAX_STEPS_PER_FRAME);
        }
        if let Some(on) = spec.ghost {
            self.set_ghost(on)?;
        }
        if let Some(list) = &spec.elements {
            self.set_free_elements(list.clone())?;
        }
        if let Some(allow) = spec.allow_elements {
            self.allow_free_elements = allow;
        }
        if let Some(run) = spec.run_s {
            self.run_for(run)?;
        }
        Ok(())
    }

    /// Run `seconds` of simulated time at once (the ghost in step), stopping early when the run
    /// and the ghost are both over. A finished run is not restarted.
    pub fn run_for(&mut self, seconds: f64) -> Result<()> {
        let dt = self.sim.scenario().sim.dt;
        let steps = (seconds.clamp(0.0, MAX_RUN_S) / dt).round() as u64;
        for _ in 0..steps {
            self.ghost_follow();
            let ghost_running = self.ghost_steps(1)?;
            if self.sim.status() == Status::Running {
                self.sim.step()?;
            } else if !ghost_running {
                break;
            }
        }
        self.refresh();
        Ok(())
    }
}

/// A question about the session's state whose answer is a JSON value.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Check {
    /// Which side of obstacle `obstacle` the leader goes, over its trail and predicted path:
    /// `left`, `right`, `through` (the plan does not know it) or `none` (not near it).
    LeaderSide {
        /// The obstacle.
        obstacle: usize,
    },
    /// The run's state: `running`, `reached`, `stalled`, `followers-late` or `timeout`.
    Status,
    /// The APF ghost's state (`off` while it is off).
    GhostState,
    /// Re-plans so far.
    Replans,
    /// Bodies in the flow the leader rides (contours the planner panelled).
    Bodies,
    /// Whether a body of the flow stands for obstacle `obstacle`.
    ObstacleSeen {
        /// The obstacle.
        obstacle: usize,
    },
    /// Whether obstacle `obstacle` moves.
    ObstacleMoving {
        /// The obstacle.
        obstacle: usize,
    },
    /// A scenario value by JSON path.
    Param {
        /// The path, e.g. `control.follower_law`.
        path: String,
    },
    /// The circulation the planner uses for obstacle `obstacle` (m^2/s; null before seen).
    Circulation {
        /// The obstacle.
        obstacle: usize,
    },
    /// The max velocity error (relative to U) of the scene's panel method on its cylinder at
    /// the panel count the planner uses.
    AccuracyError,
    /// The error at `n` panels over the error at `2 n`, with the scene's method.
    AccuracyRatio {
        /// Panels.
        n: usize,
    },
    /// The largest normal velocity through body 0's panels (relative to U) of the flow's
    /// `parts` (`sum`, `freestream+sink`, ...), at the panel midpoints.
    NormalFlow {
        /// Which parts of the flow.
        parts: String,
    },
    /// Stagnation points of the drawn flow in the arena, of `of` kind (`free`, `attachment`,
    /// `separation`; all when not given).
    StagnationCount {
        /// The kind.
        of: Option<String>,
    },
    /// Where the free stagnation point nearest the target lies, seen along the freestream:
    /// `downstream`, `upstream`, `beside` or `none`.
    StagnationFromTarget,
    /// The distance (m) from the target to the nearest free stagnation point (null: none).
    StagnationDistance,
    /// On which side of free element `element` the drawn flow is faster, `r` metres to the
    /// left and right of it across the freestream: `left`, `right` or `equal`.
    FasterSide {
        /// The element.
        element: usize,
        /// How far to either side (m).
        r: f64,
    },
    /// Whether the free elements and the sink make a closed body: a source upstream of the
    /// target whose flux matches the sink's within 10 %.
    ClosedBody,
    /// Robots in the run.
    Robots,
    /// The smallest gap between a robot body and an obstacle so far (m).
    MinClearance,
    /// The largest spread across the way of travel (m) of the robots when each crossed the
    /// line `y` (m): small when they passed it in single file.
    SpreadAt {
        /// The line's height (m).
        y: f64,
    },
}

/// How a check's value is compared.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Want {
    /// Equal to this value.
    Eq(Value),
    /// A number less than this.
    Lt(f64),
    /// A number greater than this.
    Gt(f64),
    /// A number in `[lo, hi]`.
    Between(f64, f64),
    /// One of these values.
    In(Vec<Value>),
}

impl Want {
    /// Whether `v` is what is wanted.
    pub fn met(&self, v: &Value) -> bool {
        let num = v.as_f64();
        match self {
            Want::Eq(w) => w == v,
            Want::Lt(x) => num.is_some_and(|n| n < *x),
            Want::Gt(x) => num.is_some_and(|n| n > *x),
            Want::Between(lo, hi) => num.is_some_and(|n| (*lo..=*hi).contains(&n)),
            Want::In(list) => list.contains(v),
        }
    }
}

/// A check and what it should give: a task, or what a prediction's answer claims.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// The question.
    pub check: Check,
    /// The wanted answer.
    pub want: Want,
}

/// A goal's verdict now.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Verdict {
    /// The check's value.
    pub value: Value,
    /// Whether it is the wanted one.
    pub met: bool,
}

fn status_name(s: Status) -> &'static str {
    match s {
        Status::Running => "running",
        Status::Reached => "reached",
        Status::Stalled => "stalled",
        Status::FollowersLate => "followers-late",
        Status::Timeout => "timeout",
    }
}

impl Session {
    /// The value of `check` now.
    pub fn check(&mut self, check: &Check) -> Result<Value> {
        let sim = &self.sim;
        let sc = sim.scenario();
        let obstacle = |k: usize| {
            sc.obstacles
                .get(k)
                .ok_or_else(|| Error::InvalidArgument(format!("no obstacle {k}")))
        };
        Ok(match check {
            Check::LeaderSide { obstacle: k } => {
                let shape = obstacle(*k)?.shape();
                let trail = sim.trails.first().map_or(&[][..], Vec::as_slice);
                // The trail thinned to about 5 cm, then the predicted path ahead.
                let mut path: Vec<DVec2> = Vec::new();
                for &p in trail.iter().chain(self.predicted()) {
                    if path.last().is_none_or(|q: &DVec2| q.distance(p) >= 0.05) {
                        path.push(p);
                    }
                }
                let side = super::describe::passing_side(&path, &shape);
                Value::from(side.map_or("none", |(s, _)| s.name()))
            }
            Check::Status => Value::from(status_name(sim.status())),
            Check::GhostState => Value::from(self.ghost().map_or("off", |g| g.readout().state)),
            Check::Replans => Value::from(sim.events.len()),
            Check::Bodies => Value::from(sim.bodies().len()),
            Check::ObstacleSeen { obstacle: k } => {
                obstacle(*k)?;
                let seen = self
                    .circulation_readout(*k)
                    .is_some_and(|r| !r.bodies.is_empty());
                Value::from(seen)
            }
            Check::ObstacleMoving { obstacle: k } => Value::from(obstacle(*k)?.motion.is_some()),
            Check::Param { path } => {
                let mut json = serde_json::to_value(self.current_scenario())
                    .map_err(|e| Error::InvalidArgument(format!("scenario to JSON: {e}")))?;
                super::json_path_mut(&mut json, path)
                    .map(|v| v.take())
                    .ok_or_else(|| Error::scenario(path, "no such setting"))?
            }
            Check::Circulation { obstacle: k } => {
                obstacle(*k)?;
                let used = self.circulation_readout(*k).and_then(|r| r.used);
                used.map_or(Value::Null, Value::from)
            }
            Check::AccuracyError => {
                let n = scene_panels(sc)?;
                Value::from(cylinder_case(sc)?.max_error(sc.flow.method, n)?)
            }
            Check::AccuracyRatio { n } => {
                let case = cylinder_case(sc)?;
                let coarse = case.max_error(sc.flow.method, *n)?;
                let fine = case.max_error(sc.flow.method, 2 * n)?;
                Value::from(coarse / fine)
            }
            Check::NormalFlow { parts } => {
                let parts = FieldParts::parse(parts)?;
                let flow = sim.flow();
                let u = flow.freestream.length().max(1e-9);
                let mut worst: f64 = 0.0;
                // Panels are stored body by body: body 0's come first.
                let first = flow.bodies.first().map_or(0, |b| b.panel_count());
                for (k, (_, e)) in flow.panels().enumerate().take(first) {
                    let (a, b) = match *e {
                        crate::panel::Element::Panel { a, b, .. }
                        | crate::panel::Element::LinearVortex { a, b, .. } => (a, b),
                        _ => continue,
                    };
                    let mid = 0.5 * (a + b);
                    let normal = crate::geometry::perp(b - a).normalize_or_zero();
                    let v = if parts == FieldParts::SUM {
                        flow.velocity_on_panel(k).unwrap_or(DVec2::ZERO)
                    } else {
                        let split = flow.velocity_parts(mid);
                        let mut v = DVec2::ZERO;
                        if parts.freestream {
                            v += split.freestream;
                        }
                        if parts.sink {
                            v += split.sink;
                        }
                        if parts.panels {
                            v += split.panels;
                        }
                        v
                    };
                    worst = worst.max(v.dot(normal).abs() / u);
                }
                Value::from(worst)
            }
            Check::StagnationCount { of } => {
                let kind = match of.as_deref() {
                    None => None,
                    Some("free") => Some(StagnationKind::Free),
                    Some("attachment") => Some(StagnationKind::Attachment),
                    Some("separation") => Some(StagnationKind::Separation),
                    Some(other) => {
                        return Err(Error::InvalidArgument(format!(
                            "no stagnation kind '{other}' (free, attachment, separation)"
                        )));
                    }
                };
                let n = self
                    .drawn_stagnation_points()
                    .iter()
                    .filter(|p| kind.is_none_or(|k| p.kind == k))
                    .count();
                Value::from(n)
            }
            Check::StagnationFromTarget | Check::StagnationDistance => {
                let target = sc.target.0;
                let dir = self.drawn_flow_cached().freestream.normalize_or_zero();
                let nearest = self
                    .drawn_stagnation_points()
                    .into_iter()
                    .filter(|p| p.kind == StagnationKind::Free)
                    .map(|p| p.position)
                    .min_by(|a, b| a.distance(target).total_cmp(&b.distance(target)));
                match (check, nearest) {
                    (Check::StagnationDistance, p) => {
                        p.map_or(Value::Null, |p| Value::from(p.distance(target)))
                    }
                    (_, None) => Value::from("none"),
                    (_, Some(p)) => {
                        let along = (p - target).dot(dir);
                        let across = (p - target).perp_dot(dir).abs();
                        Value::from(if across > along.abs() {
                            "beside"
                        } else if along > 0.0 {
                            "downstream"
                        } else {
                            "upstream"
                        })
                    }
                }
            }
            Check::FasterSide { element, r } => {
                let e = *self
                    .free_elements()
                    .get(*element)
                    .ok_or_else(|| Error::InvalidArgument(format!("no element {element}")))?;
                let flow = self.drawn_flow();
                let dir = flow.freestream.normalize_or_zero();
                // Left of the freestream direction is +perp.
                let left = flow.velocity(e.at() + crate::geometry::perp(dir) * *r).length();
                let right = flow.velocity(e.at() - crate::geometry::perp(dir) * *r).length();
                Value::from(if (left - right).abs() < 1e-9 * (left + right) {
                    "equal"
                } else if left > right {
                    "left"
                } else {
                    "right"
                })
            }
            Check::ClosedBody => {
                let sink = sc.flow.sink_strength;
                let target = sc.target.0;
                let dir = self.drawn_flow_cached().freestream.normalize_or_zero();
                let closed = sink > 0.0
                    && self.free_elements().iter().any(|e| {
                        e.kind == ElementKind::Source
                            && (e.strength - sink).abs() <= 0.1 * sink
                            && (e.at() - target).dot(dir) < -0.2
                    });
                Value::from(closed)
            }
            Check::Robots => Value::from(sim.robots().len()),
            Check::MinClearance => {
                let min = sim
                    .log
                    .iter()
                    .map(|r| r.clearance_m)
                    .fold(f64::INFINITY, f64::min);
                if min.is_finite() {
                    Value::from(min)
                } else {
                    Value::Null
                }
            }
            Check::SpreadAt { y } => {
                let xs: Vec<f64> = sim
                    .trails
                    .iter()
                    .filter_map(|t| {
                        t.windows(2)
                            .find(|w| (w[0].y - y) * (w[1].y - y) <= 0.0 && w[0].y != w[1].y)
                            .map(|w| {
                                let s = (y - w[0].y) / (w[1].y - w[0].y);
                                w[0].x + s * (w[1].x - w[0].x)
                            })
                    })
                    .collect();
                if xs.len() < sim.trails.len() {
                    Value::Null
                } else {
                    let (lo, hi) = xs
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                            (lo.min(x), hi.max(x))
                        });
                    Value::from(hi - lo)
                }
            }
        })
    }

    /// The verdict of `goal` now.
    pub fn verdict(&mut self, goal: &Goal) -> Result<Verdict> {
        let value = self.check(&goal.check)?;
        let met = goal.want.met(&value);
        Ok(Verdict { value, met })
    }

    /// The stagnation points of the drawn flow (free elements included), inside the arena.
    pub fn drawn_stagnation_points(&mut self) -> Vec<crate::panel::stagnation::StagnationPoint> {
        let a = &self.sim.scenario().arena;
        let bounds = (a.min.0, a.max.0);
        crate::panel::stagnation::stagnation_points(self.drawn_flow(), bounds)
    }
}

/// One edit of a step's worked example (a task met the way a student could meet it).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "do", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Edit {
    /// Move obstacle `obstacle` by `by` (m).
    Move {
        /// The obstacle.
        obstacle: usize,
        /// How far (m).
        by: [f64; 2],
    },
    /// Move the target by `by` (m).
    MoveTarget {
        /// How far (m).
        by: [f64; 2],
    },
    /// Set a scenario value (the run restarts).
    Param {
        /// JSON path.
        path: String,
        /// The value.
        value: Value,
    },
    /// Give obstacle `obstacle` its own circulation (null: the policy's).
    Circulation {
        /// The obstacle.
        obstacle: usize,
        /// m^2/s.
        value: Option<f64>,
    },
    /// Move obstacle `obstacle` at `velocity` (m/s).
    Motion {
        /// The obstacle.
        obstacle: usize,
        /// m/s.
        velocity: [f64; 2],
    },
    /// Add a free element.
    AddElement {
        /// Vortex or source.
        kind: ElementKind,
        /// Where (m).
        at: [f64; 2],
        /// m^2/s.
        strength: f64,
    },
    /// Change free element `index`.
    Element {
        /// Which.
        index: usize,
        /// New place (m).
        at: Option<[f64; 2]>,
        /// New strength (m^2/s).
        strength: Option<f64>,
    },
    /// The formation rebuilt with `n` robots.
    FormationSize {
        /// Robots.
        n: usize,
    },
    /// Run this long (s of simulated time).
    Run {
        /// Seconds.
        seconds: f64,
    },
}

impl Session {
    /// Make `edit`.
    pub fn apply_edit(&mut self, edit: &Edit) -> Result<()> {
        match edit {
            Edit::Move { obstacle, by } => {
                let mut o = self.obstacle(*obstacle)?;
                o.translate(DVec2::from_array(*by));
                self.sim.set_obstacle(*obstacle, o)?;
                self.refresh();
            }
            Edit::MoveTarget { by } => {
                self.sim
                    .set_target(self.sim.scenario().target.0 + DVec2::from_array(*by))?;
                self.refresh();
            }
            Edit::Param { path, value } => self.set_param(path, &value.to_string())?,
            Edit::Circulation { obstacle, value } => {
                self.set_obstacle_circulation(*obstacle, *value)?;
                self.refresh();
            }
            Edit::Motion { obstacle, velocity } => {
                self.set_velocity(*obstacle, DVec2::from_array(*velocity), 0.0)?
            }
            Edit::AddElement { kind, at, strength } => {
                self.add_free_element(*kind, DVec2::from_array(*at), *strength)?;
            }
            Edit::Element {
                index,
                at,
                strength,
            } => {
                if let Some(s) = strength {
                    self.set_free_strength(*index, *s)?;
                }
                if let Some(p) = at {
                    self.move_free_element(*index, DVec2::from_array(*p))?;
                }
            }
            Edit::FormationSize { n } => self.set_formation_size(*n)?,
            Edit::Run { seconds } => self.run_for(*seconds)?,
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(json: &str) -> SceneSpec {
        serde_json::from_str(json).unwrap()
    }

    fn goal(json: &str) -> Goal {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn a_scene_loads_with_params_layers_and_a_fresh_view() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        s.field_parts = FieldParts::parse("sink").unwrap();
        s.apply_scene(&spec(
            r#"{"preset": "cylinder", "params": {"flow.circulation": "none"},
                "layers": {"robots": false, "stagnation": true}, "paused": true, "speed": 5}"#,
        ))
        .unwrap();
        assert_eq!(s.sim.scenario().name, "cylinder");
        assert_eq!(
            s.sim.scenario().flow.circulation,
            crate::panel::CirculationPolicy::Named(crate::panel::CirculationName::None)
        );
        assert!(!s.layers.contains(Layer::Robots) && s.layers.contains(Layer::Stagnation));
        assert!(s.layers.contains(Layer::Particles));
        assert_eq!(s.field_parts, FieldParts::SUM, "a new scene shows the sum");
        assert!(s.paused && s.steps_per_frame == 5);
        // A step without a scene changes only what it names.
        s.apply_scene(&spec(r#"{"layers": {"robots": true}, "parts": "panels"}"#))
            .unwrap();
        assert!(s.layers.contains(Layer::Robots) && s.layers.contains(Layer::Stagnation));
        assert_eq!(s.field_parts.name(), "panels");
        // A bad spec changes nothing.
        let before = s.current_scenario();
        assert!(s.apply_scene(&spec(r#"{"preset": "nope"}"#)).is_err());
        assert!(s.apply_scene(&spec(r#"{"layers": {"nope": true}}"#)).is_err());
        assert!(
            s.apply_scene(&spec(r#"{"params": {"control.k_leader": -1}}"#))
                .is_err()
        );
        assert_eq!(s.current_scenario(), before);
        assert!(serde_json::from_str::<SceneSpec>(r#"{"presett": "x"}"#).is_err());
    }

    #[test]
    fn checks_read_the_simulation_and_wants_compare() {
        let mut s = Session::new(presets::preset("cylinder").unwrap(), None).unwrap();
        s.tick(0.0).unwrap();
        let right = goal(r#"{"check": {"kind": "leader-side", "obstacle": 0}, "want": {"eq": "right"}}"#);
        assert!(s.verdict(&right).unwrap().met, "circulation +2: round the right");
        s.apply_edit(&Edit::Circulation {
            obstacle: 0,
            value: Some(-2.0),
        })
        .unwrap();
        let v = s.verdict(&right).unwrap();
        assert_eq!((v.value, v.met), (Value::from("left"), false));
        let seen = goal(r#"{"check": {"kind": "obstacle-seen", "obstacle": 0}, "want": {"eq": true}}"#);
        assert!(s.verdict(&seen).unwrap().met, "the map is known");
        assert!(s.check(&Check::ObstacleSeen { obstacle: 3 }).is_err());
        let status = s.check(&Check::Status).unwrap();
        assert_eq!(status, Value::from("running"));
        assert_eq!(s.check(&Check::GhostState).unwrap(), Value::from("off"));
        assert_eq!(
            s.check(&Check::Param {
                path: "flow.method".into()
            })
            .unwrap(),
            Value::from("linear-vortex")
        );
        let n = s.check(&Check::NormalFlow { parts: "sum".into() }).unwrap();
        let without = s
            .check(&Check::NormalFlow {
                parts: "freestream+sink".into(),
            })
            .unwrap();
        assert!(n.as_f64().unwrap() < 1e-6, "no flow through the panels: {n}");
        assert!(without.as_f64().unwrap() > 0.5, "without them: {without}");
        assert!(Want::Between(1.0, 2.0).met(&Value::from(1.5)));
        assert!(!Want::Lt(1.0).met(&Value::from("x")));
        assert!(Want::In(vec![Value::from("a"), Value::from(1)]).met(&Value::from(1)));
    }

    #[test]
    fn a_run_stops_when_it_is_over_and_is_not_restarted() {
        let mut s = Session::new(presets::preset("cylinder").unwrap(), None).unwrap();
        s.run_for(MAX_RUN_S).unwrap();
        assert_eq!(s.check(&Check::Status).unwrap(), Value::from("reached"));
        let t = s.sim.time_s();
        s.run_for(10.0).unwrap();
        assert_eq!(s.sim.time_s(), t);
        let clear = s.check(&Check::MinClearance).unwrap().as_f64().unwrap();
        assert!(clear > 0.05, "{clear}");
    }
}
