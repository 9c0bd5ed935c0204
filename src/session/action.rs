//! Every user action a viewer offers, in one place: the page and the native window turn their
//! events into an [`Action`] (keys through the one key map, [`Action::from_key`]) and hand it to
//! [`Session::apply`], so both behave the same. A refused action leaves the session as it was
//! and returns the reason; it never ends the session.

use super::elements::ElementKind;
use super::focus::{KEY_BIG_STEP_M, KEY_STEP_M, KEY_STRENGTH_STEP};
use super::{Layer, Session};
use crate::error::Result;
use glam::DVec2;

/// Rotation of the selected obstacle per key press (rad, about 5 degrees).
pub const KEY_ROTATE_RAD: f64 = 0.087;
/// Rotation of an obstacle per wheel notch (rad).
pub const WHEEL_ROTATE_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// The time scales (simulation steps per frame) that speed up and down step through.
pub const SPEEDS: [u32; 4] = [1, 2, 5, 10];
/// Most simulation steps per frame.
pub const MAX_STEPS_PER_FRAME: u32 = 50;

/// Modifier keys held with a key or a click.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Modifiers {
    /// Shift.
    pub shift: bool,
    /// Control.
    pub ctrl: bool,
    /// Alt (option).
    pub alt: bool,
    /// Meta (command, Windows key).
    pub meta: bool,
}

/// One user action on a [`Session`]. Points are in world coordinates (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Pause or resume.
    TogglePause,
    /// Pause (`true`) or resume (`false`).
    SetPaused(bool),
    /// Pause and advance by one simulation step.
    Step,
    /// Restart from the initial poses, keeping the obstacles and the target as edited.
    Reset,
    /// Rotate the selected obstacle a key step, counter-clockwise (`true`) or clockwise.
    RotateSelected {
        /// Counter-clockwise when true.
        counter_clockwise: bool,
    },
    /// Rotate the obstacle under `at` by `notches` wheel notches (sign: direction).
    RotateAt {
        /// Where the wheel turned.
        at: DVec2,
        /// Wheel notches; only the sign counts.
        notches: f64,
    },
    /// Delete the selected obstacle.
    DeleteSelected,
    /// Delete the obstacle under `at`.
    DeleteAt(DVec2),
    /// Add a box centred at the point, unless an obstacle is there.
    AddBox(DVec2),
    /// Add a circle centred at the point, unless an obstacle is there.
    AddCircle(DVec2),
    /// Flip a layer.
    ToggleLayer(Layer),
    /// Switch a layer on or off.
    SetLayer(Layer, bool),
    /// The next faster time scale of [`SPEEDS`].
    SpeedUp,
    /// The next slower time scale of [`SPEEDS`].
    SpeedDown,
    /// Set the simulation steps per frame (at most [`MAX_STEPS_PER_FRAME`]).
    SetSpeed(u32),
    /// Press at a point: starts dragging what is there.
    PointerDown(DVec2),
    /// The pointer moved: drags what was picked.
    PointerMove(DVec2),
    /// Release: ends the drag.
    PointerUp,
    /// Press with Shift at `at` at wall time `t_ms`: drags what is there; an obstacle let go
    /// while moving keeps moving (see [`super::motion`]).
    FlingDown {
        /// Where the press was.
        at: DVec2,
        /// Wall time (ms).
        t_ms: f64,
    },
    /// The pointer moved to `at` at wall time `t_ms`: drags what was picked (a fling measures
    /// the pointer's speed from these).
    PointerMoveAt {
        /// Where the pointer is.
        at: DVec2,
        /// Wall time (ms).
        t_ms: f64,
    },
    /// Release at wall time `t_ms`: ends the drag; a fling sets its obstacle's motion.
    PointerUpAt {
        /// Wall time (ms).
        t_ms: f64,
    },
    /// Move the selected obstacle at constant velocity, spinning; both zero stops it.
    SetSelectedMotion {
        /// Velocity (m/s).
        velocity: DVec2,
        /// Spin (rad/s, counter-clockwise positive).
        angular_velocity: f64,
    },
    /// Stop the selected obstacle (remove its motion).
    StopSelected,
    /// Rebuild the robots as a wedge of this many (see [`Session::set_formation_size`]).
    SetFormationSize(usize),
    /// Select the next thing in the arena (Tab order, see [`Session::focus_step`]).
    FocusNext,
    /// Select the previous thing in the arena.
    FocusPrevious,
    /// Move the selection by this much (m).
    MoveFocus(DVec2),
    /// Add a box (or a circle) at a free spot and select it.
    AddSomewhere {
        /// A circle rather than a box.
        circle: bool,
    },
    /// Add a free vortex or source (only where a scene allows them) and select it.
    AddElement(ElementKind),
    /// Fling the selected obstacle (see [`Session::fling_focus`]).
    FlingSelected,
    /// Stop or start the particles' motion.
    ToggleParticleMotion,
    /// Zoom the view in (or out) a step; the front-end's (the session holds no view).
    ZoomView {
        /// In rather than out.
        zoom_in: bool,
    },
    /// Probe the velocity at the selection (or the middle of the view); the front-end's.
    Probe,
    /// Show the keys.
    Help,
    /// Close the viewer (the page clears the selection instead).
    Quit,
}

/// What applying an action did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Nothing applied (no obstacle there, nothing selected, nothing dragged).
    Ignored,
    /// Applied; the scene (obstacles, target, robots) is as it was.
    Done,
    /// Applied and the scene changed (worth saving, e.g. in the page's address).
    Edited,
    /// The viewer should show its help.
    Help,
    /// The viewer should close.
    Quit,
}

impl Action {
    /// The action of key `key` (named as the web's `KeyboardEvent.key`: `" "`, `"r"`,
    /// `"Delete"`, `"Escape"`, ...) pressed with `modifiers`. Keys with control, alt or meta are
    /// left to the browser or the window system.
    ///
    /// Space pauses, `s` steps, `r` resets, Tab and Shift+Tab select the next and previous
    /// thing in the arena, the arrows move it (Shift: bigger steps), `q`/`e` turn it, Delete or
    /// Backspace removes it, `b`/`c` add a box or a circle, `f` flings the selected obstacle and
    /// `x` stops it, `v`/`o` add a vortex or a source (where a lesson allows them), `p` stops or
    /// starts the particles, `+`/`-` change the time scale, `?` shows the keys, Escape closes
    /// the window (the page: clears the selection).
    pub fn from_key(key: &str, modifiers: Modifiers) -> Option<Action> {
        if modifiers.ctrl || modifiers.alt || modifiers.meta {
            return None;
        }
        let step = if modifiers.shift {
            KEY_BIG_STEP_M
        } else {
            KEY_STEP_M
        };
        Some(match key {
            "Tab" if modifiers.shift => Action::FocusPrevious,
            "Tab" => Action::FocusNext,
            "ArrowLeft" => Action::MoveFocus(DVec2::new(-step, 0.0)),
            "ArrowRight" => Action::MoveFocus(DVec2::new(step, 0.0)),
            "ArrowUp" => Action::MoveFocus(DVec2::new(0.0, step)),
            "ArrowDown" => Action::MoveFocus(DVec2::new(0.0, -step)),
            "b" | "B" => Action::AddSomewhere { circle: false },
            "c" | "C" => Action::AddSomewhere { circle: true },
            "v" | "V" => Action::AddElement(ElementKind::Vortex),
            "o" | "O" => Action::AddElement(ElementKind::Source),
            "f" | "F" => Action::FlingSelected,
            "x" | "X" => Action::StopSelected,
            "p" | "P" => Action::ToggleParticleMotion,
            "]" => Action::ZoomView { zoom_in: true },
            "[" => Action::ZoomView { zoom_in: false },
            "w" | "W" => Action::Probe,
            "?" => Action::Help,
            " " => Action::TogglePause,
            "s" | "S" => Action::Step,
            "r" | "R" => Action::Reset,
            "q" | "Q" => Action::RotateSelected {
                counter_clockwise: true,
            },
            "e" | "E" => Action::RotateSelected {
                counter_clockwise: false,
            },
            "Delete" | "Backspace" => Action::DeleteSelected,
            "+" | "=" => Action::SpeedUp,
            "-" | "_" => Action::SpeedDown,
            "Escape" => Action::Quit,
            _ => return None,
        })
    }

    /// Every key [`Action::from_key`] knows, for help texts (the window's and the page's).
    pub const KEYS: [(&'static str, &'static str); 17] = [
        (
            "Tab",
            "select the next obstacle, element, the target or a robot (Shift+Tab: the previous)",
        ),
        (
            "ArrowLeft / ArrowRight / ArrowUp / ArrowDown",
            "move the selection 5 cm (with Shift: 25 cm); a robot only while paused",
        ),
        (
            "q / e",
            "turn the selected obstacle (a vortex or source: stronger or weaker)",
        ),
        (
            "Delete / Backspace",
            "remove the selected obstacle or element",
        ),
        ("b", "add a box at a free spot"),
        ("c", "add a circle at a free spot"),
        (
            "f",
            "fling the selected obstacle along its last move (or across the leader's way)",
        ),
        ("x", "stop the selected obstacle"),
        ("v", "add a vortex (in the first lesson)"),
        ("o", "add a source (in the first lesson)"),
        ("space", "pause or run"),
        ("s", "one step"),
        ("r", "restart the run"),
        ("+ / -", "time scale"),
        ("p", "stop or start the particles"),
        ("?", "show the keys"),
        ("Esc", "clear the selection (the window: close it)"),
    ];

    /// The keys and the pointer, one per line, for the window's help text.
    pub fn keys_help() -> String {
        let mut out = String::from(
            "Open the scenario in a window.\n\nPointer: drag an obstacle, the target or \
             (paused) a robot; Shift-drag and let go flings an obstacle; drag empty space (or \
             with the middle button) to pan; the wheel zooms, Alt + wheel turns an obstacle; \
             0 fits the arena; double-click adds a box (Shift: a circle); right-click \
             deletes.\n\nKeys:",
        );
        for (key, what) in Self::KEYS {
            out += &format!("\n  {key:<10} {what}");
        }
        out += "\n  0          fit the arena";
        out
    }
}

impl Session {
    /// Apply `action`. A refused edit (say, a box on a robot, or a reset the scenario rules
    /// refuse) leaves the session unchanged and returns the reason.
    pub fn apply(&mut self, action: Action) -> Result<Outcome> {
        use Outcome::{Done, Edited, Ignored};
        Ok(match action {
            Action::TogglePause => {
                self.paused = !self.paused;
                Done
            }
            Action::SetPaused(p) => {
                self.paused = p;
                Done
            }
            Action::Step => {
                self.paused = true;
                self.single_step()?;
                Done
            }
            Action::Reset => {
                self.reset()?;
                Done
            }
            Action::RotateSelected { counter_clockwise } => {
                if self.turn_focus(counter_clockwise)? {
                    Edited
                } else {
                    Ignored
                }
            }
            Action::RotateAt { at, notches } => match (self.pick_element(at), self.pick(at)) {
                _ if notches == 0.0 => Ignored,
                (Some(k), _) => {
                    let s = self.free_elements()[k].strength;
                    let next = s - notches.signum() * KEY_STRENGTH_STEP;
                    self.set_free_strength(k, (next * 1e6).round() / 1e6)?;
                    Edited
                }
                (None, Some(k)) => {
                    self.rotate_obstacle(k, WHEEL_ROTATE_RAD * notches.signum())?;
                    Edited
                }
                (None, None) => Ignored,
            },
            Action::DeleteSelected => {
                if self.delete_focus()? {
                    Edited
                } else {
                    Ignored
                }
            }
            Action::DeleteAt(at) => match (self.pick_element(at), self.pick(at)) {
                (Some(k), _) => {
                    self.remove_free_element(k)?;
                    Edited
                }
                (None, Some(k)) => {
                    self.delete_obstacle(k)?;
                    Edited
                }
                (None, None) => Ignored,
            },
            Action::AddBox(at) | Action::AddCircle(at) => {
                if self.pick(at).is_some() || self.pick_element(at).is_some() {
                    Ignored
                } else {
                    self.add_obstacle_at(at, matches!(action, Action::AddCircle(_)))?;
                    Edited
                }
            }
            Action::ToggleLayer(layer) => {
                self.layers.toggle(layer);
                Done
            }
            Action::SetLayer(layer, on) => {
                self.layers.switch(layer, on);
                Done
            }
            Action::SpeedUp => {
                let now = self.steps_per_frame;
                self.steps_per_frame = SPEEDS.into_iter().find(|&s| s > now).unwrap_or(now);
                Done
            }
            Action::SpeedDown => {
                let now = self.steps_per_frame;
                self.steps_per_frame = SPEEDS.into_iter().rev().find(|&s| s < now).unwrap_or(now);
                Done
            }
            Action::SetSpeed(steps) => {
                self.steps_per_frame = steps.min(MAX_STEPS_PER_FRAME);
                Done
            }
            Action::PointerDown(at) => {
                if self.begin_drag(at) {
                    Done
                } else {
                    Ignored
                }
            }
            Action::PointerMove(at) => {
                if self.dragging() {
                    self.drag_to(at)?;
                    Edited
                } else {
                    Ignored
                }
            }
            Action::PointerUp => {
                let was = self.dragging();
                self.end_drag();
                if was { Done } else { Ignored }
            }
            Action::FlingDown { at, t_ms } => {
                if self.begin_fling(at, t_ms) {
                    Done
                } else {
                    Ignored
                }
            }
            Action::PointerMoveAt { at, t_ms } => {
                if self.dragging() {
                    self.drag_to_at(at, t_ms)?;
                    Edited
                } else {
                    Ignored
                }
            }
            Action::PointerUpAt { t_ms } => {
                let was = self.dragging();
                match self.end_drag_at(t_ms)? {
                    true => Edited,
                    false if was => Done,
                    false => Ignored,
                }
            }
            Action::SetSelectedMotion {
                velocity,
                angular_velocity,
            } => match self.selected {
                Some(k) => {
                    self.set_velocity(k, velocity, angular_velocity)?;
                    Edited
                }
                None => Ignored,
            },
            Action::StopSelected => match self.selected {
                Some(k) => {
                    self.set_motion(k, None)?;
                    Edited
                }
                None => Ignored,
            },
            Action::SetFormationSize(n) => {
                self.set_formation_size(n)?;
                Edited
            }
            Action::FocusNext | Action::FocusPrevious => {
                self.focus_step(action == Action::FocusNext);
                Done
            }
            Action::MoveFocus(delta) => {
                if self.move_focus(delta)? {
                    Edited
                } else {
                    Ignored
                }
            }
            Action::AddSomewhere { circle } => {
                self.add_obstacle_somewhere(circle)?;
                Edited
            }
            Action::AddElement(kind) => {
                if self.allow_free_elements {
                    self.add_free_element_somewhere(kind)?;
                    Edited
                } else {
                    Ignored
                }
            }
            Action::FlingSelected => {
                if self.fling_focus()? {
                    Edited
                } else {
                    Ignored
                }
            }
            Action::ToggleParticleMotion => {
                self.particles_paused = !self.particles_paused;
                Done
            }
            // The view is the front-end's: it acts on these itself.
            Action::ZoomView { .. } | Action::Probe => Done,
            Action::Help => Outcome::Help,
            Action::Quit => Outcome::Quit,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    fn session() -> Session {
        Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap()
    }

    #[test]
    fn the_key_map() {
        let none = Modifiers::default();
        assert_eq!(Action::from_key(" ", none), Some(Action::TogglePause));
        assert_eq!(Action::from_key("s", none), Some(Action::Step));
        assert_eq!(Action::from_key("r", none), Some(Action::Reset));
        assert_eq!(
            Action::from_key("q", none),
            Some(Action::RotateSelected {
                counter_clockwise: true
            })
        );
        assert_eq!(
            Action::from_key("e", none),
            Some(Action::RotateSelected {
                counter_clockwise: false
            })
        );
        assert_eq!(
            Action::from_key("Delete", none),
            Some(Action::DeleteSelected)
        );
        assert_eq!(
            Action::from_key("Backspace", none),
            Some(Action::DeleteSelected)
        );
        assert_eq!(Action::from_key("+", none), Some(Action::SpeedUp));
        assert_eq!(Action::from_key("-", none), Some(Action::SpeedDown));
        assert_eq!(Action::from_key("Escape", none), Some(Action::Quit));
        assert_eq!(Action::from_key("z", none), None);
        // Shortcuts with control or meta stay with the browser (ctrl+r reloads).
        let ctrl = Modifiers { ctrl: true, ..none };
        assert_eq!(Action::from_key("r", ctrl), None);
        let shift = Modifiers {
            shift: true,
            ..none
        };
        assert_eq!(Action::from_key("R", shift), Some(Action::Reset));
        // The help list names keys the map knows.
        for (keys, _) in Action::KEYS {
            let first = keys.split(" / ").next().unwrap();
            let key = match first {
                "space" => " ",
                "Esc" => "Escape",
                k => k,
            };
            assert!(Action::from_key(key, none).is_some(), "{keys}");
        }
    }

    #[test]
    fn the_arena_keys() {
        let none = Modifiers::default();
        let shift = Modifiers {
            shift: true,
            ..none
        };
        assert_eq!(Action::from_key("Tab", none), Some(Action::FocusNext));
        assert_eq!(Action::from_key("Tab", shift), Some(Action::FocusPrevious));
        assert_eq!(
            Action::from_key("ArrowLeft", none),
            Some(Action::MoveFocus(DVec2::new(-KEY_STEP_M, 0.0)))
        );
        assert_eq!(
            Action::from_key("ArrowUp", shift),
            Some(Action::MoveFocus(DVec2::new(0.0, KEY_BIG_STEP_M)))
        );
        assert_eq!(
            Action::from_key("ArrowDown", none),
            Some(Action::MoveFocus(DVec2::new(0.0, -KEY_STEP_M)))
        );
        assert_eq!(
            Action::from_key("b", none),
            Some(Action::AddSomewhere { circle: false })
        );
        assert_eq!(
            Action::from_key("C", shift),
            Some(Action::AddSomewhere { circle: true })
        );
        assert_eq!(Action::from_key("f", none), Some(Action::FlingSelected));
        assert_eq!(Action::from_key("x", none), Some(Action::StopSelected));
        assert_eq!(
            Action::from_key("p", none),
            Some(Action::ToggleParticleMotion)
        );
        assert_eq!(Action::from_key("?", shift), Some(Action::Help));
        assert_eq!(
            Action::from_key("]", none),
            Some(Action::ZoomView { zoom_in: true })
        );
        assert_eq!(Action::from_key("w", none), Some(Action::Probe));
        assert_eq!(
            Action::from_key("v", none),
            Some(Action::AddElement(ElementKind::Vortex))
        );
        let ctrl = Modifiers { ctrl: true, ..none };
        assert_eq!(
            Action::from_key("Tab", ctrl),
            None,
            "ctrl+tab is the browser's"
        );
        // Every key of the help moves something: each applies on a session.
        let mut s = session();
        assert_eq!(
            s.apply(Action::MoveFocus(DVec2::X)).unwrap(),
            Outcome::Ignored,
            "nothing selected: the front-end pans instead"
        );
        assert_eq!(s.apply(Action::FocusNext).unwrap(), Outcome::Done);
        assert_eq!(s.focus(), Some(super::super::Focus::Obstacle(0)));
        assert_eq!(
            s.apply(Action::MoveFocus(DVec2::new(0.05, 0.0))).unwrap(),
            Outcome::Edited
        );
        assert_eq!(s.apply(Action::FlingSelected).unwrap(), Outcome::Edited);
        assert!(s.sim.scenario().obstacles[0].motion.is_some());
        assert_eq!(s.apply(Action::StopSelected).unwrap(), Outcome::Edited);
        assert!(s.sim.scenario().obstacles[0].motion.is_none());
        assert_eq!(
            s.apply(Action::AddElement(ElementKind::Vortex)).unwrap(),
            Outcome::Ignored,
            "free elements only where a lesson allows them"
        );
        s.allow_free_elements = true;
        assert_eq!(
            s.apply(Action::AddElement(ElementKind::Source)).unwrap(),
            Outcome::Edited
        );
        assert_eq!(s.focus(), Some(super::super::Focus::Element(0)));
        assert_eq!(s.apply(Action::DeleteSelected).unwrap(), Outcome::Edited);
        assert!(s.free_elements().is_empty());
        assert_eq!(
            s.apply(Action::AddSomewhere { circle: true }).unwrap(),
            Outcome::Edited
        );
        assert_eq!(s.sim.scenario().obstacles.len(), 3);
        assert_eq!(
            s.apply(Action::ToggleParticleMotion).unwrap(),
            Outcome::Done
        );
        assert!(s.particles_paused);
        assert_eq!(s.apply(Action::Help).unwrap(), Outcome::Help);
        assert!(Action::keys_help().contains("ArrowLeft"));
    }

    #[test]
    fn pause_step_speed_and_layers() {
        let mut s = session();
        assert_eq!(s.apply(Action::TogglePause).unwrap(), Outcome::Done);
        assert!(s.paused);
        let t = s.sim.time_s();
        s.apply(Action::SetPaused(false)).unwrap();
        s.apply(Action::Step).unwrap();
        assert!(s.paused && s.sim.time_s() > t);
        assert_eq!(s.steps_per_frame, 2);
        s.apply(Action::SpeedUp).unwrap();
        assert_eq!(s.steps_per_frame, 5);
        for _ in 0..5 {
            s.apply(Action::SpeedUp).unwrap();
        }
        assert_eq!(s.steps_per_frame, 10);
        s.apply(Action::SetSpeed(1000)).unwrap();
        assert_eq!(s.steps_per_frame, MAX_STEPS_PER_FRAME);
        s.apply(Action::SpeedDown).unwrap();
        assert_eq!(s.steps_per_frame, 10);
        s.apply(Action::ToggleLayer(Layer::Laser)).unwrap();
        assert!(!s.layers.contains(Layer::Laser));
        s.apply(Action::SetLayer(Layer::Laser, true)).unwrap();
        assert!(s.layers.contains(Layer::Laser));
        assert_eq!(s.apply(Action::Quit).unwrap(), Outcome::Quit);
    }

    #[test]
    fn edits_by_pointer_and_keys() {
        let mut s = session();
        let free = DVec2::new(0.4, 2.8);
        assert_eq!(s.apply(Action::DeleteSelected).unwrap(), Outcome::Ignored);
        assert_eq!(s.apply(Action::AddBox(free)).unwrap(), Outcome::Edited);
        assert_eq!(s.sim.scenario().obstacles.len(), 3);
        // A second box on the first is not added.
        assert_eq!(s.apply(Action::AddCircle(free)).unwrap(), Outcome::Ignored);
        let before = s.current_scenario().obstacles;
        s.apply(Action::RotateSelected {
            counter_clockwise: true,
        })
        .unwrap();
        assert_ne!(s.current_scenario().obstacles, before);
        assert_eq!(
            s.apply(Action::RotateAt {
                at: free,
                notches: -1.0
            })
            .unwrap(),
            Outcome::Edited
        );
        assert_eq!(s.apply(Action::DeleteSelected).unwrap(), Outcome::Edited);
        assert_eq!(s.sim.scenario().obstacles.len(), 2);
        // Drag obstacle 1 by the pointer.
        let c = s.obstacle_center(1).unwrap();
        assert_eq!(s.apply(Action::PointerDown(c)).unwrap(), Outcome::Done);
        let to = c + DVec2::new(-0.2, 0.1);
        assert_eq!(s.apply(Action::PointerMove(to)).unwrap(), Outcome::Edited);
        assert_eq!(s.apply(Action::PointerUp).unwrap(), Outcome::Done);
        assert!(s.obstacle_center(1).unwrap().distance(to) < 1e-9);
        assert_eq!(s.apply(Action::PointerMove(c)).unwrap(), Outcome::Ignored);
        assert_eq!(s.apply(Action::DeleteAt(to)).unwrap(), Outcome::Edited);
        assert_eq!(s.sim.scenario().obstacles.len(), 1);
        assert_eq!(s.apply(Action::DeleteAt(free)).unwrap(), Outcome::Ignored);
    }

    #[test]
    fn a_refused_action_reports_and_keeps_the_session() {
        let mut s = session();
        let leader = s.sim.robots()[0].position;
        let before = s.current_scenario();
        assert!(s.apply(Action::AddBox(leader)).is_err());
        assert_eq!(s.current_scenario(), before);
        // The session goes on after the refusal.
        s.tick(0.0).unwrap();
        assert_eq!(s.apply(Action::Reset).unwrap(), Outcome::Done);
    }
}
