//! The page's state and the guard every call goes through. A call takes the session and the
//! screen out of their slots and puts them back when it returns. A panic in wasm aborts the
//! call where it is (no unwinding), so it would leave them taken: the panic hook records what
//! failed, and the next call rebuilds whatever is missing (the session from the last scene that
//! worked, the screen on the same canvas) instead of answering "busy" for ever.

use super::dom::{self, now_ms, set_text, show_error};
use crate::render::FieldPath;
use crate::render::gpu::Gpu;
use crate::render::screen::Screen;
use crate::render::view::View;
use crate::session::Session;
use crate::session::guard::{self, GuardedSession, set_call, take_panic};
use crate::session::slot::Slot;
use glam::DVec2;
use std::cell::Cell;
use wasm_bindgen::prelude::*;

/// Record a panic (from the panic hook): the next call recovers.
pub fn record_panic(info: &std::panic::PanicHookInfo<'_>) {
    guard::record_panic(&info.to_string());
}

/// Everything the page's calls share.
pub struct Shared {
    /// The GPU.
    pub gpu: Gpu,
    /// The instance the canvas surface comes from.
    pub instance: wgpu::Instance,
    /// The canvas `#view`.
    pub canvas: web_sys::HtmlCanvasElement,
    /// The field is evaluated at `1 / divisor` of the canvas resolution.
    pub divisor: u32,
    /// The field path.
    pub path: FieldPath,
    session: GuardedSession,
    screen: Slot<Screen>,
    /// Wall time of the last frame (ms) and the time between the last two (ms).
    pub frame_times: Cell<(f64, f64)>,
    /// The next frame re-evaluates the field (`.0`) and restarts the particles (`.1`).
    pending: Cell<(bool, bool)>,
    /// The view of the last frame.
    view: Cell<View>,
    /// Pan, zoom, probe and particle-budget state.
    pub view_nav: super::navigate::NavState,
    /// What the live region said last, and when it speaks again.
    pub narrator: std::cell::RefCell<crate::session::describe::Narrator>,
}

/// What a call may touch.
pub struct Parts<'a> {
    /// The session.
    pub session: &'a mut Session,
    /// The canvas and its renderer.
    pub screen: &'a mut Screen,
    /// The rest.
    pub shared: &'a Shared,
}

impl Shared {
    /// The shared state of a started page.
    pub fn new(
        gpu: Gpu,
        instance: wgpu::Instance,
        canvas: web_sys::HtmlCanvasElement,
        divisor: u32,
        session: Session,
        screen: Screen,
    ) -> Shared {
        Shared {
            path: gpu.path,
            gpu,
            instance,
            canvas,
            divisor,
            session: GuardedSession::new(session, Some(now_ms)),
            screen: Slot::new(screen),
            frame_times: Cell::new((now_ms(), 0.0)),
            pending: Cell::new((false, false)),
            view: Cell::new(View::of_arena((DVec2::ZERO, DVec2::ONE), 1, 1)),
            view_nav: Default::default(),
            narrator: Default::default(),
        }
    }

    /// Run `f` on the session and the screen; `what` names the call in a panic message. After
    /// the call the scene is remembered as the last that worked. Fails only when another call
    /// is in progress (an event during a call) or when recovery from a panic failed.
    pub fn with<R>(&self, what: &str, f: impl FnOnce(Parts<'_>) -> R) -> Result<R, JsValue> {
        self.recover();
        let Some(mut session) = self.session.take() else {
            return Err(JsValue::from_str("the demo is busy"));
        };
        let Some(mut screen) = self.screen.take() else {
            self.session.put(session, false);
            return Err(JsValue::from_str("the demo is busy"));
        };
        set_call(what);
        let r = f(Parts {
            session: &mut session,
            screen: &mut screen,
            shared: self,
        });
        set_call("");
        self.session.put(session, what != "frame");
        self.screen.put(screen);
        Ok(r)
    }

    /// Run `f` on the session only (the screen stays put, so a panic in `f` cannot cost the
    /// renderer); otherwise as [`Shared::with`].
    pub fn with_session<R>(
        &self,
        what: &str,
        f: impl FnOnce(&mut Session) -> R,
    ) -> Result<R, JsValue> {
        self.recover();
        let Some(mut session) = self.session.take() else {
            return Err(JsValue::from_str("the demo is busy"));
        };
        set_call(what);
        let r = f(&mut session);
        set_call("");
        self.session.put(session, true);
        Ok(r)
    }

    /// Have the next frame re-evaluate the field and, with `restart_particles`, park the
    /// particles so that they spawn afresh (after another scene was loaded).
    pub fn redraw(&self, restart_particles: bool) {
        let (_, restart) = self.pending.get();
        self.pending.set((true, restart || restart_particles));
    }

    /// Apply what [`Shared::redraw`] asked for to `screen`.
    pub fn apply_pending(&self, screen: &mut Screen) {
        let (field, particles) = self.pending.replace((false, false));
        if field {
            screen.redraw_field();
        }
        if particles {
            screen.renderer.reset_particles();
        }
    }

    /// After a panic: rebuild what the aborted call left taken and say so in the note line.
    /// Returns the panic's message, if there was one.
    pub fn recover(&self) -> Option<String> {
        let message = take_panic()?;
        let mut restored = Vec::new();
        match self.session.restore() {
            Ok(true) => {
                self.redraw(true);
                restored.push("restarted from the last scene that worked");
            }
            Ok(false) => {}
            Err(e) => show_error(&format!("{message}; could not restart: {e}")),
        }
        if self.screen.is_empty() {
            match self.rebuild_screen() {
                Ok(s) => {
                    self.screen.put(Box::new(s));
                    restored.push("the renderer was set up again");
                }
                Err(e) => show_error(&format!(
                    "{message}; the renderer could not be set up again ({e}): reload the page \
                     (the scene is kept in the address bar)"
                )),
            }
        }
        let note = if restored.is_empty() {
            message.clone()
        } else {
            format!("{message}; {}", restored.join(", "))
        };
        log::error!("{note}");
        set_text("dragnote", &note);
        Some(note)
    }

    fn rebuild_screen(&self) -> Result<Screen, String> {
        let surface = self
            .instance
            .create_surface(wgpu::SurfaceTarget::Canvas(self.canvas.clone()))
            .map_err(|e| e.to_string())?;
        let size = (self.canvas.width(), self.canvas.height());
        Screen::new(&self.gpu, surface, size, self.divisor, self.path).map_err(|e| e.to_string())
    }

    /// Match the canvas's backing store to its CSS size times the device pixel ratio.
    pub fn fit_canvas(&self, screen: &mut Screen) {
        let dpr = dom::window()
            .map(|w| w.device_pixel_ratio())
            .unwrap_or(1.0)
            .max(0.5);
        let css = |v: i32| ((v as f64) * dpr).round().max(1.0) as u32;
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        let w = css(self.canvas.client_width()).min(max);
        let h = css(self.canvas.client_height()).min(max);
        if (w, h) != screen.size() {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
            screen.resize(&self.gpu.device, (w, h));
        }
    }

    /// Remember the view of the frame just drawn (pointer events and probes map through it).
    pub fn set_view(&self, view: View) {
        self.view.set(view);
    }

    /// The world point under a CSS-pixel position on the canvas.
    pub fn world_from_css(&self, css: DVec2) -> DVec2 {
        self.view
            .get()
            .world_from_pixel(css * self.pixels_per_css())
    }

    /// The CSS-pixel position on the canvas of a world point.
    pub fn css_from_world(&self, p: DVec2) -> DVec2 {
        self.view.get().pixel_from_world(p) / self.pixels_per_css()
    }

    /// Canvas backing pixels per CSS pixel, in x and y.
    pub fn pixels_per_css(&self) -> DVec2 {
        DVec2::new(
            self.canvas.width() as f64 / self.canvas.client_width().max(1) as f64,
            self.canvas.height() as f64 / self.canvas.client_height().max(1) as f64,
        )
    }
}
