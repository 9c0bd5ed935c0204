//! What a lesson step asks of the session, in data (`www/lessons.json` holds the lessons; the
//! page hands these parts to the app as JSON): the scene a step sets ([`SceneSpec`]), the
//! question a task or a prediction asks of the simulation's own state ([`Check`], compared
//! by [`Want`]), and edits a step's worked example makes ([`Edit`]). The page and the tests
//! read the same definitions through the same code, so a prediction's stated answer is checked
//! against what the simulation then does (`tests/sim/lessons.rs`).

mod check;
mod edit;
mod read;

pub use check::{Check, Goal, Verdict, Want};
pub use edit::Edit;

use super::elements::FreeElement;
use super::superposition::FieldParts;
use super::{Layer, Layers, Session};
use crate::error::{Error, Result};
use crate::sim::Status;
use crate::sim::presets;
use crate::sim::scenario::Scenario;
use read::Obj;
use serde_json::Value;

/// The longest run a step or an edit may ask for (s of simulated time).
pub const MAX_RUN_S: f64 = 600.0;

/// The scene a lesson step sets. With `preset` or `scenario` a new scene is loaded (with the
/// `params` changed) and the view starts afresh: default layers, the full flow, no free
/// elements, no ghost; otherwise only what is given changes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneSpec {
    /// A built-in scenario.
    pub preset: Option<String>,
    /// A scenario written out in full (the scenario format).
    pub scenario: Option<Value>,
    /// Scenario values by JSON path (`flow.circulation`, `control.follower_law`), in order.
    pub params: Vec<(String, Value)>,
    /// Layers switched on or off by name, in order.
    pub layers: Vec<(String, bool)>,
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

/// The keys a scene may have.
const SCENE_KEYS: [&str; 12] = [
    "preset",
    "scenario",
    "params",
    "layers",
    "parts",
    "paused",
    "speed",
    "ghost",
    "elements",
    "allow_elements",
    "run_s",
    "note",
];

impl SceneSpec {
    /// Read a scene from JSON text (see the fields; `note` is free text for authors).
    pub fn from_json_text(text: &str) -> Result<SceneSpec> {
        Self::from_json(&read::parse("scene", text)?)
    }

    /// Read a scene from a parsed JSON object.
    pub fn from_json(v: &Value) -> Result<SceneSpec> {
        let o = Obj::of("scene", v, &SCENE_KEYS)?;
        let mut layers = Vec::new();
        for (name, on) in o.entries("layers")? {
            let on = on.as_bool().ok_or_else(|| {
                Error::InvalidArgument(format!("scene.layers.{name}: expected true or false"))
            })?;
            layers.push((name.clone(), on));
        }
        let elements = match o.opt_list("elements")? {
            None => None,
            Some(list) => Some(
                list.iter()
                    .map(FreeElement::from_json)
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let speed = match o.get("speed") {
            None => None,
            Some(_) => Some(u32::try_from(o.usize("speed")?).unwrap_or(u32::MAX)),
        };
        Ok(SceneSpec {
            preset: o.opt_str("preset")?.map(String::from),
            scenario: o.get("scenario").cloned(),
            params: o
                .entries("params")?
                .into_iter()
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
            layers,
            parts: o.opt_str("parts")?.map(String::from),
            paused: o.opt_bool("paused")?,
            speed,
            ghost: o.opt_bool("ghost")?,
            elements,
            allow_elements: o.opt_bool("allow_elements")?,
            run_s: o.opt_f64("run_s")?,
        })
    }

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
        set_params(&mut json, &self.params)?;
        Scenario::from_json(&json.to_string()).map(Some)
    }
}

/// Set each of `params` (JSON path -> value) in the scenario `json`. A path may end in a key
/// its object leaves out (an obstacle's `circulation`); the scenario rules then check it.
fn set_params(json: &mut Value, params: &[(String, Value)]) -> Result<()> {
    for (path, value) in params {
        if let Some(slot) = super::json_path_mut(json, path) {
            *slot = value.clone();
            continue;
        }
        let (parent, key) = path
            .rsplit_once('.')
            .ok_or_else(|| Error::scenario(path, "no such setting"))?;
        let object = super::json_path_mut(json, parent)
            .and_then(Value::as_object_mut)
            .ok_or_else(|| Error::scenario(path, "no such setting"))?;
        object.insert(key.to_string(), value.clone());
    }
    Ok(())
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
            set_params(&mut json, &spec.params)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(json: &str) -> SceneSpec {
        SceneSpec::from_json_text(json).unwrap()
    }

    fn goal(json: &str) -> Goal {
        Goal::list_from_json_text(json).unwrap().remove(0)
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
        assert!(
            s.apply_scene(&spec(
                r#"{"preset": "cylinder", "params": {"obstacles[0].circulation": 11}}"#
            ))
            .is_err(),
            "the scenario rules check a key the scene adds"
        );
        assert!(
            s.apply_scene(&spec(r#"{"layers": {"nope": true}}"#))
                .is_err()
        );
        assert!(
            s.apply_scene(&spec(r#"{"params": {"control.k_leader": -1}}"#))
                .is_err()
        );
        assert_eq!(s.current_scenario(), before);
        assert!(SceneSpec::from_json_text(r#"{"presett": "x"}"#).is_err());
        assert!(SceneSpec::from_json_text(r#"{"layers": {"robots": 1}}"#).is_err());
        assert!(SceneSpec::from_json_text(r#"{"elements": [{"kind": "vortex"}]}"#).is_err());
    }

    #[test]
    fn checks_read_the_simulation_and_wants_compare() {
        let mut s = Session::new(presets::preset("cylinder").unwrap(), None).unwrap();
        s.tick(0.0).unwrap();
        let right =
            goal(r#"{"check": {"kind": "leader-side", "obstacle": 0}, "want": {"eq": "right"}}"#);
        assert!(
            s.verdict(&right).unwrap().met,
            "circulation +2: round the right"
        );
        s.apply_edit(&Edit::Circulation {
            obstacle: 0,
            value: Some(-2.0),
        })
        .unwrap();
        let v = s.verdict(&right).unwrap();
        assert_eq!((v.value, v.met), (Value::from("left"), false));
        let seen =
            goal(r#"{"check": {"kind": "obstacle-seen", "obstacle": 0}, "want": {"eq": true}}"#);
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
        let n = s
            .check(&Check::NormalFlow {
                parts: "sum".into(),
            })
            .unwrap();
        let without = s
            .check(&Check::NormalFlow {
                parts: "freestream+sink".into(),
            })
            .unwrap();
        assert!(
            n.as_f64().unwrap() < 1e-6,
            "no flow through the panels: {n}"
        );
        assert!(without.as_f64().unwrap() > 0.5, "without them: {without}");
        assert!(Want::Between(1.0, 2.0).met(&Value::from(1.5)));
        assert!(
            Goal::list_from_json_text(r#"{"check": {"kind": "nope"}, "want": {"eq": 1}}"#).is_err()
        );
        assert!(
            Goal::list_from_json_text(
                r#"{"check": {"kind": "status", "x": 1}, "want": {"eq": 1}}"#
            )
            .is_err()
        );
        assert!(
            Goal::list_from_json_text(
                r#"{"check": {"kind": "status"}, "want": {"eq": 1, "lt": 2}}"#
            )
            .is_err()
        );
        let edits = Edit::list_from_json_text(
            r#"[{"do": "move", "obstacle": 0, "by": [0.1, 0]}, {"do": "run", "seconds": 1}]"#,
        )
        .unwrap();
        assert_eq!(edits.len(), 2);
        assert!(Edit::list_from_json_text(r#"{"do": "fly"}"#).is_err());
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
