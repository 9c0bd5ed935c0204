//! Read-outs the page's responsive layout needs (`www/layout.js`): the aspect the canvas takes
//! so that the arena fills its width, and where the robots are on screen, so that the layout
//! (and the browser test) can keep the legend off them.

use super::App;
use crate::render::view::View;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
impl App {
    /// Height over width of the arena as the view frames it (its margin included): a canvas of
    /// this aspect shows the arena edge to edge.
    pub fn arena_aspect(&self) -> Result<f64, JsValue> {
        self.shared.with_session("arena_aspect", |s| {
            let arena = &s.sim.scenario().arena;
            View::arena_aspect((arena.min.0, arena.max.0))
        })
    }

    /// CSS-pixel positions (relative to the canvas) of every robot's centre as a flat
    /// `[x0, y0, x1, y1, ...]` list, leader first, as the last frame drew them.
    pub fn robot_screen_positions(&self) -> Result<Vec<f64>, JsValue> {
        let world = self.shared.with_session("robot_screen_positions", |s| {
            s.sim
                .robots()
                .iter()
                .map(|r| r.position)
                .collect::<Vec<_>>()
        })?;
        Ok(world
            .into_iter()
            .flat_map(|p| {
                let css = self.shared.css_from_world(p);
                [css.x, css.y]
            })
            .collect())
    }

    /// Robot body radius in CSS pixels at the last frame's scale.
    pub fn robot_screen_radius(&self) -> Result<f64, JsValue> {
        let radius_m = self
            .shared
            .with_session("robot_screen_radius", |s| s.sim.scenario().robot_radius)?;
        let a = self.shared.css_from_world(glam::DVec2::ZERO);
        let b = self.shared.css_from_world(glam::DVec2::new(radius_m, 0.0));
        Ok((b.x - a.x).abs())
    }
}
