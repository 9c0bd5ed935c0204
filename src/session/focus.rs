//! The keyboard's selection in the arena: Tab (or Shift+Tab) cycles the things a pointer can
//! drag (obstacles, free elements, the target, the robots) and past the last one selects
//! nothing, so that focus can leave the canvas; the arrow keys move the selection, Shift for
//! bigger steps. A key can also add a box or a circle at a free spot, or fling the selected
//! obstacle along the way it was last moved.

use super::Session;
use super::elements::ElementKind;
use super::motion::FLING_MAX_SPEED_MPS;
use crate::error::{Error, Result};
use glam::DVec2;

/// One arrow-key step (m).
pub const KEY_STEP_M: f64 = 0.05;
/// One arrow-key step with Shift (m).
pub const KEY_BIG_STEP_M: f64 = 0.25;
/// The speed a key fling gives an obstacle (m/s): well below a pointer fling's limit.
pub const KEY_FLING_MPS: f64 = 0.6 * FLING_MAX_SPEED_MPS;
/// A key turns a free vortex's circulation, or a source's flux, by this much (m^2/s).
pub const KEY_STRENGTH_STEP: f64 = 0.1;

/// Something in the arena the keyboard can select.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Focus {
    /// True obstacle `k`.
    Obstacle(usize),
    /// Free flow element `k` (see [`super::elements`]).
    Element(usize),
    /// The target (the sink).
    Target,
    /// Robot `k` (0 is the leader); it moves only while the run is paused.
    Robot(usize),
}

impl Session {
    /// Everything the keyboard can select now, in Tab order.
    pub fn focusables(&self) -> Vec<Focus> {
        let obstacles = self.sim.scenario().obstacles.len();
        (0..obstacles)
            .map(Focus::Obstacle)
            .chain((0..self.free_elements().len()).map(Focus::Element))
            .chain(std::iter::once(Focus::Target))
            .chain((0..self.sim.robots().len()).map(Focus::Robot))
            .collect()
    }

    /// What the keyboard has selected: the selected obstacle (however it was picked), else a
    /// free element, the target or a robot selected by key.
    pub fn focus(&self) -> Option<Focus> {
        match (self.selected, self.keyboard_focus) {
            (Some(k), _) => Some(Focus::Obstacle(k)),
            (None, Some(Focus::Obstacle(_))) => None,
            (None, f) => f,
        }
    }

    /// Select `focus` (`None`: nothing); an obstacle becomes the selected obstacle too.
    pub fn set_focus(&mut self, focus: Option<Focus>) {
        self.keyboard_focus = focus;
        self.selected = match focus {
            Some(Focus::Obstacle(k)) => Some(k),
            _ => None,
        };
        self.key_direction = None;
    }

    /// Select the next thing in Tab order (`forward`) or the previous one. From the last (or
    /// first) it selects nothing, so that focus can move on; from nothing, the first (or last).
    /// Returns the new selection.
    pub fn focus_step(&mut self, forward: bool) -> Option<Focus> {
        let all = self.focusables();
        let now = self.focus().and_then(|f| all.iter().position(|&g| g == f));
        let next = match (now, forward) {
            (None, true) => all.first().copied(),
            (None, false) => all.last().copied(),
            (Some(i), true) => all.get(i + 1).copied(),
            (Some(i), false) => i.checked_sub(1).and_then(|j| all.get(j).copied()),
        };
        self.set_focus(next);
        next
    }

    /// Where the selection is (m): an obstacle's centroid, an element, the target, a robot.
    pub fn focus_position(&self, focus: Focus) -> Option<DVec2> {
        match focus {
            Focus::Obstacle(k) => self.obstacle_center(k),
            Focus::Element(k) => self.free_elements().get(k).map(|e| e.at()),
            Focus::Target => Some(self.sim.scenario().target.0),
            Focus::Robot(k) => self.sim.robots().get(k).map(|r| r.position),
        }
    }

    /// An outline (m) round the selection, `gap_m` clear of it, for a focus ring.
    pub fn focus_outline(&self, gap_m: f64) -> Option<Vec<DVec2>> {
        let f = self.focus()?;
        let ring = |c: DVec2, r: f64| crate::geometry::circle_polygon(c, r + gap_m, 40, 0.0);
        let robot = self.sim.scenario().robot_radius;
        Some(match f {
            Focus::Obstacle(k) => match self.sim.scenario().obstacles.get(k)?.shape() {
                crate::geometry::Shape::Circle { center, radius } => ring(center, radius),
                crate::geometry::Shape::Polygon(p) => crate::geometry::inflate_or_hull(
                    &crate::geometry::to_ccw(p),
                    gap_m,
                    gap_m.max(0.005),
                ),
            },
            Focus::Element(_) => ring(self.focus_position(f)?, 0.06),
            Focus::Target => ring(self.focus_position(f)?, 1.2 * robot.max(0.02)),
            Focus::Robot(_) => ring(self.focus_position(f)?, robot),
        })
    }

    /// Move the selection by `delta` (m). A robot moves only while paused; an edit the
    /// scenario rules refuse (onto a robot, out of the arena) leaves the world as it was.
    /// Returns `false` when nothing is selected.
    pub fn move_focus(&mut self, delta: DVec2) -> Result<bool> {
        let Some(focus) = self.focus() else {
            return Ok(false);
        };
        match focus {
            Focus::Obstacle(k) => {
                let mut o = self.obstacle(k)?;
                o.translate(delta);
                self.sim.set_obstacle(k, o)?;
            }
            Focus::Element(k) => {
                let at = self
                    .focus_position(focus)
                    .ok_or_else(|| Error::InvalidArgument(format!("no element {k}")))?;
                self.move_free_element(k, at + delta)?;
            }
            Focus::Target => self.sim.set_target(self.sim.scenario().target.0 + delta)?,
            Focus::Robot(k) => {
                if !self.paused {
                    return Err(Error::InvalidArgument(
                        "pause first (space) to move a robot".into(),
                    ));
                }
                let p = self
                    .focus_position(focus)
                    .ok_or_else(|| Error::InvalidArgument(format!("no robot {k}")))?;
                self.sim.set_robot_position(k, p + delta)?;
            }
        }
        self.key_direction = delta.try_normalize();
        self.refresh();
        Ok(true)
    }

    /// Add a box (or a circle) at the first free spot near the middle of the way from the
    /// leader to the target; it becomes the selection. Returns its index.
    pub fn add_obstacle_somewhere(&mut self, circle: bool) -> Result<usize> {
        let sc = self.sim.scenario();
        let leader = self
            .sim
            .robots()
            .first()
            .map_or(sc.target.0, |r| r.position);
        let middle = 0.5 * (leader + sc.target.0);
        let mut last = None;
        // Rings of candidates round the middle, nearest first.
        for ring in 0..8 {
            let r = 0.3 * ring as f64;
            let count = if ring == 0 { 1 } else { 8 * ring };
            for j in 0..count {
                let a = std::f64::consts::TAU * j as f64 / count as f64;
                let p = middle + r * DVec2::from_angle(a);
                if self.pick(p).is_some() {
                    continue;
                }
                match self.add_obstacle_at(p, circle) {
                    Ok(()) => {
                        let k = self.sim.scenario().obstacles.len() - 1;
                        self.set_focus(Some(Focus::Obstacle(k)));
                        return Ok(k);
                    }
                    Err(e) => last = Some(e),
                }
            }
        }
        Err(last
            .unwrap_or_else(|| Error::InvalidArgument("no free spot for a new obstacle".into())))
    }

    /// Add a free element of `kind` near the middle of the arena (see
    /// [`Session::add_free_element`]): a vortex of circulation 0.5 m^2/s, a source of 0.5.
    pub fn add_free_element_somewhere(&mut self, kind: ElementKind) -> Result<usize> {
        let a = &self.sim.scenario().arena;
        let mut at = 0.5 * (a.min.0 + a.max.0);
        // Not on top of another element.
        while self.pick_element(at).is_some() {
            at += DVec2::new(0.15, 0.0);
        }
        self.add_free_element(kind, at, 0.5)
    }

    /// Fling the selected obstacle at [`KEY_FLING_MPS`] along the way the arrow keys last moved
    /// it or, when they have not, across the line from the leader to the target, toward it.
    /// Returns `false` when no obstacle is selected.
    pub fn fling_focus(&mut self) -> Result<bool> {
        let Some(Focus::Obstacle(k)) = self.focus() else {
            return Ok(false);
        };
        let dir = match self.key_direction {
            Some(d) => d,
            None => self.toward_the_path(k),
        };
        self.set_velocity(k, dir * KEY_FLING_MPS, 0.0)?;
        // `set_velocity` keeps the selection; the direction stays for the next fling.
        self.key_direction = Some(dir);
        Ok(true)
    }

    /// The unit direction from obstacle `k` across the leader-target line, toward it.
    fn toward_the_path(&self, k: usize) -> DVec2 {
        let sc = self.sim.scenario();
        let c = self.obstacle_center(k).unwrap_or(sc.target.0);
        let leader = self.sim.robots().first().map_or(c, |r| r.position);
        let along = (sc.target.0 - leader).try_normalize().unwrap_or(DVec2::Y);
        let off = (c - leader) - along * (c - leader).dot(along);
        (-off)
            .try_normalize()
            .unwrap_or(crate::geometry::perp(along))
    }

    /// Turn the selection a key step: an obstacle rotates; a free vortex's circulation (or a
    /// source's flux) grows counter-clockwise (or shrinks). Returns `false` when the selection
    /// cannot turn.
    pub fn turn_focus(&mut self, counter_clockwise: bool) -> Result<bool> {
        let sign = if counter_clockwise { 1.0 } else { -1.0 };
        match self.focus() {
            Some(Focus::Obstacle(k)) => {
                self.rotate_obstacle(k, sign * super::action::KEY_ROTATE_RAD)?;
                Ok(true)
            }
            Some(Focus::Element(k)) => {
                let s = self.free_elements().get(k).map_or(0.0, |e| e.strength);
                let next = (s + sign * KEY_STRENGTH_STEP) * 1e6;
                self.set_free_strength(k, next.round() / 1e6)?;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// Delete the selection (an obstacle or a free element). Returns `false` when the
    /// selection cannot be deleted.
    pub fn delete_focus(&mut self) -> Result<bool> {
        match self.focus() {
            Some(Focus::Obstacle(k)) => {
                self.delete_obstacle(k)?;
                Ok(true)
            }
            Some(Focus::Element(k)) => {
                self.remove_free_element(k)?;
                Ok(true)
            }
            _ => Ok(false),
        }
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
    fn tab_cycles_obstacles_target_robots_then_nothing() {
        let mut s = session();
        let mut seen = Vec::new();
        while let Some(f) = s.focus_step(true) {
            seen.push(f);
        }
        assert_eq!(
            seen,
            [
                Focus::Obstacle(0),
                Focus::Obstacle(1),
                Focus::Target,
                Focus::Robot(0),
                Focus::Robot(1),
                Focus::Robot(2)
            ]
        );
        assert_eq!(s.focus(), None);
        assert_eq!(
            s.focus_step(false),
            Some(Focus::Robot(2)),
            "back from nothing"
        );
        assert_eq!(s.focus_step(false), Some(Focus::Robot(1)));
        s.set_focus(Some(Focus::Obstacle(0)));
        assert_eq!(
            s.selected,
            Some(0),
            "an obstacle is the selected obstacle too"
        );
        assert_eq!(s.focus_step(false), None, "before the first: nothing");
        assert_eq!(s.selected, None);
    }

    #[test]
    fn arrows_move_the_selection_and_refusals_keep_the_world() {
        let mut s = session();
        assert!(!s.move_focus(DVec2::X).unwrap(), "nothing selected");
        s.set_focus(Some(Focus::Obstacle(1)));
        let c = s.obstacle_center(1).unwrap();
        assert!(s.move_focus(DVec2::new(0.05, 0.0)).unwrap());
        assert!((s.obstacle_center(1).unwrap() - c - DVec2::new(0.05, 0.0)).length() < 1e-12);
        s.set_focus(Some(Focus::Target));
        let t = s.sim.scenario().target.0;
        s.move_focus(DVec2::new(0.0, -KEY_BIG_STEP_M)).unwrap();
        assert!((s.sim.scenario().target.0 - t + DVec2::new(0.0, KEY_BIG_STEP_M)).length() < 1e-12);
        // A running robot does not move; a paused one does.
        s.set_focus(Some(Focus::Robot(0)));
        let r = s.sim.robots()[0].position;
        let e = s.move_focus(DVec2::X * 0.05).unwrap_err().to_string();
        assert!(e.contains("pause"), "{e}");
        s.paused = true;
        s.move_focus(DVec2::X * 0.05).unwrap();
        assert!((s.sim.robots()[0].position - r - DVec2::X * 0.05).length() < 1e-12);
        // Onto the leader: refused, the box stays.
        s.set_focus(Some(Focus::Obstacle(0)));
        let box0 = s.obstacle_center(0).unwrap();
        let onto = s.sim.robots()[0].position - box0;
        assert!(s.move_focus(onto).is_err());
        assert!((s.obstacle_center(0).unwrap() - box0).length() < 1e-12);
    }

    #[test]
    fn the_focus_ring_surrounds_the_selection() {
        let mut s = session();
        assert!(s.focus_outline(0.02).is_none());
        for f in [
            Focus::Obstacle(0),
            Focus::Obstacle(1),
            Focus::Target,
            Focus::Robot(1),
        ] {
            s.set_focus(Some(f));
            let ring = s.focus_outline(0.02).unwrap();
            let c = s.focus_position(f).unwrap();
            // Every point of the ring is outside what it marks.
            let inside = match f {
                Focus::Obstacle(k) => {
                    let shape = s.sim.scenario().obstacles[k].shape();
                    ring.iter().all(|&p| shape.signed_distance(p) > 0.015)
                }
                _ => ring.iter().all(|&p| p.distance(c) > 0.02),
            };
            assert!(inside, "{f:?}");
        }
    }

    #[test]
    fn keys_add_fling_turn_and_delete() {
        let mut s = session();
        let k = s.add_obstacle_somewhere(false).unwrap();
        assert_eq!(k, 2);
        assert_eq!(s.focus(), Some(Focus::Obstacle(2)));
        let k = s.add_obstacle_somewhere(true).unwrap();
        assert_eq!(k, 3, "a second one finds another free spot");
        // No arrow move yet: the fling goes across the leader's line toward it.
        assert!(s.fling_focus().unwrap());
        let v = s.sim.scenario().obstacles[3]
            .motion
            .as_ref()
            .unwrap()
            .velocity
            .unwrap()
            .0;
        assert!((v.length() - KEY_FLING_MPS).abs() < 1e-12, "{v}");
        let c = s.obstacle_center(3).unwrap();
        let leader = s.sim.robots()[0].position;
        let target = s.sim.scenario().target.0;
        let along = (target - leader).normalize();
        let off = (c - leader) - along * (c - leader).dot(along);
        assert!(
            v.dot(off) < 0.0 && v.dot(along).abs() < 1e-9,
            "{v} toward the line"
        );
        // After an arrow move, along that move.
        s.move_focus(DVec2::new(0.0, -0.05)).unwrap();
        s.fling_focus().unwrap();
        let v = s.sim.scenario().obstacles[3]
            .motion
            .as_ref()
            .unwrap()
            .velocity
            .unwrap()
            .0;
        assert!(
            (v - DVec2::new(0.0, -KEY_FLING_MPS)).length() < 1e-12,
            "{v}"
        );
        assert!(s.delete_focus().unwrap());
        assert_eq!(s.sim.scenario().obstacles.len(), 3);
        assert!(
            !s.delete_focus().unwrap(),
            "nothing selected after a delete"
        );
        s.set_focus(Some(Focus::Target));
        assert!(!s.fling_focus().unwrap());
        assert!(!s.turn_focus(true).unwrap());
        s.add_free_element(ElementKind::Vortex, DVec2::new(0.3, 3.0), 0.5)
            .unwrap();
        assert!(s.turn_focus(false).unwrap());
        assert!((s.free_elements()[0].strength - 0.4).abs() < 1e-12);
    }
}
