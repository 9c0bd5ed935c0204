//! The page's lessons (`www/lesson.js` drives them from `www/lessons.json`): a step's scene,
//! the checks its tasks and predictions read from the simulation, a worked example's edits,
//! the free elements of the first lesson, the scene described in words for the live region,
//! the keyboard's selection and the key list for the help.

use super::App;
use super::dom::js_err;
use crate::session::Focus;
use crate::session::action::Action;
use crate::session::describe::Description;
use crate::session::elements::ElementKind;
use crate::session::lesson::{Edit, Goal, SceneSpec};
use crate::session::readout;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// The keyboard's selection as the page reads it.
#[derive(Serialize)]
struct FocusReadout {
    /// `obstacle`, `element`, `target` or `robot`.
    kind: &'static str,
    /// Its index (0 for the target).
    index: usize,
    /// Its name (`box`, `vortex`, `leader`, ...).
    name: String,
    /// Where it is (m).
    position: Option<[f64; 2]>,
}

#[wasm_bindgen]
impl App {
    /// Set a lesson step's scene, given as JSON (see `SceneSpec`: `preset` or `scenario`,
    /// `params`, `layers`, `parts`, `paused`, `speed`, `ghost`, `elements`,
    /// `allow_elements`, `run_s`). A bad spec is refused with the reason and changes nothing.
    pub fn apply_scene(&self, spec: &str) -> Result<(), JsValue> {
        let spec = SceneSpec::from_json_text(spec).map_err(js_err)?;
        let loads = spec.loads() || !spec.params.is_empty();
        self.shared
            .with_session("apply_scene", |s| s.apply_scene(&spec))?
            .map_err(js_err)?;
        self.shared.narrator.borrow_mut().restart();
        self.shared.redraw(loads);
        Ok(())
    }

    /// The verdicts of goals given as JSON, one `{"check": {...}, "want": {...}}` or a list
    /// of them, as a JSON list of `{"value", "met"}`.
    pub fn lesson_verdict(&self, goals: &str) -> Result<String, JsValue> {
        let goals = Goal::list_from_json_text(goals).map_err(js_err)?;
        self.shared
            .with_session("lesson_verdict", |s| {
                goals
                    .iter()
                    .map(|g| s.verdict(g))
                    .collect::<crate::Result<Vec<_>>>()
                    .and_then(|v| readout::to_json(&v))
            })?
            .map_err(js_err)
    }

    /// Make the edits of a worked example, given as a JSON list (`[{"do": "move", ...}]`); the
    /// first one refused stops the list and says why.
    pub fn lesson_edit(&self, edits: &str) -> Result<(), JsValue> {
        let edits = Edit::list_from_json_text(edits).map_err(js_err)?;
        self.shared.redraw(false);
        self.shared
            .with_session("lesson_edit", |s| {
                edits.iter().try_for_each(|e| s.apply_edit(e))
            })?
            .map_err(js_err)
    }

    /// The scene in one sentence (what the live region says).
    pub fn describe(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("describe", |s| Description::of(s).text())
    }

    /// What the keyboard selected, in words, with its keys.
    pub fn describe_focus(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("describe_focus", |s| s.describe_focus())
    }

    /// The keyboard's selection as JSON `{"kind", "index", "name", "position"}`, or `null`.
    pub fn focus(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("focus", |s| {
                let Some(f) = s.focus() else {
                    return Ok("null".to_string());
                };
                let (kind, index) = match f {
                    Focus::Obstacle(k) => ("obstacle", k),
                    Focus::Element(k) => ("element", k),
                    Focus::Target => ("target", 0),
                    Focus::Robot(k) => ("robot", k),
                };
                readout::to_json(&FocusReadout {
                    kind,
                    index,
                    name: s.focus_name(f),
                    position: s.focus_position(f).map(|p| p.to_array()),
                })
            })?
            .map_err(js_err)
    }

    /// Every key of the one key map with what it does, as JSON `[[keys, what], ...]`.
    pub fn keys(&self) -> Result<String, JsValue> {
        readout::to_json(&Action::KEYS.to_vec()).map_err(js_err)
    }

    /// Add a free vortex or source (`kind`) near the middle of the arena, selected; returns its
    /// index. Refused where the scene does not allow free elements.
    pub fn add_element(&self, kind: &str) -> Result<usize, JsValue> {
        let kind = ElementKind::from_name(kind).map_err(js_err)?;
        self.shared
            .with_session("add_element", |s| {
                if !s.allow_free_elements {
                    return Err(crate::Error::InvalidArgument(
                        "free elements belong to the first lesson".into(),
                    ));
                }
                s.add_free_element_somewhere(kind)
            })?
            .map_err(js_err)
    }

    /// Set free element `k`'s strength (m^2/s).
    pub fn set_element_strength(&self, k: usize, strength: f64) -> Result<(), JsValue> {
        self.shared
            .with_session("set_element_strength", |s| s.set_free_strength(k, strength))?
            .map_err(js_err)
    }

    /// The free elements as JSON `[{"kind", "position", "strength"}]`.
    pub fn elements(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("elements", |s| readout::to_json(&s.free_elements()))?
            .map_err(js_err)
    }

    /// Fling the selected obstacle as the `f` key does (along its last key move, or across the
    /// leader's way); refused when no obstacle is selected.
    pub fn fling_selected(&self) -> Result<(), JsValue> {
        self.act_on_selected("fling_selected", Action::FlingSelected)?;
        self.shared.redraw(false);
        Ok(())
    }

    /// Stop (or start) the particles' motion; the picture keeps their streaks.
    pub fn set_particles_paused(&self, paused: bool) -> Result<(), JsValue> {
        self.shared
            .with_session("set_particles_paused", |s| s.particles_paused = paused)
    }

    /// Whether the particles stand still.
    pub fn particles_paused(&self) -> bool {
        self.shared
            .with_session("particles_paused", |s| s.particles_paused)
            .unwrap_or(false)
    }

    /// The names of the layers that are on.
    pub fn layers_on(&self) -> Result<Vec<String>, JsValue> {
        self.shared.with_session("layers_on", |s| {
            s.layers.iter().map(|l| l.name().to_string()).collect()
        })
    }
}
