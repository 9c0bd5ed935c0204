//! The page's accuracy lesson: the max velocity error of the panel methods against the exact
//! flow past the scene's cylinder (see [`crate::panel::accuracy`]), computed on demand.

use super::App;
use super::dom::js_err;
use crate::panel::accuracy::CURVE_PANELS;
use crate::session::readout;
use crate::sim::cylinder_case::{cylinder_case, scene_panels};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// One method's error at one panel count.
#[derive(Serialize)]
struct PointError {
    n: usize,
    method: &'static str,
    max_error: f64,
}

#[wasm_bindgen]
impl App {
    /// The max velocity error (relative to the freestream speed) of the scene's panel method
    /// with `n` panels on the scene's cylinder, as JSON `{"n", "method", "max_error"}`; refused
    /// (with the reason) in a scene without a circular obstacle or for `n` outside 8 to 1024.
    pub fn accuracy_error(&self, n: usize) -> Result<String, JsValue> {
        self.shared
            .with_session("accuracy_error", |s| {
                let sc = s.sim.scenario();
                let method = sc.flow.method;
                let max_error = cylinder_case(sc)?.max_error(method, n)?;
                readout::to_json(&PointError {
                    n,
                    method: method.name(),
                    max_error,
                })
            })?
            .map_err(js_err)
    }

    /// Every method's error at N = 8, 16, ..., 256 panels on the scene's cylinder, as JSON
    /// `{"case", "ring_radius_m", "methods": [{"name", "n": [...], "max_error": [...]}]}`.
    pub fn accuracy_curve(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("accuracy_curve", |s| {
                readout::to_json(&cylinder_case(s.sim.scenario())?.curve(&CURVE_PANELS)?)
            })?
            .map_err(js_err)
    }

    /// The number of panels the scene's planner puts on its cylinder.
    pub fn accuracy_scene_panels(&self) -> Result<usize, JsValue> {
        self.shared
            .with_session("accuracy_scene_panels", |s| scene_panels(s.sim.scenario()))?
            .map_err(js_err)
    }
}
