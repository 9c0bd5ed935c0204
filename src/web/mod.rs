//! The browser entry (wasm32 only): canvas surface, WebGPU-or-WebGL2 device, the animation loop,
//! pointer dragging and the DOM read-outs. App logic stays in the library; this is glue.

use crate::render::scene::{self, Frame, Layers};
use crate::render::{Renderer, view::View};
use crate::sim::{PlannerKind, Simulation, Status, presets, scenario::Scenario};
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
}

struct Drag {
    obstacle: usize,
    last_world: DVec2,
}

struct App {
    gpu: Gpu,
    renderer: Renderer,
    canvas: web_sys::HtmlCanvasElement,
    sim: Simulation,
    initial: Scenario,
    view: View,
    layers: Layers,
    drag: Option<Drag>,
    flow_version: usize,
    predicted: Vec<DVec2>,
    paused: bool,
    finished_at: Option<f64>,
    frame_ms: f64,
    last_frame: f64,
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
    Ok(Gpu {
        surface,
        device,
        queue,
        config,
        backend: backend_name(info.backend),
    })
}

impl App {
    fn reset(&mut self) -> Result<(), String> {
        let mut sc = self.initial.clone();
        sc.obstacles = self.sim.scenario().obstacles.clone();
        self.sim = Simulation::new(sc, PlannerKind::Flow)
            .map_err(|e| e.to_string())?
            .with_clock(now_ms);
        self.flow_version = usize::MAX;
        self.finished_at = None;
        Ok(())
    }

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
            self.flow_version = usize::MAX;
        }
        let sc = self.sim.scenario();
        self.view = View::fit(sc.arena.min.0, sc.arena.max.0, w, h, 0.02);
    }

    fn frame(&mut self) {
        let t = now_ms();
        self.frame_ms = t - self.last_frame;
        self.last_frame = t;
        self.fit_canvas();
        if !self.paused {
            match self.sim.status() {
                Status::Running => {
                    for _ in 0..2 {
                        if let Err(e) = self.sim.step() {
                            show_error(&format!("simulation error: {e}"));
                            self.paused = true;
                            break;
                        }
                    }
                }
                _ => {
                    let since = *self.finished_at.get_or_insert(t);
                    if t - since > 2500.0
                        && let Err(e) = self.reset()
                    {
                        show_error(&e);
                        self.paused = true;
                    }
                }
            }
        }
        let solves = self.sim.planner().solves;
        let flow_changed = solves != self.flow_version;
        if flow_changed {
            self.flow_version = solves;
            self.predicted = scene::predicted_path(&self.sim);
        }
        let frame = Frame::from_simulation(&self.sim, self.predicted.clone());
        self.renderer.update(
            &self.gpu.device,
            &self.gpu.queue,
            &frame,
            &self.view,
            &self.layers,
            flow_changed,
        );
        let texture = match self.gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            other => {
                log::warn!("skipping a frame: {other:?}");
                self.gpu
                    .surface
                    .configure(&self.gpu.device, &self.gpu.config);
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
        set_text("backend", self.gpu.backend);
        set_text("replans", &self.sim.events.len().to_string());
        set_text("simtime", &format!("{:.1} s", self.sim.time_s()));
        let panels: usize = self.sim.bodies().iter().map(|b| b.panel_count()).sum();
        set_text("panels", &panels.to_string());
        let last = self.sim.events.last().map_or(0.0, |e| e.solve_ms);
        set_text("solvems", &format!("{last:.2} ms"));
        set_text("framems", &format!("{:.1} ms", self.frame_ms));
        let status = match self.sim.status() {
            Status::Running if self.paused => "paused",
            Status::Running => "running",
            Status::Reached => "reached the target",
            Status::Stalled => "stalled",
            Status::Timeout => "out of time",
        };
        set_text("status", status);
    }

    fn world_from_event(&self, e: &web_sys::PointerEvent) -> DVec2 {
        let sx = self.canvas.width() as f64 / (self.canvas.client_width().max(1) as f64);
        let sy = self.canvas.height() as f64 / (self.canvas.client_height().max(1) as f64);
        self.view.world_from_pixel(DVec2::new(
            e.offset_x() as f64 * sx,
            e.offset_y() as f64 * sy,
        ))
    }

    fn pick(&self, p: DVec2) -> Option<usize> {
        let slack = 0.03;
        self.sim
            .scenario()
            .obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| (k, o.shape().signed_distance(p)))
            .filter(|(_, d)| *d < slack)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    fn drag_to(&mut self, p: DVec2) {
        let Some(drag) = &mut self.drag else { return };
        let delta = p - drag.last_world;
        if delta.length() < 1e-6 {
            return;
        }
        let k = drag.obstacle;
        let mut moved = self.sim.scenario().obstacles[k].clone();
        moved.translate(delta);
        match self.sim.set_obstacle(k, moved) {
            Ok(()) => {
                drag.last_world = p;
                set_text("dragnote", "");
            }
            // Refused edits (a robot or the target would end up inside): keep the old world.
            Err(e) => set_text("dragnote", &e.to_string()),
        }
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
    );
    let sim = Simulation::new(scenario.clone(), PlannerKind::Flow)
        .map_err(|e| JsValue::from_str(&e.to_string()))?
        .with_clock(now_ms);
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
        sim,
        initial: scenario,
        view,
        layers: Layers::default(),
        drag: None,
        flow_version: usize::MAX,
        predicted: Vec::new(),
        paused: false,
        finished_at: None,
        frame_ms: 0.0,
        last_frame: now_ms(),
    }));
    let target: &web_sys::EventTarget = canvas.as_ref();
    listen(
        target,
        "pointerdown",
        &app,
        |a, e: web_sys::PointerEvent| {
            let p = a.world_from_event(&e);
            if let Some(k) = a.pick(p) {
                a.drag = Some(Drag {
                    obstacle: k,
                    last_world: p,
                });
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
            let p = a.world_from_event(&e);
            a.drag_to(p);
        },
    )?;
    for name in ["pointerup", "pointercancel"] {
        listen(target, name, &app, |a, _e: web_sys::PointerEvent| {
            a.drag = None
        })?;
    }
    let win = window()?;
    listen(
        win.as_ref(),
        "keydown",
        &app,
        |a, e: web_sys::KeyboardEvent| match e.key().as_str() {
            " " => a.paused = !a.paused,
            "r" => {
                if let Err(err) = a.reset() {
                    show_error(&err);
                }
            }
            "s" if a.paused => {
                let _ = a.sim.step();
            }
            _ => {}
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
        let o = app.sim.scenario().obstacles.get(k)?;
        let c = match o.shape() {
            crate::panel::Shape::Circle { center, .. } => center,
            crate::panel::Shape::Polygon(p) => crate::geometry::centroid(&p),
        };
        let px = app.view.pixel_from_world(c);
        let sx = app.canvas.client_width() as f64 / app.canvas.width().max(1) as f64;
        let sy = app.canvas.client_height() as f64 / app.canvas.height().max(1) as f64;
        Some(vec![px.x * sx, px.y * sy])
    })
}
