//! The native window (`panelnav view`): the same session and renderer as the browser demo, in a
//! winit window. Mouse: drag obstacles. Keys: space pause, s step, r reset, Esc quit.

use crate::error::{Error, Result};
use crate::render::view::View;
use crate::render::{FieldPath, Renderer};
use crate::session::Session;
use crate::sim::scenario::Scenario;
use glam::DVec2;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

fn wall_ms() -> f64 {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1e3
}

struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    view: View,
    force_field: bool,
}

impl Gpu {
    fn new(event_loop: &ActiveEventLoop, title: &str) -> Result<Self> {
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::LogicalSize::new(720.0, 960.0));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| Error::Gpu(format!("could not open a window: {e}")))?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        // The surface comes before the adapter so the adapter can be chosen to present to it.
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| Error::Gpu(format!("could not create a surface for the window: {e}")))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface: Some(&surface),
            force_fallback_adapter: false,
            apply_limit_buckets: false,
        }))
        .map_err(|e| Error::Gpu(format!("no GPU adapter can draw to this window ({e})")))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("panelnav view"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            experimental_features: Default::default(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: Default::default(),
        }))
        .map_err(|e| Error::Gpu(format!("could not open the GPU device: {e}")))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| {
                Error::Gpu("the window surface is not supported by the adapter".into())
            })?;
        let caps = surface.get_capabilities(&adapter);
        if let Some(f) = caps.formats.iter().copied().find(|f| !f.is_srgb()) {
            config.format = f;
        }
        surface.configure(&device, &config);
        let path = FieldPath::best_for(adapter.get_downlevel_capabilities().flags);
        let renderer = Renderer::new(
            &device,
            config.format,
            (config.width, config.height),
            1,
            path,
            crate::render::particle_pass::particles_supported(&adapter, path),
        );
        Ok(Gpu {
            window,
            surface,
            device,
            queue,
            renderer,
            view: View::fit(DVec2::ZERO, DVec2::ONE, config.width, config.height, 0.02),
            config,
            force_field: true,
        })
    }

    fn resize(&mut self, width: u32, height: u32) {
        self.config.width = width.max(1);
        self.config.height = height.max(1);
        self.surface.configure(&self.device, &self.config);
        self.renderer
            .resize(&self.device, (self.config.width, self.config.height));
        self.force_field = true;
    }

    fn draw(&mut self, session: &mut Session) -> Result<()> {
        let flow_changed = session.tick(wall_ms())?;
        let sc = session.sim.scenario();
        self.view = View::fit(
            sc.arena.min.0,
            sc.arena.max.0,
            self.config.width,
            self.config.height,
            0.02,
        );
        let frame = crate::render::scene::Frame::from_simulation(&session.sim, session.predicted());
        let redraw = flow_changed || std::mem::take(&mut self.force_field);
        self.renderer.update(
            &self.device,
            &self.queue,
            &frame,
            &self.view,
            &session.layers,
            redraw,
        );
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            _ => {
                self.surface.configure(&self.device, &self.config);
                self.force_field = true;
                return Ok(());
            }
        };
        let target = texture.texture.create_view(&Default::default());
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.renderer.render(&mut encoder, &target);
        self.queue.submit([encoder.finish()]);
        self.queue.present(texture);
        self.window.set_title(&format!(
            "panelnav: {} - t = {:.1} s, {} re-plans, {}",
            sc.name,
            session.sim.time_s(),
            session.sim.events.len(),
            session.status_text()
        ));
        Ok(())
    }
}

struct Viewer {
    session: Session,
    gpu: Option<Gpu>,
    cursor_px: DVec2,
    error: Option<Error>,
}

impl Viewer {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        self.error = Some(e);
        event_loop.exit();
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            let title = format!("panelnav: {}", self.session.sim.scenario().name);
            match Gpu::new(event_loop, &title) {
                Ok(g) => {
                    g.window.request_redraw();
                    self.gpu = Some(g);
                }
                Err(e) => self.fail(event_loop, e),
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gpu) = self.gpu.as_mut() else { return };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => gpu.resize(size.width, size.height),
            WindowEvent::RedrawRequested => {
                if let Err(e) = gpu.draw(&mut self.session) {
                    self.fail(event_loop, e);
                    return;
                }
                gpu.window.request_redraw();
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor_px = DVec2::new(position.x, position.y);
                if self.session.dragging() {
                    let p = gpu.view.world_from_pixel(self.cursor_px);
                    if let Err(e) = self.session.drag_to(p) {
                        log::info!("edit refused: {e}");
                    }
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => match state {
                ElementState::Pressed => {
                    let p = gpu.view.world_from_pixel(self.cursor_px);
                    self.session.begin_drag(p);
                }
                ElementState::Released => self.session.end_drag(),
            },
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } => {
                let result = match logical_key.as_ref() {
                    Key::Named(NamedKey::Space) => {
                        self.session.paused = !self.session.paused;
                        Ok(())
                    }
                    Key::Named(NamedKey::Escape) => {
                        event_loop.exit();
                        Ok(())
                    }
                    Key::Character("r") => self.session.reset(),
                    Key::Character("s") if self.session.paused => self.session.single_step(),
                    _ => Ok(()),
                };
                if let Err(e) = result {
                    self.fail(event_loop, e);
                }
            }
            _ => {}
        }
    }
}

/// Open a window on `scenario` and run until it is closed.
pub fn run(scenario: Scenario) -> Result<()> {
    let session = Session::new(scenario, Some(wall_ms))?;
    let event_loop = EventLoop::new().map_err(|e| {
        Error::Gpu(format!("no window system available ({e}); set DISPLAY or WAYLAND_DISPLAY, or use `panelnav render`"))
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut viewer = Viewer {
        session,
        gpu: None,
        cursor_px: DVec2::ZERO,
        error: None,
    };
    event_loop
        .run_app(&mut viewer)
        .map_err(|e| Error::Gpu(format!("window event loop: {e}")))?;
    viewer.error.map_or(Ok(()), Err)
}
