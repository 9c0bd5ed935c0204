//! The questions a lesson asks of the simulation's own state ([`Check`]), how the answer is
//! compared ([`Want`]) and the verdict ([`Verdict`]).

use super::read::{self, Obj};
use crate::error::{Error, Result};
use crate::panel::stagnation::StagnationKind;
use crate::session::Session;
use crate::session::elements::ElementKind;
use crate::session::superposition::FieldParts;
use crate::sim::Status;
use crate::sim::cylinder_case::{cylinder_case, scene_panels};
use glam::DVec2;
use serde_json::Value;

/// A question about the session's state whose answer is a JSON value.
#[derive(Clone, Debug, PartialEq)]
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
    /// The error at `n` panels over the error at `2 n`, with `method` (the scene's when not
    /// given).
    AccuracyRatio {
        /// Panels.
        n: usize,
        /// The panel method.
        method: Option<crate::panel::Method>,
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
    /// The length (m) of formation side `pair` (in `formation.distances` order) at the last
    /// logged step (null before the first).
    Side {
        /// The side's index.
        pair: usize,
    },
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

impl Check {
    /// Read a check from JSON: `{"kind": "leader-side", "obstacle": 0}` and the like, the
    /// kinds and fields named as the variants, in kebab case.
    pub fn from_json(v: &Value) -> Result<Check> {
        let kind = v.get("kind").and_then(Value::as_str).unwrap_or("");
        let keys: &[&str] = match kind {
            "leader-side" | "obstacle-seen" | "obstacle-moving" | "circulation" => {
                &["kind", "obstacle"]
            }
            "param" => &["kind", "path"],
            "accuracy-ratio" => &["kind", "n", "method"],
            "normal-flow" => &["kind", "parts"],
            "stagnation-count" => &["kind", "of"],
            "faster-side" => &["kind", "element", "r"],
            "spread-at" => &["kind", "y"],
            "side" => &["kind", "pair"],
            _ => &["kind"],
        };
        let o = Obj::of("check", v, keys)?;
        Ok(match kind {
            "leader-side" => Check::LeaderSide {
                obstacle: o.usize("obstacle")?,
            },
            "status" => Check::Status,
            "ghost-state" => Check::GhostState,
            "replans" => Check::Replans,
            "bodies" => Check::Bodies,
            "obstacle-seen" => Check::ObstacleSeen {
                obstacle: o.usize("obstacle")?,
            },
            "obstacle-moving" => Check::ObstacleMoving {
                obstacle: o.usize("obstacle")?,
            },
            "param" => Check::Param {
                path: o.str("path")?.to_string(),
            },
            "circulation" => Check::Circulation {
                obstacle: o.usize("obstacle")?,
            },
            "accuracy-error" => Check::AccuracyError,
            "accuracy-ratio" => Check::AccuracyRatio {
                n: o.usize("n")?,
                method: match o.opt_str("method")? {
                    None => None,
                    Some(name) => Some(
                        [
                            crate::panel::Method::LinearVortex,
                            crate::panel::Method::SourceVortex,
                            crate::panel::Method::LumpedVortex,
                        ]
                        .into_iter()
                        .find(|m| m.name() == name)
                        .ok_or_else(|| {
                            Error::InvalidArgument(format!("check.method: no method '{name}'"))
                        })?,
                    ),
                },
            },
            "normal-flow" => Check::NormalFlow {
                parts: o.str("parts")?.to_string(),
            },
            "stagnation-count" => Check::StagnationCount {
                of: o.opt_str("of")?.map(String::from),
            },
            "stagnation-from-target" => Check::StagnationFromTarget,
            "stagnation-distance" => Check::StagnationDistance,
            "faster-side" => Check::FasterSide {
                element: o.usize("element")?,
                r: o.f64("r")?,
            },
            "closed-body" => Check::ClosedBody,
            "side" => Check::Side {
                pair: o.usize("pair")?,
            },
            "robots" => Check::Robots,
            "min-clearance" => Check::MinClearance,
            "spread-at" => Check::SpreadAt { y: o.f64("y")? },
            other => {
                return Err(Error::InvalidArgument(format!(
                    "check.kind: no check '{other}'"
                )));
            }
        })
    }
}

/// How a check's value is compared.
#[derive(Clone, Debug, PartialEq)]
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
    /// Read a want from JSON: one of `{"eq": v}`, `{"lt": x}`, `{"gt": x}`,
    /// `{"between": [lo, hi]}`, `{"in": [v, ...]}`.
    pub fn from_json(v: &Value) -> Result<Want> {
        let o = Obj::of("want", v, &["eq", "lt", "gt", "between", "in"])?;
        let given = ["eq", "lt", "gt", "between", "in"]
            .into_iter()
            .filter(|k| v.get(*k).is_some())
            .count();
        if given != 1 {
            return Err(Error::InvalidArgument(
                "want: give exactly one of eq, lt, gt, between, in".into(),
            ));
        }
        Ok(if let Some(x) = v.get("eq") {
            Want::Eq(x.clone())
        } else if v.get("lt").is_some() {
            Want::Lt(o.f64("lt")?)
        } else if v.get("gt").is_some() {
            Want::Gt(o.f64("gt")?)
        } else if v.get("between").is_some() {
            let [lo, hi] = o.point("between")?;
            Want::Between(lo, hi)
        } else {
            let list = o.opt_list("in")?.cloned().unwrap_or_default();
            Want::In(list)
        })
    }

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
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    /// The question.
    pub check: Check,
    /// The wanted answer.
    pub want: Want,
}

impl Goal {
    /// Read a goal from JSON `{"check": {...}, "want": {...}}`.
    pub fn from_json(v: &Value) -> Result<Goal> {
        let o = Obj::of("goal", v, &["check", "want"])?;
        Ok(Goal {
            check: Check::from_json(o.need("check")?)?,
            want: Want::from_json(o.need("want")?)?,
        })
    }

    /// Read a goal, or a list of goals (all must be met), from JSON text.
    pub fn list_from_json_text(text: &str) -> Result<Vec<Goal>> {
        match read::parse("goals", text)? {
            Value::Array(list) => list.iter().map(Goal::from_json).collect(),
            one => Ok(vec![Goal::from_json(&one)?]),
        }
    }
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
                let trail = sim.trails().first().map_or(&[][..], Vec::as_slice);
                // The trail thinned to about 5 cm, then the predicted path ahead.
                let mut path: Vec<DVec2> = Vec::new();
                for &p in trail.iter().chain(self.predicted()) {
                    if path.last().is_none_or(|q: &DVec2| q.distance(p) >= 0.05) {
                        path.push(p);
                    }
                }
                let side = crate::session::describe::passing_side(&path, &shape);
                Value::from(side.map_or("none", |(s, _)| s.name()))
            }
            Check::Status => Value::from(status_name(sim.status())),
            Check::GhostState => Value::from(self.ghost().map_or("off", |g| g.readout().state)),
            Check::Replans => Value::from(sim.events().len()),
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
                crate::session::json_path_mut(&mut json, path)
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
            Check::AccuracyRatio { n, method } => {
                let case = cylinder_case(sc)?;
                let method = method.unwrap_or(sc.flow.method);
                let coarse = case.max_error(method, *n)?;
                let fine = case.max_error(method, 2 * n)?;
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
                let left = flow
                    .velocity(e.at() + crate::geometry::perp(dir) * *r)
                    .length();
                let right = flow
                    .velocity(e.at() - crate::geometry::perp(dir) * *r)
                    .length();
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
            Check::Side { pair } => sim
                .log()
                .last()
                .and_then(|r| r.distances_m.get(*pair).copied())
                .map_or(Value::Null, Value::from),
            Check::Robots => Value::from(sim.robots().len()),
            Check::MinClearance => {
                let min = sim
                    .log()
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
                    .trails()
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
                if xs.len() < sim.trails().len() {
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
