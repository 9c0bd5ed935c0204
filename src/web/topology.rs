//! The page's superposition and topology controls: which parts of the flow the field shows,
//! the stagnation points of the current flow, and the selected obstacle's own circulation
//! with the `auto` rule's value beside it.

use super::App;
use super::dom::js_err;
use crate::session::readout;
use crate::session::superposition::FieldParts;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
impl App {
    /// Show `name`'s parts of the flow in the field picture: `sum`, `freestream`, `sink` or
    /// `panels` (or several joined by `+`). The robots keep riding the full flow.
    pub fn set_field_parts(&self, name: &str) -> Result<(), JsValue> {
        let parts = FieldParts::parse(name).map_err(js_err)?;
        self.shared
            .with_session("set_field_parts", |s| s.field_parts = parts)?;
        self.shared.redraw(false);
        Ok(())
    }

    /// The parts the field picture shows (`sum`, or names joined by `+`).
    pub fn field_parts(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("field_parts", |s| s.field_parts.name())
    }

    /// The stagnation points of the current flow as JSON: a list of `{position: [x, y] (m,
    /// world), kind: "attachment" | "separation" | "free", body, incoming, outgoing}`.
    pub fn stagnation_points(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("stagnation_points", |s| {
                readout::to_json(&s.stagnation_points())
            })?
            .map_err(js_err)
    }

    /// How many stagnation points and dividing streamlines the stagnation layer draws now, as
    /// JSON `{points, dividing}` (zeros while the layer is off).
    pub fn topology_drawn(&self) -> Result<String, JsValue> {
        self.shared.with_session("topology_drawn", |s| {
            let (points, dividing) = s
                .topology()
                .map_or((0, 0), |t| (t.points.len(), t.dividing.len()));
            format!("{{\"points\":{points},\"dividing\":{dividing}}}")
        })
    }

    /// Give obstacle `k` its own circulation (m^2/s, counter-clockwise positive; `null`: the
    /// scenario policy's again) and re-solve at once.
    pub fn set_obstacle_circulation(&self, k: usize, value: Option<f64>) -> Result<(), JsValue> {
        self.shared
            .with_session("set_obstacle_circulation", |s| {
                s.set_obstacle_circulation(k, value)
            })?
            .map_err(js_err)
    }

    /// Obstacle `k`'s circulation read-out as JSON: `{obstacle, bodies, own, auto, auto_side,
    /// used, used_side}` (`auto`: the `auto` rule's value for the leader's position now; sides
    /// `"left"`, `"right"` or `"either"`, seen along the flow).
    pub fn circulation_readout(&self, k: usize) -> Result<String, JsValue> {
        self.shared
            .with_session("circulation_readout", |s| {
                s.circulation_readout(k)
                    .ok_or_else(|| crate::Error::InvalidArgument(format!("no obstacle {k}")))
                    .and_then(|r| readout::to_json(&r))
            })?
            .map_err(js_err)
    }
}
