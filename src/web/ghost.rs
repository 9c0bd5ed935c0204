//! The page's planner comparison: switch the APF ghost on or off and read its state and path
//! (the `#ghost-status` read-out is written each frame by the frame loop).

use super::App;
use super::dom::js_err;
use crate::session::readout;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
impl App {
    /// Switch the APF ghost leader on (the run restarts with it) or off.
    pub fn set_ghost(&self, on: bool) -> Result<(), JsValue> {
        self.shared
            .with_session("set_ghost", |s| s.set_ghost(on))?
            .map_err(js_err)
    }

    /// The ghost's state as JSON `{"state", "time_s", "position", "stalled_at", "path_points",
    /// "text"}`, or `null` while it is off.
    pub fn ghost_status(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("ghost_status", |s| match s.ghost() {
                Some(g) => readout::to_json(&g.readout()),
                None => Ok("null".to_string()),
            })?
            .map_err(js_err)
    }

    /// The ghost leader's path as a flat `[x0, y0, x1, y1, ...]` list (m); empty while off.
    pub fn ghost_path(&self) -> Result<Vec<f64>, JsValue> {
        self.shared.with_session("ghost_path", |s| {
            s.ghost().map_or_else(Vec::new, |g| {
                g.path().iter().flat_map(|q| [q.x, q.y]).collect()
            })
        })
    }
}
