//! The edits of a lesson step's worked example: a task met the way a student could meet it
//! (the tests and the teacher's guide use them).

use super::read::{self, Obj};
use crate::error::{Error, Result};
use crate::session::Session;
use crate::session::elements::ElementKind;
use glam::DVec2;
use serde_json::Value;

/// One edit of a step's worked example (a task met the way a student could meet it).
#[derive(Clone, Debug, PartialEq)]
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

impl Edit {
    /// Read an edit from JSON: `{"do": "move", "obstacle": 0, "by": [x, y]}` and the like,
    /// named as the variants in kebab case.
    pub fn from_json(v: &Value) -> Result<Edit> {
        let what = v.get("do").and_then(Value::as_str).unwrap_or("");
        let keys: &[&str] = match what {
            "move" => &["do", "obstacle", "by"],
            "move-target" => &["do", "by"],
            "param" => &["do", "path", "value"],
            "circulation" => &["do", "obstacle", "value"],
            "motion" => &["do", "obstacle", "velocity"],
            "add-element" => &["do", "kind", "at", "strength"],
            "element" => &["do", "index", "at", "strength"],
            "formation-size" => &["do", "n"],
            "run" => &["do", "seconds"],
            _ => &["do"],
        };
        let o = Obj::of("edit", v, keys)?;
        Ok(match what {
            "move" => Edit::Move {
                obstacle: o.usize("obstacle")?,
                by: o.point("by")?,
            },
            "move-target" => Edit::MoveTarget { by: o.point("by")? },
            "param" => Edit::Param {
                path: o.str("path")?.to_string(),
                value: o.need("value")?.clone(),
            },
            "circulation" => Edit::Circulation {
                obstacle: o.usize("obstacle")?,
                value: o.opt_f64("value")?,
            },
            "motion" => Edit::Motion {
                obstacle: o.usize("obstacle")?,
                velocity: o.point("velocity")?,
            },
            "add-element" => Edit::AddElement {
                kind: ElementKind::from_name(o.str("kind")?)?,
                at: o.point("at")?,
                strength: o.f64("strength")?,
            },
            "element" => Edit::Element {
                index: o.usize("index")?,
                at: o.opt_point("at")?,
                strength: o.opt_f64("strength")?,
            },
            "formation-size" => Edit::FormationSize { n: o.usize("n")? },
            "run" => Edit::Run {
                seconds: o.f64("seconds")?,
            },
            other => {
                return Err(Error::InvalidArgument(format!(
                    "edit.do: no edit '{other}'"
                )));
            }
        })
    }

    /// Read a list of edits from JSON text.
    pub fn list_from_json_text(text: &str) -> Result<Vec<Edit>> {
        match read::parse("edits", text)? {
            Value::Array(list) => list.iter().map(Edit::from_json).collect(),
            one => Ok(vec![Edit::from_json(&one)?]),
        }
    }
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
