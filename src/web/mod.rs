//! The browser entry (wasm32 only): canvas surface, WebGPU-or-WebGL2 device, the animation loop,
//! pointer dragging and the DOM read-outs. App logic stays in the library; this is glue.

use crate::render::{FieldPath, Renderer, view::View};
use crate::session::Session;
use crate::sim::presets;
use glam::DVec2;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

fn window() -> Result<web_sys::Window, JsValue> {
    web_sys::window().ok_or_else(|| JsValue::from_str("no window"))
}

fn document() -> Result<web_sys::Document, JsValue> {
    window()?
        .document()
        .ok_or_else(|| JsValue::from_str("no document"))
}

fn set_text(id: &str, text: &str) {
    if let Some(el) = document().ok().and_then(|d| d.get_element_by_id(id)) {
        el.set_text_content(Some(text));
    }
}

/// Show the outcome of an edit in the note line: empty when it worked, the reason when refused.
fn report(result: crate::Result<()>) {
    set_text(
        "dragnote",
        &result.err().map(|e| e.to_string()).unwrap_or_default(),
    );
}

/// Show a message in the page's error banner (and keep it there).
pub fn show_error(message: &str) {
    if let Some(el) = document().ok().and_then(|d| d.get_element_by_id("error")) {
        el.set_text_content(Some(message));
        let _ = el.remove_attribute("hidden");
    }
}

fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// Install the panic hook: panics go to the console and to the page's error banner.
#[wasm_bindgen(start)]
pub fn init() {
    std::panic::set_hook(Box::new(|info| {
        console_error_panic_hook::hook(info);
        show_error(&format!("panelnav crashed: {info}"));
    }));
}

struct Gpu {
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    backend: &'static str,
    path: FieldPath,
    /// Whether the particle layer can run on this adapter.
    particles: bool,
}

struct App {
    gpu: Gpu,
    renderer: Renderer,
    canvas: web_sys::HtmlCanvasElement,
    session: Session,
    view: View,
    frame_ms: f64,
    last_frame: f64,
    force_field: bool,
}

fn backend_name(b: wgpu::Backend) -> &'static str {
    match b {
        wgpu::Backend::BrowserWebGpu => "WebGPU",
        wgpu::Backend::Gl => "WebGL2",
        _ => "other",
    }
}

async fn init_gpu(canvas: &web_sys::HtmlCanvasElement) -> Result<Gpu, String> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL;
    let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
    // The surface must exist before the adapter: WebGL2 adapters come from a canvas context.
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
        .map_err(|e| format!("could not create a drawing surface on the canvas: {e}"))?;
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface: Some(&surface),
            force_fallback_adapter: false,
            apply_limit_buckets: false,
        })
        .await
        .map_err(|e| format!("this browser offers neither WebGPU nor WebGL2 ({e})"))?;
    let info = adapter.get_info();
    let limits = if info.backend == wgpu::Backend::Gl {
        wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits())
    } else {
        wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits())
    };
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("panelnav"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            experimental_features: Default::default(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: Default::default(),
        })
        .await
        .map_err(|e| format!("could not open the GPU device: {e}"))?;
    device.on_uncaptured_error(std::sync::Arc::new(|e| {
        show_error(&format!("GPU error: {e}"))
    }));
    device.set_device_lost_callback(|reason, message| {
        show_error(&format!(
            "The GPU device was lost ({reason:?}: {message}). Reload the page to start again; \
             the scene is kept in the address bar."
        ));
    });
    let caps = surface.get_capabilities(&adapter);
    let format = caps
        .formats
        .iter()
        .copied()
        .find(|f| !f.is_srgb())
        .or_else(|| caps.formats.first().copied())
        .ok_or("the canvas offers no texture format")?;
    let config = wgpu::SurfaceConfiguration {
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        format,
        width: canvas.width().max(1),
        height: canvas.height().max(1),
        present_mode: wgpu::PresentMode::Fifo,
        desired_maximum_frame_latency: 2,
        alpha_mode: caps
            .alpha_modes
            .first()
            .copied()
            .unwrap_or(wgpu::CompositeAlphaMode::Auto),
        view_formats: vec![],
        color_space: Default::default(),
    };
    surface.configure(&device, &config);
    let path = FieldPath::best_for(adapter.get_downlevel_capabilities().flags);
    Ok(Gpu {
        surface,
        device,
        queue,
        config,
        backend: backend_name(info.backend),
        particles: crate::render::particle_pass::particles_supported(&adapter, path),
        path,
    })
}

impl App {
    /// Match the canvas's backing store to its CSS size times the device pixel ratio.
    fn fit_canvas(&mut self) {
        let dpr = window()
            .map(|w| w.device_pixel_ratio())
            .unwrap_or(1.0)
            .max(0.5);
        let w = ((self.canvas.client_width() as f64) * dpr).round().max(1.0) as u32;
        let h = ((self.canvas.client_height() as f64) * dpr)
            .round()
            .max(1.0) as u32;
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        let (w, h) = (w.min(max), h.min(max));
        if w != self.gpu.config.width || h != self.gpu.config.height {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
            self.gpu.config.width = w;
            self.gpu.config.height = h;
            self.gpu
                .surface
                .configure(&self.gpu.device, &self.gpu.config);
            self.renderer.resize(&self.gpu.device, (w, h));
            self.force_field = true;
        }
        let sc = self.session.sim.scenario();
        self.view = View::fit(sc.arena.min.0, sc.arena.max.0, w, h, 0.02);
    }

    fn frame(&mut self) {
        let t = now_ms();
        self.frame_ms = t - self.last_frame;
        self.last_frame = t;
        self.fit_canvas();
        let flow_changed = match self.session.tick(t) {
            Ok(changed) => changed,
            Err(e) => {
                show_error(&format!("simulation error: {e}"));
                self.session.paused = true;
                false
            }
        };
        let frame = crate::render::scene::Frame::from_simulation(
            &self.session.sim,
            self.session.predicted(),
        );
        let redraw_field = flow_changed || std::mem::take(&mut self.force_field);
        self.renderer.update(
            &self.gpu.device,
            &self.gpu.queue,
            &frame,
            &self.view,
            &self.session.layers,
            redraw_field,
        );
        let texture = match self.gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            other => {
                log::warn!("skipping a frame: {other:?}");
                self.gpu
                    .surface
                    .configure(&self.gpu.device, &self.gpu.config);
                self.force_field = true;
                return;
            }
        };
        let target = texture.texture.create_view(&Default::default());
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        self.renderer.render(&mut encoder, &target);
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.queue.present(texture);
        self.update_dom();
    }

    fn update_dom(&self) {
        let sim = &self.session.sim;
        set_text("backend", self.gpu.backend);
        set_text("fieldpath", self.gpu.path.name());
        set_text("replans", &sim.events.len().to_string());
        set_text("simtime", &format!("{:.1} s", sim.time_s()));
        let panels: usize = sim.bodies().iter().map(|b| b.panel_count()).sum();
        set_text("panels", &panels.to_string());
        let last = sim.events.last().map_or(0.0, |e| e.solve_ms);
        set_text(
            "solvems",
            &format!(
                "{last:.2} ms (mean {:.2} ms)",
                sim.timing(0.0).mean_replan_ms
            ),
        );
        set_text("framems", &format!("{:.1} ms", self.frame_ms));
        set_text("status", self.session.status_text());
    }

    fn world_from_mouse(&self, e: &web_sys::MouseEvent) -> DVec2 {
        let sx = self.canvas.width() as f64 / (self.canvas.client_width().max(1) as f64);
        let sy = self.canvas.height() as f64 / (self.canvas.client_height().max(1) as f64);
        self.view.world_from_pixel(DVec2::new(
            e.offset_x() as f64 * sx,
            e.offset_y() as f64 * sy,
        ))
    }
}

type Shared = Rc<RefCell<App>>;
/// The animation-frame closure, shared so that it can re-schedule itself.
type FrameCallback = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

fn listen<E: JsCast + 'static>(
    target: &web_sys::EventTarget,
    name: &str,
    app: &Shared,
    f: impl Fn(&mut App, E) + 'static,
) -> Result<(), JsValue> {
    let app = app.clone();
    let cb = Closure::<dyn FnMut(web_sys::Event)>::new(move |e: web_sys::Event| {
        if let (Ok(e), Ok(mut a)) = (e.dyn_into::<E>(), app.try_borrow_mut()) {
            f(&mut a, e);
        }
    });
    target.add_event_listener_with_callback(name, cb.as_ref().unchecked_ref())?;
    cb.forget();
    Ok(())
}

fn request_frame(f: &Closure<dyn FnMut()>) -> Result<(), JsValue> {
    window()?.request_animation_frame(f.as_ref().unchecked_ref())?;
    Ok(())
}

/// Start the demo on the canvas `#view` with preset `preset` (default `paper-fig4`).
#[wasm_bindgen]
pub async fn start(preset: Option<String>) -> Result<(), JsValue> {
    let name = preset.unwrap_or_else(|| "paper-fig4".into());
    let scenario = presets::preset(&name).map_err(|e| JsValue::from_str(&e.to_string()))?;
    let canvas: web_sys::HtmlCanvasElement = document()?
        .get_element_by_id("view")
        .ok_or("no #view canvas")?
        .dyn_into()?;
    let gpu = init_gpu(&canvas).await.map_err(|e| JsValue::from_str(&e))?;
    // Software rasterisers (SwiftShader) pay for every texel of the panel sum: evaluate the
    // field at a third of the resolution on WebGL2 and half on WebGPU, then filter it up.
    let divisor = if gpu.backend == "WebGL2" { 3 } else { 2 };
    let renderer = Renderer::new(
        &gpu.device,
        gpu.config.format,
        (gpu.config.width, gpu.config.height),
        divisor,
        gpu.path,
        gpu.particles,
    );
    let session = Session::new(scenario.clone(), Some(now_ms))
        .map_err(|e| JsValue::from_str(&e.to_string()))?;
    let view = View::fit(
        scenario.arena.min.0,
        scenario.arena.max.0,
        gpu.config.width,
        gpu.config.height,
        0.02,
    );
    let app: Shared = Rc::new(RefCell::new(App {
        gpu,
        renderer,
        canvas: canvas.clone(),
        session,
        view,
        frame_ms: 0.0,
        last_frame: now_ms(),
        force_field: true,
    }));
    let target: &web_sys::EventTarget = canvas.as_ref();
    listen(
        target,
        "pointerdown",
        &app,
        |a, e: web_sys::PointerEvent| {
            let p = a.world_from_mouse(&e);
            if a.session.begin_drag(p) {
                let _ = a.canvas.set_pointer_capture(e.pointer_id());
                e.prevent_default();
            }
        },
    )?;
    listen(
        target,
        "pointermove",
        &app,
        |a, e: web_sys::PointerEvent| {
            if a.session.dragging() {
                let p = a.world_from_mouse(&e);
                // A refused edit (a robot or the target would end up inside) keeps the old world.
                let note = a
                    .session
                    .drag_to(p)
                    .err()
                    .map(|e| e.to_string())
                    .unwrap_or_default();
                set_text("dragnote", &note);
            }
        },
    )?;
    for name in ["pointerup", "pointercancel"] {
        listen(target, name, &app, |a, _e: web_sys::PointerEvent| {
            a.session.end_drag()
        })?;
    }
    // Wheel over an obstacle rotates it (5 degrees a notch).
    listen(target, "wheel", &app, |a, e: web_sys::WheelEvent| {
        let p = a.world_from_mouse(&e);
        if let Some(k) = a.session.pick(p) {
            e.prevent_default();
            let angle = 5f64.to_radians() * e.delta_y().signum();
            report(a.session.rotate_obstacle(k, angle));
        }
    })?;
    // Double-click on free space adds a box (with shift: a circle).
    listen(target, "dblclick", &app, |a, e: web_sys::MouseEvent| {
        let p = a.world_from_mouse(&e);
        if a.session.pick(p).is_none() {
            report(a.session.add_obstacle_at(p, e.shift_key()));
        }
    })?;
    // Right-click on an obstacle deletes it.
    listen(target, "contextmenu", &app, |a, e: web_sys::MouseEvent| {
        let p = a.world_from_mouse(&e);
        if let Some(k) = a.session.pick(p) {
            e.prevent_default();
            report(a.session.delete_obstacle(k));
        }
    })?;
    let win = window()?;
    listen(
        win.as_ref(),
        "keydown",
        &app,
        |a, e: web_sys::KeyboardEvent| {
            // Typing into the side panel's fields is not a command.
            let typing = e
                .target()
                .and_then(|t| t.dyn_into::<web_sys::HtmlElement>().ok())
                .is_some_and(|el| {
                    matches!(el.tag_name().as_str(), "INPUT" | "SELECT" | "TEXTAREA")
                });
            let modifiers = crate::session::Modifiers {
                shift: e.shift_key(),
                ctrl: e.ctrl_key(),
                alt: e.alt_key(),
                meta: e.meta_key(),
            };
            if typing {
                return;
            }
            if let Some(action) = crate::session::Action::from_key(&e.key(), modifiers) {
                report(a.session.apply(action).map(|_| ()));
            }
        },
    )?;
    // The animation loop: a closure that re-schedules itself.
    let tick: FrameCallback = Rc::new(RefCell::new(None));
    let tick2 = tick.clone();
    let app2 = app.clone();
    *tick.borrow_mut() = Some(Closure::new(move || {
        if let Ok(mut a) = app2.try_borrow_mut() {
            a.frame();
        }
        if let Some(f) = tick2.borrow().as_ref()
            && let Err(e) = request_frame(f)
        {
            show_error(&format!("animation stopped: {e:?}"));
        }
    }));
    if let Some(f) = tick.borrow().as_ref() {
        request_frame(f)?;
    }
    APP.with(|slot| *slot.borrow_mut() = Some(app));
    Ok(())
}

thread_local! {
    static APP: RefCell<Option<Shared>> = const { RefCell::new(None) };
}

/// CSS-pixel position (relative to the canvas) of obstacle `k`'s centre, for tests and tours.
#[wasm_bindgen]
pub fn obstacle_screen_position(k: usize) -> Option<Vec<f64>> {
    APP.with(|slot| {
        let slot = slot.borrow();
        let app = slot.as_ref()?.try_borrow().ok()?;
        let px = app.view.pixel_from_world(app.session.obstacle_center(k)?);
        let sx = app.canvas.client_width() as f64 / app.canvas.width().max(1) as f64;
        let sy = app.canvas.client_height() as f64 / app.canvas.height().max(1) as f64;
        Some(vec![px.x * sx, px.y * sy])
    })
}

fn with_app<T>(f: impl FnOnce(&mut App) -> T) -> Result<T, JsValue> {
    APP.with(|slot| {
        let slot = slot.borrow();
        let app = slot.as_ref().ok_or("the demo has not started")?;
        let mut a = app
            .try_borrow_mut()
            .map_err(|_| JsValue::from_str("the demo is busy"))?;
        Ok(f(&mut a))
    })
}

fn js_err(e: crate::Error) -> JsValue {
    JsValue::from_str(&e.to_string())
}

/// Names of the built-in scenarios.
#[wasm_bindgen]
pub fn preset_names() -> Vec<String> {
    presets::names().into_iter().map(String::from).collect()
}

/// Load a preset (the current scene stays on error).
#[wasm_bindgen]
pub fn load_preset(name: &str) -> Result<(), JsValue> {
    load_scene(presets::preset(name).map_err(js_err)?)
}

/// Load a scenario from JSON text; a malformed one is refused with a message naming the JSON
/// path and the current scene is kept.
#[wasm_bindgen]
pub fn load_scenario_json(text: &str) -> Result<(), JsValue> {
    load_scene(crate::sim::scenario::Scenario::from_json(text).map_err(js_err)?)
}

/// Replace the scene; on success the field is redrawn and the particles start afresh.
fn load_scene(sc: crate::sim::scenario::Scenario) -> Result<(), JsValue> {
    with_app(|a| {
        a.session.load(sc)?;
        a.force_field = true;
        a.renderer.reset_particles();
        Ok::<(), crate::Error>(())
    })?
    .map_err(js_err)
}

/// The current scenario (initial poses, obstacles as edited) as JSON.
#[wasm_bindgen]
pub fn scenario_json(pretty: bool) -> Result<String, JsValue> {
    with_app(|a| {
        let sc = a.session.current_scenario();
        if pretty {
            sc.to_json()
        } else {
            serde_json::to_string(&sc).unwrap_or_default()
        }
    })
}

/// Set one scenario value by JSON path (e.g. `control.k_leader`, `formation.distances[0][2]`)
/// to a JSON value, and restart. Refused values keep the scene.
#[wasm_bindgen]
pub fn set_param(path: &str, value: &str) -> Result<(), JsValue> {
    with_app(|a| {
        a.force_field = true;
        a.session.set_param(path, value)
    })?
    .map_err(js_err)
}

/// Pause or resume.
#[wasm_bindgen]
pub fn set_paused(paused: bool) -> Result<(), JsValue> {
    with_app(|a| a.session.paused = paused)
}

/// Whether the simulation is paused.
#[wasm_bindgen]
pub fn is_paused() -> bool {
    with_app(|a| a.session.paused).unwrap_or(false)
}

/// One simulation step (while paused).
#[wasm_bindgen]
pub fn step_once() -> Result<(), JsValue> {
    with_app(|a| a.session.single_step())?.map_err(js_err)
}

/// Restart from the initial poses.
#[wasm_bindgen]
pub fn reset() -> Result<(), JsValue> {
    with_app(|a| a.session.reset())?.map_err(js_err)
}

/// Simulation steps per displayed frame (time scale).
#[wasm_bindgen]
pub fn set_steps_per_frame(steps: u32) -> Result<(), JsValue> {
    with_app(|a| a.session.steps_per_frame = steps.clamp(0, 50))
}

/// What the colours mean, as JSON: `{"speed_max_mps", "panel_quantity", "panel_max_abs",
/// "psi_spacing", "particles"}` (`particles` says where they run, or why they do not).
#[wasm_bindgen]
pub fn legend() -> Result<String, JsValue> {
    with_app(|a| {
        let sim = &a.session.sim;
        let arena = &sim.scenario().arena;
        let legend =
            crate::render::scene::Legend::of_flow(sim.flow(), arena.max.0.y - arena.min.0.y);
        let particles = if let Some(pass) = a.renderer.particle_pass() {
            format!(
                "{} of {} on the GPU ({} path)",
                pass.in_use(),
                crate::render::particle_pass::PARTICLE_COUNT,
                a.gpu.path.name()
            )
        } else {
            "unavailable: this adapter cannot render to RGBA32F textures".to_string()
        };
        let mut v = serde_json::to_value(&legend).unwrap_or_default();
        if let Some(o) = v.as_object_mut() {
            o.insert("particles".into(), particles.into());
        }
        v.to_string()
    })
}

/// Switch a render layer on or off.
#[wasm_bindgen]
pub fn set_layer(name: &str, on: bool) -> Result<(), JsValue> {
    with_app(|a| a.session.layers.set(name, on))?.map_err(js_err)
}

/// Trajectories of the run so far as CSV.
#[wasm_bindgen]
pub fn trajectories_csv() -> Result<String, JsValue> {
    with_app(|a| crate::session::trajectories_csv(&a.session.sim))
}

/// Inter-agent distances for the live plot, as JSON
/// `{"t": [...], "series": [{"label", "desired", "values": [...]}], "speed": [...]}`, at most 600 samples.
#[wasm_bindgen]
pub fn plot_data() -> Result<String, JsValue> {
    with_app(|a| {
        let sim = &a.session.sim;
        let log = &sim.log;
        let stride = log.len().div_ceil(600).max(1);
        let t: Vec<f64> = log.iter().step_by(stride).map(|r| r.time_s).collect();
        let series: Vec<serde_json::Value> = sim
            .scenario()
            .formation
            .distances
            .iter()
            .enumerate()
            .map(|(k, &(i, j, want))| {
                let values: Vec<f64> = log
                    .iter()
                    .step_by(stride)
                    .map(|r| r.distances_m[k])
                    .collect();
                serde_json::json!({"label": format!("d{i}{j}"), "desired": want, "values": values})
            })
            .collect();
        let speed: Vec<f64> = log
            .iter()
            .step_by(stride)
            .map(|r| r.commands[0][0])
            .collect();
        serde_json::json!({"t": t, "series": series, "speed": speed}).to_string()
    })
}

/// `[x, y, u, v, psi]` of the flow under a CSS-pixel position on the canvas.
#[wasm_bindgen]
pub fn field_at(css_x: f64, css_y: f64) -> Option<Vec<f64>> {
    with_app(|a| {
        let sx = a.canvas.width() as f64 / a.canvas.client_width().max(1) as f64;
        let sy = a.canvas.height() as f64 / a.canvas.client_height().max(1) as f64;
        let p = a.view.world_from_pixel(DVec2::new(css_x * sx, css_y * sy));
        let (v, psi) = a.session.sim.flow().eval(p);
        vec![p.x, p.y, v.x, v.y, psi]
    })
    .ok()
}

/// Bytes held by the renderer's growable GPU buffers (for leak checks).
#[wasm_bindgen]
pub fn gpu_bytes() -> f64 {
    with_app(|a| a.renderer.allocated_bytes() as f64).unwrap_or(0.0)
}

/// The leader's predicted path as a flat `[x0, y0, x1, y1, ...]` list (m).
#[wasm_bindgen]
pub fn predicted_path() -> Result<Vec<f64>, JsValue> {
    with_app(|a| {
        a.session
            .predicted()
            .iter()
            .flat_map(|p| [p.x, p.y])
            .collect()
    })
}
