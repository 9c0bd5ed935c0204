//! The native window (`panelnav view`): the same session, actions, keys and renderer as the
//! browser demo, in a winit window. Mouse: drag an obstacle, the target or (paused) a robot;
//! drag an obstacle with Shift held and let go to fling it (it keeps moving; a slow fling
//! stops it); drag empty space (or with the middle button) to pan, the wheel zooms about the
//! pointer, Alt + wheel rotates an obstacle, double-click adds a box (shift: a circle),
//! right-click deletes. Keys: the page's, through the one key map [`Action::from_key`] (Tab
//! selects, the arrows move the selection, q/e turn it, Delete, b/c add, f/x fling and stop,
//! space pause, s step, r reset, +/-, p particles, ? lists the keys in the terminal, Esc
//! quits); `0` fits the arena again (the view is the window's).

use crate::error::{Error, Result};
use crate::render::scene::Frame;
use crate::render::screen::Screen;
use crate::session::{Action, Modifiers, Outcome, Session};
use crate::sim::scenario::Scenario;
use glam::DVec2;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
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

/// The window with its GPU and screen.
struct Gpu {
    window: Arc<Window>,
    gpu: crate::render::gpu::Gpu,
    screen: Screen,
    /// The last refusal, shown in the title until the next edit works.
    note: Option<String>,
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
        let gpu = pollster::block_on(crate::render::gpu::Gpu::new(&instance, Some(&surface)))?;
        let size = window.inner_size();
        let path = gpu.path;
        let screen = Screen::new(&gpu, surface, (size.width, size.height), 1, path)?;
        Ok(Gpu {
            window,
            gpu,
            screen,
            note: None,
        })
    }

    fn resize(&mut self, width: u32, height: u32) {
        self.screen.resize(&self.gpu.device, (width, height));
    }

    /// Advance and draw one frame. A simulation error pauses the run and shows in the title
    /// (the window stays open, as on the page).
    fn draw(&mut self, session: &mut Session) {
        let flow_changed = session.tick(wall_ms()).unwrap_or_else(|e| {
            log::warn!("simulation error: {e}");
            self.note = Some(format!("simulation error: {e}"));
            session.paused = true;
            false
        });
        session.drawn_flow();
        let ring = session.focus_outline(FOCUS_GAP_M);
        let mut frame = Frame::from_simulation(&session.sim, session.predicted());
        frame.flow = session.drawn_flow_cached();
        frame.ghost = session.ghost();
        frame.elements = session.free_elements();
        frame.focus_ring = ring;
        frame.particles_paused = session.particles_paused;
        self.screen
            .draw(&self.gpu, &frame, &session.layers, flow_changed);
        let selected = session
            .focus()
            .map(|f| format!(" - selected: {}", session.focus_name(f)))
            .unwrap_or_default();
        self.window.set_title(&format!(
            "panelnav: {} - t = {:.1} s, {} re-plans, {}{selected}{}{}",
            session.sim.scenario().name,
            session.sim.time_s(),
            session.sim.events().len(),
            session.status_text(),
            session
                .ghost()
                .map(|_| format!(" - {}", session.ghost_text()))
                .unwrap_or_default(),
            self.note
                .as_deref()
                .map(|n| format!(" - {n}"))
                .unwrap_or_default()
        ));
    }
}

/// The focus ring stands this far clear of what it marks (m).
const FOCUS_GAP_M: f64 = 0.025;

/// Two presses closer than this in time (ms) and space (px) make a double-click.
const DOUBLE_CLICK_MS: f64 = 400.0;
const DOUBLE_CLICK_PX: f64 = 6.0;

struct Viewer {
    session: Session,
    gpu: Option<Gpu>,
    cursor_px: DVec2,
    modifiers: Modifiers,
    last_press: Option<(f64, DVec2)>,
    /// The cursor position (px) of the last pan step while a drag pans the view.
    panning: Option<DVec2>,
    error: Option<Error>,
}

impl Viewer {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        self.error = Some(e);
        event_loop.exit();
    }

    /// Apply `action`; a refusal is reported (log and title) and the window stays open.
    /// Returns whether the action was taken (not ignored, not refused).
    fn act(&mut self, event_loop: &ActiveEventLoop, action: Action) -> bool {
        match self.session.apply(action) {
            Ok(Outcome::Quit) => {
                event_loop.exit();
                true
            }
            Ok(Outcome::Help) => {
                // The window has no room for the list: it goes to the terminal.
                println!("{}", Action::keys_help());
                if let Some(gpu) = &mut self.gpu {
                    gpu.note = Some("keys listed in the terminal".into());
                }
                true
            }
            Ok(Outcome::Ignored) => false,
            Ok(_) => {
                if let Some(gpu) = &mut self.gpu {
                    gpu.note = None;
                }
                true
            }
            Err(e) => {
                log::warn!("refused: {e}");
                if let Some(gpu) = &mut self.gpu {
                    gpu.note = Some(format!("refused: {e}"));
                }
                false
            }
        }
    }

    /// A key's action; the view's own (pan with nothing selected, zoom, probe) are the
    /// window's to do.
    fn key(&mut self, event_loop: &ActiveEventLoop, action: Action) {
        let pan = matches!(action, Action::MoveFocus(_)) && self.session.focus().is_none();
        if matches!(action, Action::MoveFocus(_)) && !pan {
            self.act(event_loop, action);
            return;
        }
        let Some(gpu) = self.gpu.as_mut() else { return };
        let fitted = gpu.screen.fitted;
        match action {
            Action::MoveFocus(delta) => {
                let m_per_px = gpu.screen.camera.view(&fitted).meters_per_pixel().max(1e-9);
                let world = delta * 4.0;
                let px = DVec2::new(-world.x, world.y) / m_per_px;
                gpu.screen.camera.pan_by_pixels(&fitted, px);
            }
            Action::ZoomView { zoom_in } => {
                let step = crate::render::camera::ZOOM_STEP;
                let factor = if zoom_in { step } else { 1.0 / step };
                gpu.screen.camera.zoom_centered(&fitted, factor);
            }
            Action::Probe => {
                let view = gpu.screen.camera.view(&fitted);
                let at = self
                    .session
                    .focus()
                    .and_then(|f| self.session.focus_position(f))
                    .unwrap_or(0.5 * (view.world_min + view.world_max));
                let v = self.session.drawn_flow_cached().velocity(at);
                gpu.note = Some(format!(
                    "velocity at ({:.2}, {:.2}) m: ({:.3}, {:.3}) m/s",
                    at.x, at.y, v.x, v.y
                ));
            }
            _ => {
                self.act(event_loop, action);
            }
        }
    }

    fn cursor_world(&self) -> Option<DVec2> {
        self.gpu
            .as_ref()
            .map(|g| g.screen.view.world_from_pixel(self.cursor_px))
    }
}

/// The web name of a winit key (as [`Action::from_key`] reads it).
fn key_name(key: &Key) -> Option<&str> {
    match key {
        Key::Character(c) => Some(c.as_str()),
        Key::Named(NamedKey::Space) => Some(" "),
        Key::Named(NamedKey::Tab) => Some("Tab"),
        Key::Named(NamedKey::ArrowLeft) => Some("ArrowLeft"),
        Key::Named(NamedKey::ArrowRight) => Some("ArrowRight"),
        Key::Named(NamedKey::ArrowUp) => Some("ArrowUp"),
        Key::Named(NamedKey::ArrowDown) => Some("ArrowDown"),
        Key::Named(NamedKey::Delete) => Some("Delete"),
        Key::Named(NamedKey::Backspace) => Some("Backspace"),
        Key::Named(NamedKey::Escape) => Some("Escape"),
        _ => None,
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
                gpu.draw(&mut self.session);
                gpu.window.request_redraw();
            }
            WindowEvent::ModifiersChanged(m) => {
                let s = m.state();
                self.modifiers = Modifiers {
                    shift: s.shift_key(),
                    ctrl: s.control_key(),
                    alt: s.alt_key(),
                    meta: s.super_key(),
                };
            }
            WindowEvent::CursorMoved { position, .. } => {
                let cursor = DVec2::new(position.x, position.y);
                if let Some(last) = self.panning.replace(cursor) {
                    let fitted = gpu.screen.fitted;
                    gpu.screen.camera.pan_by_pixels(&fitted, cursor - last);
                }
                self.cursor_px = cursor;
                if let Some(p) = self.cursor_world() {
                    let t_ms = wall_ms();
                    self.act(event_loop, Action::PointerMoveAt { at: p, t_ms });
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let Some(p) = self.cursor_world() else { return };
                match (button, state) {
                    (MouseButton::Left, ElementState::Pressed) => {
                        let now = wall_ms();
                        let double = self.last_press.is_some_and(|(t, at)| {
                            now - t < DOUBLE_CLICK_MS
                                && at.distance(self.cursor_px) < DOUBLE_CLICK_PX
                        });
                        self.last_press = Some((now, self.cursor_px));
                        if double && self.session.pick(p).is_none() {
                            self.last_press = None;
                            let add = if self.modifiers.shift {
                                Action::AddCircle(p)
                            } else {
                                Action::AddBox(p)
                            };
                            self.act(event_loop, add);
                        } else if self.modifiers.shift {
                            self.act(event_loop, Action::FlingDown { at: p, t_ms: now });
                        } else if !self.act(event_loop, Action::PointerDown(p)) {
                            // Nothing to drag here: the drag pans the view.
                            self.panning = Some(self.cursor_px);
                        }
                    }
                    (MouseButton::Middle, ElementState::Pressed) => {
                        self.panning = Some(self.cursor_px);
                    }
                    (MouseButton::Middle, ElementState::Released) => self.panning = None,
                    (MouseButton::Left, ElementState::Released) => {
                        self.panning = None;
                        self.act(event_loop, Action::PointerUpAt { t_ms: wall_ms() });
                    }
                    (MouseButton::Right, ElementState::Pressed) => {
                        self.act(event_loop, Action::DeleteAt(p));
                    }
                    _ => {}
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let notches = match delta {
                    MouseScrollDelta::LineDelta(_, y) => -f64::from(y),
                    MouseScrollDelta::PixelDelta(d) => -d.y,
                };
                if self.modifiers.alt {
                    if let Some(at) = self.cursor_world() {
                        self.act(event_loop, Action::RotateAt { at, notches });
                    }
                } else if let Some(gpu) = &mut self.gpu {
                    // A line notch zooms by 1.2; pixel deltas (trackpads) by 1.2 per 50 px.
                    let lines = match delta {
                        MouseScrollDelta::LineDelta(_, y) => f64::from(y),
                        MouseScrollDelta::PixelDelta(d) => d.y / 50.0,
                    };
                    let fitted = gpu.screen.fitted;
                    gpu.screen
                        .camera
                        .zoom_about(&fitted, self.cursor_px, 1.2f64.powf(lines));
                }
            }
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } => {
                if key_name(&logical_key) == Some("0") {
                    gpu.screen.camera.fit();
                } else if let Some(action) =
                    key_name(&logical_key).and_then(|k| Action::from_key(k, self.modifiers))
                {
                    self.key(event_loop, action);
                }
            }
            _ => {}
        }
    }
}

/// Open a window on `scenario` and run until it is closed.
pub fn run(scenario: Scenario) -> Result<()> {
    run_with(scenario, false)
}

/// As [`run`], with the planner comparison's APF ghost leader on when `ghost` is set.
pub fn run_with(scenario: Scenario, ghost: bool) -> Result<()> {
    let mut session = Session::new(scenario, Some(wall_ms))?;
    session.set_ghost(ghost)?;
    let event_loop = EventLoop::new().map_err(|e| {
        Error::Gpu(format!("no window system available ({e}); set DISPLAY or WAYLAND_DISPLAY, or use `panelnav render`"))
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut viewer = Viewer {
        session,
        gpu: None,
        cursor_px: DVec2::ZERO,
        modifiers: Modifiers::default(),
        last_press: None,
        panning: None,
        error: None,
    };
    event_loop
        .run_app(&mut viewer)
        .map_err(|e| Error::Gpu(format!("window event loop: {e}")))?;
    viewer.error.map_or(Ok(()), Err)
}
