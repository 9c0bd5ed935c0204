//! Picking and dragging with the pointer: the obstacle, robot or target under a press, moved
//! with the pointer (each move an edit that re-plans at once).

use super::Session;
use crate::error::Result;
use glam::DVec2;

/// How far outside an obstacle a press still picks it (m).
pub const PICK_SLACK_M: f64 = 0.03;

/// What a pointer drag moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragTarget {
    /// True obstacle `k`.
    Obstacle(usize),
    /// The target.
    Target,
    /// Robot `k` (only while paused).
    Robot(usize),
    /// Free flow element `k` (see [`super::elements`]).
    Element(usize),
}

/// A drag in progress.
pub(super) struct Drag {
    /// What is being dragged.
    pub(super) what: DragTarget,
    /// The pointer's last world point (the next move is relative to it).
    pub(super) last_world: DVec2,
    /// A fling's recent pointer samples (wall ms, world point); `None` for a plain drag.
    pub(super) samples: Option<Vec<(f64, DVec2)>>,
}

impl Session {
    /// The obstacle under world point `p`, if any (the closest within [`PICK_SLACK_M`]).
    pub fn pick(&self, p: DVec2) -> Option<usize> {
        self.sim
            .scenario()
            .obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| (k, o.shape().signed_distance(p)))
            .filter(|(_, d)| *d < PICK_SLACK_M)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    /// What a press at `p` would drag: a free element, the target, a robot (while paused), or
    /// an obstacle.
    pub fn pick_drag(&self, p: DVec2) -> Option<DragTarget> {
        if let Some(k) = self.pick_element(p) {
            return Some(DragTarget::Element(k));
        }
        let sc = self.sim.scenario();
        if sc.target.0.distance(p) < 1.5 * sc.robot_radius.max(0.04) {
            return Some(DragTarget::Target);
        }
        if self.paused
            && let Some(k) = self
                .sim
                .robots()
                .iter()
                .position(|r| r.position.distance(p) < sc.robot_radius)
        {
            return Some(DragTarget::Robot(k));
        }
        self.pick(p).map(DragTarget::Obstacle)
    }

    /// Start a drag at `p`; returns whether something was picked. An obstacle's drag is
    /// announced to the planner, which factorises the other bodies' block now, so the steps
    /// that follow re-plan at the cost of the dragged obstacle alone.
    pub fn begin_drag(&mut self, p: DVec2) -> bool {
        let what = self.pick_drag(p);
        if let Some(w) = what {
            self.set_focus(Some(match w {
                DragTarget::Obstacle(k) => super::Focus::Obstacle(k),
                DragTarget::Element(k) => super::Focus::Element(k),
                DragTarget::Target => super::Focus::Target,
                DragTarget::Robot(k) => super::Focus::Robot(k),
            }));
            if let DragTarget::Obstacle(k) = w {
                self.sim.prepare_obstacle_drag(k);
            }
        }
        self.drag = what.map(|what| Drag {
            what,
            last_world: p,
            samples: None,
        });
        self.drag.is_some()
    }

    /// Whether a drag is in progress.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// Move what is being dragged with the pointer to `p`; the world edit re-plans at once. An
    /// edit the scenario rules refuse (a robot or the target would end up inside an obstacle)
    /// leaves the world as it was and returns the reason.
    pub fn drag_to(&mut self, p: DVec2) -> Result<()> {
        let Some(drag) = &self.drag else {
            return Ok(());
        };
        let delta = p - drag.last_world;
        if delta.length() < 1e-6 {
            return Ok(());
        }
        match drag.what {
            DragTarget::Obstacle(k) => {
                let mut moved = self.obstacle(k)?;
                moved.translate(delta);
                self.sim.set_obstacle(k, moved)?;
            }
            DragTarget::Target => self.sim.set_target(self.sim.scenario().target.0 + delta)?,
            DragTarget::Robot(k) => {
                let pos = self.sim.robots()[k].position + delta;
                self.sim.set_robot_position(k, pos)?;
            }
            DragTarget::Element(k) => {
                let at = self.free_elements().get(k).map(|e| e.at()).unwrap_or(p);
                self.move_free_element(k, at + delta)?;
            }
        }
        if let Some(d) = &mut self.drag {
            d.last_world = p;
        }
        self.refresh();
        Ok(())
    }

    /// End the drag.
    pub fn end_drag(&mut self) {
        if matches!(
            self.drag.as_ref().map(|d| d.what),
            Some(DragTarget::Obstacle(_))
        ) {
            self.sim.end_obstacle_drag();
        }
        self.drag = None;
    }
}
