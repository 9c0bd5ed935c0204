//! The browser entry (wasm32 only): one exported [`App`], started on the canvas `#view`, whose
//! methods `www/main.js` turns into `window.panelnav`. The canvas surface and device come from
//! the one GPU set-up ([`crate::render::gpu::Gpu`]), frames go through the one frame loop
//! ([`crate::render::screen::Screen`]), user input through the session's actions; every call
//! goes through [`shared::Shared::with`], which survives a panic. This is glue: app logic stays
//! in the library.

mod accuracy;
mod dom;
mod events;
mod ghost;
mod layout;
mod lesson;
mod navigate;
mod shared;
mod topology;

use crate::render::particle_pass::PARTICLE_COUNT;
use crate::render::scene::Legend;
use crate::render::screen::Screen;
use crate::session::readout::{self, LegendReadout, PlotData, Readout};
use crate::session::{Action, Layer, Session};
use crate::sim::presets;
use crate::sim::scenario::Scenario;
use dom::{js_err, now_ms, show_error};
use glam::DVec2;
use shared::Shared;
use std::rc::Rc;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// Install the panic hook: panics go to the console, and the next call recovers from them.
#[wasm_bindgen(start)]
pub fn init() {
    std::panic::set_hook(Box::new(|info| {
        console_error_panic_hook::hook(info);
        shared::record_panic(info);
    }));
}

/// The running demo.
#[wasm_bindgen]
pub struct App {
    shared: Rc<Shared>,
}

/// Where the particles run, or why they do not.
fn particles_note(screen: &Screen, path: crate::render::FieldPath) -> String {
    match screen.renderer.particle_pass() {
        Some(pass) => format!(
            "{} of {} on the GPU ({} path)",
            pass.in_use(),
            PARTICLE_COUNT,
            path.name()
        ),
        None => "unavailable: this adapter cannot render to RGBA32F textures".to_string(),
    }
}

#[wasm_bindgen]
impl App {
    /// Start the demo on the canvas `#view` with preset `preset` (default `paper-fig4`).
    pub async fn start(preset: Option<String>) -> Result<App, JsValue> {
        let name = preset.unwrap_or_else(|| "paper-fig4".into());
        let scenario = presets::preset(&name).map_err(js_err)?;
        let canvas: web_sys::HtmlCanvasElement = dom::document()?
            .get_element_by_id("view")
            .ok_or("no #view canvas")?
            .dyn_into()?;
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL;
        let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
        // The surface must exist before the adapter: WebGL2 adapters come from a canvas context.
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
            .map_err(|e| {
                JsValue::from_str(&format!(
                    "could not create a drawing surface on the canvas: {e}"
                ))
            })?;
        let gpu = crate::render::gpu::Gpu::new(&instance, Some(&surface))
            .await
            .map_err(js_err)?;
        gpu.device.on_uncaptured_error(std::sync::Arc::new(|e| {
            show_error(&format!("GPU error: {e}"))
        }));
        gpu.device.set_device_lost_callback(|reason, message| {
            show_error(&format!(
                "The GPU device was lost ({reason:?}: {message}). Reload the page to start \
                 again; the scene is kept in the address bar."
            ));
        });
        // Software rasterisers (SwiftShader) pay for every texel of the panel sum: evaluate the
        // field at a third of the resolution on WebGL2 and half on WebGPU, then filter it up.
        let divisor = if gpu.info.backend == wgpu::Backend::Gl {
            3
        } else {
            2
        };
        let size = (canvas.width(), canvas.height());
        let screen = Screen::new(&gpu, surface, size, divisor, gpu.path).map_err(js_err)?;
        let session = Session::new(scenario, Some(now_ms)).map_err(js_err)?;
        let shared = Rc::new(Shared::new(gpu, instance, canvas, divisor, session, screen));
        events::install(&shared)?;
        events::animate(&shared)?;
        Ok(App { shared })
    }

    /// Names of the built-in scenarios.
    pub fn preset_names() -> Vec<String> {
        presets::names().into_iter().map(String::from).collect()
    }

    /// After a call failed with a panic: rebuild what it left behind (the session from the last
    /// scene that worked) and return what happened; `None` when nothing had failed.
    pub fn recover(&self) -> Option<String> {
        self.shared.recover()
    }

    /// Load a preset (the current scene stays on error).
    pub fn load_preset(&self, name: &str) -> Result<(), JsValue> {
        self.load_scene("load_preset", presets::preset(name).map_err(js_err)?)
    }

    /// Load a scenario from JSON text; a malformed one is refused with a message naming the
    /// JSON path and the current scene is kept.
    pub fn load_scenario_json(&self, text: &str) -> Result<(), JsValue> {
        self.load_scene(
            "load_scenario_json",
            Scenario::from_json(text).map_err(js_err)?,
        )
    }

    /// Replace the scene; on success the field is redrawn and the particles start afresh.
    fn load_scene(&self, what: &'static str, sc: Scenario) -> Result<(), JsValue> {
        self.shared
            .with_session(what, |s| s.load(sc))?
            .map_err(js_err)?;
        self.shared.redraw(true);
        Ok(())
    }

    /// The current scenario (initial poses, obstacles as edited) as JSON.
    pub fn scenario_json(&self, pretty: bool) -> Result<String, JsValue> {
        self.shared
            .with_session("scenario_json", |s| {
                let sc = s.current_scenario();
                if pretty {
                    Ok(sc.to_json())
                } else {
                    readout::to_json(&sc)
                }
            })?
            .map_err(js_err)
    }

    /// Set one scenario value by JSON path (e.g. `control.k_leader`,
    /// `formation.distances[0][2]`) to a JSON value, and restart. Refused values keep the scene.
    pub fn set_param(&self, path: &str, value: &str) -> Result<(), JsValue> {
        let what = format!("set_param({path}, {value})");
        self.shared.redraw(false);
        self.shared
            .with_session(&what, |s| s.set_param(path, value))?
            .map_err(js_err)
    }

    fn act(&self, what: &'static str, action: Action) -> Result<(), JsValue> {
        self.shared
            .with_session(what, |s| s.apply(action).map(|_| ()))?
            .map_err(js_err)
    }

    /// Pause or resume.
    pub fn set_paused(&self, paused: bool) -> Result<(), JsValue> {
        self.act("set_paused", Action::SetPaused(paused))
    }

    /// Whether the simulation is paused.
    pub fn is_paused(&self) -> bool {
        self.shared
            .with_session("is_paused", |s| s.paused)
            .unwrap_or(false)
    }

    /// Pause and take one simulation step.
    pub fn step_once(&self) -> Result<(), JsValue> {
        self.act("step_once", Action::Step)
    }

    /// Restart from the initial poses.
    pub fn reset(&self) -> Result<(), JsValue> {
        self.act("reset", Action::Reset)
    }

    /// Simulation steps per displayed frame (time scale).
    pub fn set_steps_per_frame(&self, steps: u32) -> Result<(), JsValue> {
        self.act("set_steps_per_frame", Action::SetSpeed(steps))
    }

    /// Switch a render layer on or off.
    pub fn set_layer(&self, name: &str, on: bool) -> Result<(), JsValue> {
        self.shared
            .with_session("set_layer", |s| s.layers.set(name, on))?
            .map_err(js_err)
    }

    /// Status and metrics as JSON (see [`Readout`]).
    pub fn status(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("status", |s| readout::to_json(&Readout::of(s)))?
            .map_err(js_err)
    }

    /// What the colours mean, as JSON: `{"speed_max_mps", "panel_quantity", "panel_max_abs",
    /// "psi_spacing", "particles"}` (`particles` says where they run, or why they do not).
    pub fn legend(&self) -> Result<String, JsValue> {
        self.shared
            .with("legend", |p| {
                let sim = &p.session.sim;
                let arena = &sim.scenario().arena;
                readout::to_json(&LegendReadout {
                    legend: Legend::of_flow(sim.flow(), arena.max.0.y - arena.min.0.y),
                    particles: particles_note(p.screen, p.shared.path),
                })
            })?
            .map_err(js_err)
    }

    /// Trajectories of the run so far as CSV.
    pub fn trajectories_csv(&self) -> Result<String, JsValue> {
        self.shared.with_session("trajectories_csv", |s| {
            crate::session::trajectories_csv(&s.sim)
        })
    }

    /// Inter-agent distances and the leader's speed for the live plot, as JSON
    /// `{"t": [...], "series": [{"label", "desired", "values": [...]}], "speed": [...]}`, at
    /// most 600 samples.
    pub fn plot_data(&self) -> Result<String, JsValue> {
        self.shared
            .with_session("plot_data", |s| readout::to_json(&PlotData::of(&s.sim)))?
            .map_err(js_err)
    }

    /// `[x, y, u, v, psi]` of the flow under a CSS-pixel position on the canvas.
    pub fn field_at(&self, css_x: f64, css_y: f64) -> Option<Vec<f64>> {
        let w = self.shared.world_from_css(DVec2::new(css_x, css_y));
        self.shared
            .with_session("field_at", |s| {
                let (v, psi) = s.drawn_flow_cached().eval(w);
                vec![w.x, w.y, v.x, v.y, psi]
            })
            .ok()
    }

    /// CSS-pixel position (relative to the canvas) of obstacle `k`'s centre, for tests and
    /// tours.
    pub fn obstacle_screen_position(&self, k: usize) -> Option<Vec<f64>> {
        let center = self
            .shared
            .with_session("obstacle_screen_position", |s| s.obstacle_center(k))
            .ok()
            .flatten()?;
        let css = self.shared.css_from_world(center);
        Some(vec![css.x, css.y])
    }

    /// Bytes held by the renderer's growable GPU buffers (for leak checks).
    pub fn gpu_bytes(&self) -> f64 {
        self.shared
            .with("gpu_bytes", |p| p.screen.renderer.allocated_bytes() as f64)
            .unwrap_or(0.0)
    }

    /// The leader's predicted path as a flat `[x0, y0, x1, y1, ...]` list (m).
    pub fn predicted_path(&self) -> Result<Vec<f64>, JsValue> {
        self.shared.with_session("predicted_path", |s| {
            s.predicted().iter().flat_map(|q| [q.x, q.y]).collect()
        })
    }

    /// Move the selected obstacle at velocity `(vx, vy)` (m/s) spinning at `spin` (rad/s); all
    /// zero stops it. Refused (nothing selected, too fast, not a number) with a message.
    pub fn set_obstacle_motion(&self, vx: f64, vy: f64, spin: f64) -> Result<(), JsValue> {
        let action = Action::SetSelectedMotion {
            velocity: DVec2::new(vx, vy),
            angular_velocity: spin,
        };
        self.act_on_selected("set_obstacle_motion", action)
    }

    /// Apply an action on the selected obstacle; with none selected, say so.
    fn act_on_selected(&self, what: &'static str, action: Action) -> Result<(), JsValue> {
        let outcome = self
            .shared
            .with_session(what, |s| s.apply(action))?
            .map_err(js_err)?;
        if outcome == crate::session::Outcome::Ignored {
            return Err(JsValue::from_str("pick an obstacle first (click it)"));
        }
        Ok(())
    }

    /// Stop the selected obstacle (remove its motion).
    pub fn stop_obstacle(&self) -> Result<(), JsValue> {
        self.act_on_selected("stop_obstacle", Action::StopSelected)
    }

    /// Select obstacle `k` (for the motion controls, keyboard rotation and delete).
    pub fn select_obstacle(&self, k: usize) -> Result<(), JsValue> {
        self.shared.with_session("select_obstacle", |s| {
            if k < s.sim.scenario().obstacles.len() {
                s.selected = Some(k);
                Ok(())
            } else {
                Err(JsValue::from_str(&format!("no obstacle {k}")))
            }
        })?
    }

    /// Rebuild the robots as a wedge formation of `n` (1 to 9) behind the leader and restart;
    /// a wedge that does not fit is refused with a message and the scene kept.
    pub fn set_formation_size(&self, n: usize) -> Result<(), JsValue> {
        self.act("set_formation_size", Action::SetFormationSize(n))?;
        self.shared.redraw(true);
        Ok(())
    }

    /// Switch a layer by its [`Layer`] name, flipping it (for keyboard tours).
    pub fn toggle_layer(&self, name: &str) -> Result<(), JsValue> {
        let layer = Layer::from_name(name)
            .ok_or_else(|| JsValue::from_str(&format!("unknown layer '{name}'")))?;
        self.act("toggle_layer", Action::ToggleLayer(layer))
    }
}
