//! The canvas's pointer, wheel and click events and the page's keys, turned into session
//! actions (keys through the one key map, [`Action::from_key`]), and the animation loop.

use super::dom::{self, now_ms, report, set_text, show_error};
use super::navigate;
use super::shared::Shared;
use crate::render::scene::Frame;
use crate::session::readout::Readout;
use crate::session::{Action, Modifiers, Outcome};
use glam::DVec2;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// The focus ring stands this far clear of what it marks (m).
const FOCUS_GAP_M: f64 = 0.025;

/// World point under a mouse event on the canvas.
fn world_at(shared: &Shared, e: &web_sys::MouseEvent) -> DVec2 {
    shared.world_from_css(DVec2::new(e.offset_x() as f64, e.offset_y() as f64))
}

fn listen<E: JsCast + 'static>(
    target: &web_sys::EventTarget,
    name: &'static str,
    shared: &Rc<Shared>,
    f: impl Fn(&Shared, E) + 'static,
) -> Result<(), JsValue> {
    let shared = shared.clone();
    let cb = Closure::<dyn FnMut(web_sys::Event)>::new(move |e: web_sys::Event| {
        if let Ok(e) = e.dyn_into::<E>() {
            f(&shared, e);
        }
    });
    target.add_event_listener_with_callback(name, cb.as_ref().unchecked_ref())?;
    cb.forget();
    Ok(())
}

/// Apply the action `make` builds from the world point of a mouse event; reports the outcome
/// and returns whether the action applied.
fn act_at(
    shared: &Shared,
    what: &'static str,
    e: &web_sys::MouseEvent,
    make: impl FnOnce(DVec2) -> Action,
) -> bool {
    let action = make(world_at(shared, e));
    let applied = shared.with_session(what, |s| {
        let result = s.apply(action);
        report(&result);
        result.is_ok_and(|o| o != crate::session::Outcome::Ignored)
    });
    applied.unwrap_or(false)
}

/// Listen to the canvas and the page's keys.
pub fn install(shared: &Rc<Shared>) -> Result<(), JsValue> {
    let canvas = shared.canvas.clone();
    let target: &web_sys::EventTarget = canvas.as_ref();
    listen(
        target,
        "pointerdown",
        shared,
        |s, e: web_sys::PointerEvent| {
            // With Shift the drag is a fling: let go while moving and the obstacle keeps moving.
            let fling = e.shift_key();
            // The event's own time: a slow frame delays the handling, not the measurement.
            let t_ms = e.time_stamp();
            let down = |at| {
                if fling {
                    Action::FlingDown { at, t_ms }
                } else {
                    Action::PointerDown(at)
                }
            };
            // The middle button always pans; a press on empty space is the view's (see navigate).
            if e.button() != 1 && act_at(s, "pointerdown", &e, down) {
                if let Err(err) = s.canvas.set_pointer_capture(e.pointer_id()) {
                    log::warn!("pointer capture: {err:?}");
                }
                e.prevent_default();
            } else {
                navigate::press(s, &e);
            }
        },
    )?;
    listen(
        target,
        "pointermove",
        shared,
        |s, e: web_sys::PointerEvent| {
            let t_ms = e.time_stamp();
            act_at(s, "pointermove", &e, |at| Action::PointerMoveAt {
                at,
                t_ms,
            });
            navigate::moved(s, &e);
        },
    )?;
    for name in ["pointerup", "pointercancel"] {
        listen(target, name, shared, |s, e: web_sys::PointerEvent| {
            let t_ms = e.time_stamp();
            navigate::released(s, &e);
            if let Err(e) = s.with_session("pointerup", |s| {
                report(&s.apply(Action::PointerUpAt { t_ms }))
            }) {
                log::warn!("pointer up: {e:?}");
            }
        })?;
    }
    // The wheel zooms about the pointer; with Alt, over an obstacle, it rotates it (5 degrees a
    // notch).
    listen(target, "wheel", shared, |s, e: web_sys::WheelEvent| {
        if !e.alt_key() {
            navigate::wheel_zoom(s, &e);
            return;
        }
        let notches = e.delta_y().signum();
        if act_at(s, "wheel", &e, |at| Action::RotateAt { at, notches }) {
            e.prevent_default();
        }
    })?;
    // Double-click on free space adds a box (with shift: a circle).
    listen(target, "dblclick", shared, |s, e: web_sys::MouseEvent| {
        let circle = e.shift_key();
        act_at(s, "dblclick", &e, |at| {
            if circle {
                Action::AddCircle(at)
            } else {
                Action::AddBox(at)
            }
        });
    })?;
    // Right-click on an obstacle deletes it.
    listen(
        target,
        "contextmenu",
        shared,
        |s, e: web_sys::MouseEvent| {
            // A touch held still (the probe) raises a context menu too: not on the canvas.
            if act_at(s, "contextmenu", &e, Action::DeleteAt) || navigate::holding(s) {
                e.prevent_default();
            }
        },
    )?;
    let win = dom::window()?;
    listen(
        win.as_ref(),
        "keydown",
        shared,
        |s, e: web_sys::KeyboardEvent| keydown(s, &e),
    )?;
    Ok(())
}

/// A key: through the one key map ([`Action::from_key`]). Typing into a field is not a
/// command, and Space on a button presses the button. Tab and the arrows act on the arena only
/// while the canvas has focus; Tab past the last selectable thing leaves the canvas.
fn keydown(s: &Shared, e: &web_sys::KeyboardEvent) {
    let target = e
        .target()
        .and_then(|t| t.dyn_into::<web_sys::Element>().ok());
    let tag = target.as_ref().map(|el| el.tag_name()).unwrap_or_default();
    if matches!(tag.as_str(), "INPUT" | "SELECT" | "TEXTAREA") {
        return;
    }
    let key = e.key();
    let on_canvas = target.as_ref().is_some_and(|el| el.id() == s.canvas.id());
    let pressable = matches!(tag.as_str(), "BUTTON" | "A" | "SUMMARY");
    if pressable && matches!(key.as_str(), " " | "Enter") {
        return;
    }
    let modifiers = Modifiers {
        shift: e.shift_key(),
        ctrl: e.ctrl_key(),
        alt: e.alt_key(),
        meta: e.meta_key(),
    };
    if key == "0" && !(modifiers.ctrl || modifiers.alt || modifiers.meta) {
        with_fit(s);
        return;
    }
    let Some(action) = Action::from_key(&key, modifiers) else {
        return;
    };
    let arena_only = matches!(
        action,
        Action::FocusNext | Action::FocusPrevious | Action::MoveFocus(_)
    );
    if arena_only && !on_canvas {
        return;
    }
    // The page has nothing to close: Escape clears the selection.
    if action == Action::Quit {
        if let Ok(said) = s.with_session("keydown", |session| {
            session.set_focus(None);
            session.describe_focus()
        }) {
            set_text("live", &said);
        }
        return;
    }
    let result = s.with_session("keydown", |session| {
        let result = session.apply(action);
        report(&result);
        (result, session.describe_focus(), session.focus())
    });
    let Ok((result, said, focus)) = result else {
        log::warn!("key: busy");
        return;
    };
    match (action, &result) {
        (Action::FocusNext | Action::FocusPrevious, Ok(_)) => {
            // Past the last thing (or before the first), Tab moves on out of the canvas.
            if focus.is_some() {
                e.prevent_default();
                set_text("live", &said);
            } else {
                set_text("live", "Nothing selected in the arena.");
            }
        }
        // Nothing selected: the arrows pan the view.
        (Action::MoveFocus(delta), Ok(Outcome::Ignored)) => {
            e.prevent_default();
            navigate::pan_keys(s, delta);
        }
        (Action::MoveFocus(_), _) => {
            e.prevent_default();
            if result.is_ok() {
                set_text("live", &said);
            }
        }
        (Action::ZoomView { zoom_in }, Ok(_)) => navigate::zoom_keys(s, zoom_in),
        (Action::Probe, Ok(_)) => {
            if let Some(text) = navigate::probe_key(s) {
                set_text("live", &text);
            }
        }
        (Action::Help, Ok(_)) => {
            e.prevent_default();
            if let Ok(ev) = web_sys::Event::new("panelnav-help")
                && let Ok(w) = dom::window()
                && let Err(err) = w.dispatch_event(&ev)
            {
                log::warn!("help: {err:?}");
            }
        }
        (_, Ok(Outcome::Edited | Outcome::Done)) if is_selection_key(action) => {
            set_text("live", &said);
        }
        _ => {}
    }
    if matches!(result, Ok(Outcome::Edited)) {
        s.redraw(false);
    }
}

/// Keys whose outcome is told by what is then selected.
fn is_selection_key(action: Action) -> bool {
    matches!(
        action,
        Action::AddSomewhere { .. }
            | Action::AddElement(_)
            | Action::FlingSelected
            | Action::StopSelected
            | Action::RotateSelected { .. }
            | Action::DeleteSelected
    )
}

/// The `0` key: fit the arena into the canvas again.
fn with_fit(shared: &Shared) {
    if let Err(e) = shared.with("fit", |p| p.screen.camera.fit()) {
        log::debug!("fit: {e:?}");
    }
}

/// Draw one frame: advance the session, render, update the read-outs.
fn frame(shared: &Shared) {
    let result = shared.with("frame", |p| {
        let t = now_ms();
        let (last, _) = p.shared.frame_times.get();
        p.shared.frame_times.set((t, t - last));
        p.shared.fit_canvas(p.screen);
        p.shared.apply_pending(p.screen);
        navigate::record_frame(p.shared, p.screen, t - last);
        let flow_changed = match p.session.tick(t) {
            Ok(changed) => changed,
            Err(e) => {
                show_error(&format!("simulation error: {e}"));
                p.session.paused = true;
                false
            }
        };
        p.session.refresh_topology(t);
        p.session.drawn_flow();
        let focus_visible = p.shared.canvas.matches(":focus-visible").unwrap_or(false);
        let ring = if focus_visible {
            p.session.focus_outline(FOCUS_GAP_M)
        } else {
            None
        };
        let session = &*p.session;
        let mut frame = Frame::from_simulation(&session.sim, session.predicted());
        frame.flow = session.drawn_flow_cached();
        frame.parts = session.field_parts;
        frame.topology = session.topology();
        frame.ghost = session.ghost();
        frame.elements = session.free_elements();
        frame.focus_ring = ring;
        frame.particles_paused = session.particles_paused;
        p.screen
            .draw(&p.shared.gpu, &frame, &p.session.layers, flow_changed);
        p.shared.set_view(p.screen.view);
        update_dom(p.shared, &Readout::of(p.session), t - last);
        set_text("ghost-status", &p.session.ghost_text());
        // The leader's progress, while the robots are drawn (the first lesson hides them).
        if p.session.layers.contains(crate::session::Layer::Robots)
            && let Some(said) = p.shared.narrator.borrow_mut().update(p.session, t)
        {
            set_text("live", &said);
        }
    });
    if let Err(e) = result {
        log::debug!("frame skipped: {e:?}");
    }
}

fn update_dom(shared: &Shared, r: &Readout, frame_ms: f64) {
    set_text("backend", shared.gpu.backend_name());
    set_text("fieldpath", shared.path.name());
    set_text("replans", &r.replans.to_string());
    set_text("simtime", &r.sim_time_text());
    set_text("panels", &r.panels.to_string());
    set_text("solvems", &r.solve_text());
    set_text("framems", &format!("{frame_ms:.1} ms"));
    set_text("status", r.status);
}

/// The animation-frame closure, shared so that it can re-schedule itself.
type FrameCallback = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

fn request_frame(f: &Closure<dyn FnMut()>) -> Result<(), JsValue> {
    dom::window()?.request_animation_frame(f.as_ref().unchecked_ref())?;
    Ok(())
}

/// Start the animation loop. Each frame schedules the next before drawing, so a frame that
/// fails does not stop the loop.
pub fn animate(shared: &Rc<Shared>) -> Result<(), JsValue> {
    let tick: FrameCallback = Rc::new(RefCell::new(None));
    let next = tick.clone();
    let shared = shared.clone();
    *tick.borrow_mut() = Some(Closure::new(move || {
        let scheduled = match next.try_borrow() {
            Ok(f) => f.as_ref().map(request_frame),
            Err(_) => None,
        };
        if let Some(Err(e)) = scheduled {
            show_error(&format!("animation stopped: {e:?}"));
        }
        frame(&shared);
    }));
    // The closure holds `next`, a handle on itself: the loop lives as long as the page.
    if let Some(f) = tick.borrow().as_ref() {
        request_frame(f)?;
    }
    Ok(())
}
