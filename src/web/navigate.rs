//! Pan, zoom and the velocity probe on the canvas, and the particle budget.
//!
//! Gestures that start on empty space (a press the session ignores: no obstacle, target or
//! robot under it) belong to the view: a drag pans, a second finger pinches (zoom about the
//! fingers' midpoint), a press held still for [`PROBE_HOLD_MS`] shows the probe (the velocity
//! there and its parts) until released; the middle button always pans. The wheel zooms about
//! the pointer (a trackpad pinch arrives as a wheel with Ctrl); Alt + wheel over an obstacle
//! turns it, as the wheel alone did before. The `0` key fits the arena again.

use super::App;
use super::dom::{now_ms, set_text};
use super::shared::Shared;
use crate::render::camera::ZOOM_STEP;
use crate::render::particle_budget::ParticleBudget;
use crate::render::particle_pass::PARTICLE_COUNT;
use crate::session::readout;
use glam::DVec2;
use std::cell::RefCell;
use wasm_bindgen::prelude::*;

/// A press held this long (ms) without moving shows the probe.
pub const PROBE_HOLD_MS: f64 = 300.0;
/// A press that moves further than this (CSS px) before the hold time is a pan.
pub const PAN_SLOP_CSS_PX: f64 = 4.0;
/// Zoom per pixel of wheel travel (a 100 px notch zooms by about 1.22).
const ZOOM_PER_WHEEL_PX: f64 = 0.002;
/// The same for a trackpad pinch, which browsers send as a wheel with Ctrl and small deltas.
const ZOOM_PER_PINCH_PX: f64 = 0.01;
/// Wheel pixels per line and per page (`WheelEvent.deltaMode` 1 and 2).
const WHEEL_LINE_PX: f64 = 16.0;
const WHEEL_PAGE_PX: f64 = 400.0;
/// Particles the budget starts from before any frame was measured.
const START_PARTICLES: u32 = 2048;

/// What the pointers on empty space are doing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
enum Gesture {
    /// Nothing.
    #[default]
    Idle,
    /// Pressed, neither moved nor held long enough yet (`t_ms`: the press's event time).
    Pending { id: i32, start: DVec2, t_ms: f64 },
    /// Dragging the picture; `last` is the pointer's last position (CSS px).
    Pan { id: i32, last: DVec2 },
    /// Holding the probe at `at` (CSS px).
    Probe { id: i32, at: DVec2 },
    /// Two pointers: pinch zoom and pan.
    Pinch { a: (i32, DVec2), b: (i32, DVec2) },
}

/// The page's view-navigation state: the gesture in progress and the particle budget.
pub struct NavState {
    gesture: RefCell<Gesture>,
    budget: RefCell<ParticleBudget>,
}

impl Default for NavState {
    fn default() -> Self {
        NavState {
            gesture: RefCell::new(Gesture::Idle),
            budget: RefCell::new(ParticleBudget::new(START_PARTICLES, PARTICLE_COUNT)),
        }
    }
}

fn css_of(e: &web_sys::MouseEvent) -> DVec2 {
    DVec2::new(e.offset_x() as f64, e.offset_y() as f64)
}

/// Apply `f` to the camera with the fitted view of the last frame, in canvas pixels.
fn with_camera(
    shared: &Shared,
    what: &str,
    f: impl FnOnce(&mut crate::render::camera::Camera, &crate::render::view::View, DVec2),
) {
    let scale = shared.pixels_per_css();
    if let Err(e) = shared.with(what, |p| {
        let fitted = p.screen.fitted;
        f(&mut p.screen.camera, &fitted, scale)
    }) {
        log::debug!("{what}: {e:?}");
    }
}

/// A press the session did not take (empty space): start a view gesture.
pub fn press(shared: &Shared, e: &web_sys::PointerEvent) {
    // The right button is for the context menu (delete), not the view.
    if e.button() > 1 {
        return;
    }
    let at = css_of(e);
    let id = e.pointer_id();
    let mut g = shared.view_nav.gesture.borrow_mut();
    *g = match *g {
        Gesture::Pending { id: a, start, .. } if a != id => Gesture::Pinch {
            a: (a, start),
            b: (id, at),
        },
        Gesture::Pan { id: a, last } if a != id => Gesture::Pinch {
            a: (a, last),
            b: (id, at),
        },
        _ if e.button() == 1 => Gesture::Pan { id, last: at },
        _ => Gesture::Pending {
            id,
            start: at,
            t_ms: e.time_stamp(),
        },
    };
    drop(g);
    if let Err(err) = shared.canvas.set_pointer_capture(id) {
        log::warn!("pointer capture: {err:?}");
    }
    e.prevent_default();
}

/// A pointer moved: pan, pinch or move the probe.
pub fn moved(shared: &Shared, e: &web_sys::PointerEvent) {
    let at = css_of(e);
    let id = e.pointer_id();
    let now = e.time_stamp();
    let before = *shared.view_nav.gesture.borrow();
    let (next, pan_css, pinch) = match before {
        Gesture::Pending { id: p, start, t_ms } if p == id => {
            if now - t_ms >= PROBE_HOLD_MS {
                (Gesture::Probe { id, at }, None, None)
            } else if at.distance(start) > PAN_SLOP_CSS_PX {
                (Gesture::Pan { id, last: at }, Some(at - start), None)
            } else {
                (before, None, None)
            }
        }
        Gesture::Pan { id: p, last } if p == id => {
            (Gesture::Pan { id, last: at }, Some(at - last), None)
        }
        Gesture::Probe { id: p, .. } if p == id => (Gesture::Probe { id, at }, None, None),
        Gesture::Pinch { a, b } if a.0 == id || b.0 == id => {
            let (a2, b2) = if a.0 == id {
                ((id, at), b)
            } else {
                (a, (id, at))
            };
            let old = (a.1, b.1);
            (
                Gesture::Pinch { a: a2, b: b2 },
                None,
                Some((old, (a2.1, b2.1))),
            )
        }
        _ => (before, None, None),
    };
    *shared.view_nav.gesture.borrow_mut() = next;
    if let Some(d) = pan_css {
        with_camera(shared, "pan", |c, fitted, scale| {
            c.pan_by_pixels(fitted, d * scale)
        });
    }
    if let Some(((a0, b0), (a1, b1))) = pinch {
        let (d0, d1) = (a0.distance(b0), a1.distance(b1));
        if d0 > 1.0 && d1 > 1.0 {
            let (m0, m1) = (0.5 * (a0 + b0), 0.5 * (a1 + b1));
            with_camera(shared, "pinch", |c, fitted, scale| {
                c.pan_by_pixels(fitted, (m1 - m0) * scale);
                c.zoom_about(fitted, m1 * scale, d1 / d0);
            });
        }
    }
}

/// A pointer went up or was cancelled: end its gesture (a pinch left with one finger pans).
pub fn released(shared: &Shared, e: &web_sys::PointerEvent) {
    let id = e.pointer_id();
    let mut g = shared.view_nav.gesture.borrow_mut();
    *g = match *g {
        Gesture::Pinch { a, b } if a.0 == id => Gesture::Pan { id: b.0, last: b.1 },
        Gesture::Pinch { a, b } if b.0 == id => Gesture::Pan { id: a.0, last: a.1 },
        Gesture::Pinch { .. } => *g,
        _ => Gesture::Idle,
    };
}

/// Whether a press on empty space is in progress (pending, probing, panning or pinching).
pub fn holding(shared: &Shared) -> bool {
    *shared.view_nav.gesture.borrow() != Gesture::Idle
}

/// The pointer id of a probe the `w` key set (no pointer has it).
const KEY_PROBE_ID: i32 = -1;
/// An arrow key pans the view by this many times its selection step (m).
const PAN_PER_KEY_STEP: f64 = 4.0;

/// The arrow keys with nothing selected: pan the view `delta` (m of a key step) the arrow's
/// way, the picture moving the other way.
pub fn pan_keys(shared: &Shared, delta: DVec2) {
    with_camera(shared, "pan keys", |c, fitted, _| {
        let m_per_px = c.view(fitted).meters_per_pixel().max(1e-9);
        let world = delta * PAN_PER_KEY_STEP;
        c.pan_by_pixels(fitted, DVec2::new(-world.x, world.y) / m_per_px);
    });
}

/// `[` and `]`: zoom the view out or in a step about its middle.
pub fn zoom_keys(shared: &Shared, zoom_in: bool) {
    let factor = if zoom_in { ZOOM_STEP } else { 1.0 / ZOOM_STEP };
    with_camera(shared, "zoom keys", |c, f, _| c.zoom_centered(f, factor));
}

/// The `w` key: probe at the selection (or the middle of the view) until it is pressed again
/// or a pointer goes down; returns the velocity and its parts in words, for the live region.
pub fn probe_key(shared: &Shared) -> Option<String> {
    let mut g = shared.view_nav.gesture.borrow_mut();
    if let Gesture::Probe {
        id: KEY_PROBE_ID, ..
    } = *g
    {
        *g = Gesture::Idle;
        return Some("Probe off.".into());
    }
    drop(g);
    let (at, parts) = shared
        .with("probe key", |p| {
            let view = p.screen.camera.view(&p.screen.fitted);
            let at = p
                .session
                .focus()
                .and_then(|f| p.session.focus_position(f))
                .unwrap_or(0.5 * (view.world_min + view.world_max));
            (at, p.session.drawn_flow_cached().velocity_parts(at))
        })
        .ok()?;
    let css = shared.css_from_world(at);
    *shared.view_nav.gesture.borrow_mut() = Gesture::Probe {
        id: KEY_PROBE_ID,
        at: css,
    };
    let uv = |v: DVec2| format!("u {:.3}, v {:.3}", v.x, v.y);
    Some(format!(
        "Velocity at ({:.2}, {:.2}) m: {} m/s ({:.3} m/s); freestream {}, sink {}, panels {}.",
        at.x,
        at.y,
        uv(parts.total()),
        parts.total().length(),
        uv(parts.freestream),
        uv(parts.sink),
        uv(parts.panels)
    ))
}

/// The wheel: zoom about the pointer.
pub fn wheel_zoom(shared: &Shared, e: &web_sys::WheelEvent) {
    let unit = match e.delta_mode() {
        1 => WHEEL_LINE_PX,
        2 => WHEEL_PAGE_PX,
        _ => 1.0,
    };
    let rate = if e.ctrl_key() {
        ZOOM_PER_PINCH_PX
    } else {
        ZOOM_PER_WHEEL_PX
    };
    let factor = (-e.delta_y() * unit * rate).exp();
    let at = css_of(e);
    with_camera(shared, "wheel zoom", |c, fitted, scale| {
        c.zoom_about(fitted, at * scale, factor)
    });
    e.prevent_default();
}

/// Feed the time since the last frame to the particle budget and hand the budget to the
/// renderer; shows the count in `#particle-count` and the zoom in `#zoom-level`.
pub fn record_frame(shared: &Shared, screen: &mut crate::render::screen::Screen, frame_ms: f64) {
    let budget = shared.view_nav.budget.borrow_mut().record_frame(frame_ms);
    screen.renderer.set_particle_budget(Some(budget));
    let text = match screen.renderer.particle_pass() {
        Some(_) => budget.to_string(),
        None => "-".to_string(),
    };
    set_text("particle-count", &text);
    set_text("zoom-level", &format!("{:.2}x", screen.camera.zoom()));
}

/// The probe's read-out: the point and the velocity there with its parts (m/s).
#[derive(serde::Serialize)]
struct ProbeReadout {
    /// Where on the canvas (CSS px).
    css: [f64; 2],
    /// Where in the world (m).
    world: [f64; 2],
    /// The velocity there.
    total: [f64; 2],
    /// Its freestream part.
    freestream: [f64; 2],
    /// Its sink part.
    sink: [f64; 2],
    /// Its panels' part.
    panels: [f64; 2],
}

#[wasm_bindgen]
impl App {
    /// The visible world rectangle `[x_min, y_min, x_max, y_max]` (m) of the current view.
    pub fn view(&self) -> Result<Vec<f64>, JsValue> {
        self.shared.with("view", |p| {
            let v = p.screen.camera.view(&p.screen.fitted);
            vec![v.world_min.x, v.world_min.y, v.world_max.x, v.world_max.y]
        })
    }

    /// The magnification over the fitted view (1: the whole arena fits).
    pub fn zoom(&self) -> Result<f64, JsValue> {
        self.shared.with("zoom", |p| p.screen.camera.zoom())
    }

    /// Zoom in one step about the middle of the canvas.
    pub fn zoom_in(&self) {
        with_camera(&self.shared, "zoom_in", |c, f, _| {
            c.zoom_centered(f, ZOOM_STEP)
        });
    }

    /// Zoom out one step about the middle of the canvas.
    pub fn zoom_out(&self) {
        with_camera(&self.shared, "zoom_out", |c, f, _| {
            c.zoom_centered(f, 1.0 / ZOOM_STEP)
        });
    }

    /// Fit the arena into the canvas again.
    pub fn zoom_fit(&self) {
        with_camera(&self.shared, "zoom_fit", |c, _, _| c.fit());
    }

    /// The probe as JSON `{"css", "world", "total", "freestream", "sink", "panels"}` while a
    /// press on empty space is held still (or moved after the hold); `null` otherwise.
    pub fn probe(&self) -> Result<Option<String>, JsValue> {
        let mut g = self.shared.view_nav.gesture.borrow_mut();
        // A press held still sends no events: the hold time is checked when asked.
        if let Gesture::Pending { id, start, t_ms } = *g
            && now_ms() - t_ms >= PROBE_HOLD_MS
        {
            *g = Gesture::Probe { id, at: start };
        }
        let Gesture::Probe { at, .. } = *g else {
            return Ok(None);
        };
        drop(g);
        self.probe_at(at.x, at.y).map(Some)
    }

    /// The probe's JSON (see [`App::probe`]) for a CSS-pixel position on the canvas.
    pub fn probe_at(&self, css_x: f64, css_y: f64) -> Result<String, JsValue> {
        let css = DVec2::new(css_x, css_y);
        let w = self.shared.world_from_css(css);
        let parts = self
            .shared
            .with_session("probe_at", |s| s.drawn_flow_cached().velocity_parts(w))?;
        let xy = |v: DVec2| [v.x, v.y];
        readout::to_json(&ProbeReadout {
            css: xy(css),
            world: xy(w),
            total: xy(parts.total()),
            freestream: xy(parts.freestream),
            sink: xy(parts.sink),
            panels: xy(parts.panels),
        })
        .map_err(super::dom::js_err)
    }

    /// Particles the budget allows now.
    pub fn particle_budget(&self) -> u32 {
        self.shared.view_nav.budget.borrow().budget()
    }

    /// Test and diagnostic hook: feed `count` artificial frame times of `frame_ms` to the
    /// particle budget, as if that many frames had taken that long; returns the budget after.
    pub fn simulate_frame_ms(&self, frame_ms: f64, count: Option<u32>) -> u32 {
        let mut b = self.shared.view_nav.budget.borrow_mut();
        for _ in 0..count.unwrap_or(1).min(10_000) {
            b.record_frame(frame_ms);
        }
        b.budget()
    }
}
