//! An interactive session: the simulation plus what a viewer adds (pause, reset, dragging,
//! the cached predicted path). Shared by the browser demo and the native window, so both behave
//! the same; it owns no GPU or window state.

use crate::error::{Error, Result};
use crate::render::scene::{self, Frame, Layers};
use crate::sim::scenario::Scenario;
use crate::sim::{Clock, PlannerKind, Simulation, Status};
use glam::DVec2;

/// How far outside an obstacle a press still picks it (m).
pub const PICK_SLACK_M: f64 = 0.03;
/// Pause after the goal is reached before the run restarts (ms).
pub const RESTART_AFTER_MS: f64 = 2500.0;

struct Drag {
    obstacle: usize,
    last_world: DVec2,
}

/// A simulation being watched and edited.
pub struct Session {
    /// The simulation.
    pub sim: Simulation,
    initial: Scenario,
    clock: Option<Clock>,
    /// Layers to draw.
    pub layers: Layers,
    /// Paused by the user.
    pub paused: bool,
    /// Simulation steps per displayed frame.
    pub steps_per_frame: u32,
    drag: Option<Drag>,
    flow_version: usize,
    predicted: Vec<DVec2>,
    finished_at: Option<f64>,
}

impl Session {
    /// A session on `scenario`; `clock` (ms) times re-plans.
    pub fn new(scenario: Scenario, clock: Option<Clock>) -> Result<Self> {
        let sim = Self::simulation(scenario.clone(), clock)?;
        Ok(Session {
            sim,
            initial: scenario,
            clock,
            layers: Layers::default(),
            paused: false,
            steps_per_frame: 2,
            drag: None,
            flow_version: usize::MAX,
            predicted: Vec::new(),
            finished_at: None,
        })
    }

    fn simulation(scenario: Scenario, clock: Option<Clock>) -> Result<Simulation> {
        let mut sim = Simulation::new(scenario, PlannerKind::Flow)?;
        sim.record = true;
        Ok(match clock {
            Some(c) => sim.with_clock(c),
            None => sim,
        })
    }

    /// Replace the scenario (a preset, an import, an edited parameter) and restart. On error the
    /// current session is kept unchanged.
    pub fn load(&mut self, scenario: Scenario) -> Result<()> {
        let sim = Self::simulation(scenario.clone(), self.clock)?;
        self.sim = sim;
        self.sim.record = true;
        self.initial = scenario;
        self.flow_version = usize::MAX;
        self.finished_at = None;
        self.drag = None;
        Ok(())
    }

    /// The scenario as it is now: the initial poses with the obstacles as edited.
    pub fn current_scenario(&self) -> Scenario {
        let mut sc = self.initial.clone();
        sc.obstacles = self.sim.scenario().obstacles.clone();
        sc
    }

    /// Set one scenario value by its JSON path (`formation.distances[2][2]`, `control.k_leader`)
    /// to `value` (JSON text) and restart; the scenario rules check the result, and on error
    /// nothing changes.
    pub fn set_param(&mut self, path: &str, value: &str) -> Result<()> {
        let mut json = serde_json::to_value(self.current_scenario())
            .map_err(|e| Error::InvalidArgument(format!("scenario to JSON: {e}")))?;
        let new: serde_json::Value = serde_json::from_str(value)
            .map_err(|e| Error::scenario(path, format!("not a JSON value: {e}")))?;
        let slot = json_path_mut(&mut json, path)
            .ok_or_else(|| Error::scenario(path, "no such setting"))?;
        *slot = new;
        let sc = Scenario::from_json(&json.to_string())?;
        self.load(sc)
    }

    /// Restart from the initial poses, keeping the current obstacles.
    pub fn reset(&mut self) -> Result<()> {
        let mut sc = self.initial.clone();
        sc.obstacles = self.sim.scenario().obstacles.clone();
        self.sim = Self::simulation(sc, self.clock)?;
        self.flow_version = usize::MAX;
        self.finished_at = None;
        Ok(())
    }

    /// Advance by one displayed frame at wall time `now_ms` (restarts a finished run after a
    /// pause). Returns whether the flow changed since the last call (the field must be redrawn).
    pub fn tick(&mut self, now_ms: f64) -> Result<bool> {
        if !self.paused {
            if self.sim.status() == Status::Running {
                for _ in 0..self.steps_per_frame {
                    self.sim.step()?;
                }
            } else if now_ms - *self.finished_at.get_or_insert(now_ms) > RESTART_AFTER_MS {
                self.reset()?;
            }
        }
        Ok(self.refresh())
    }

    /// One step while paused.
    pub fn single_step(&mut self) -> Result<()> {
        self.sim.step()?;
        self.refresh();
        Ok(())
    }

    fn refresh(&mut self) -> bool {
        let solves = self.sim.planner().solves;
        let changed = solves != self.flow_version;
        if changed {
            self.flow_version = solves;
            self.predicted = scene::predicted_path(&self.sim);
        }
        changed
    }

    /// The frame to draw now.
    pub fn frame(&self) -> Frame {
        Frame::from_simulation(&self.sim, self.predicted.clone())
    }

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

    /// Start dragging the obstacle under `p`; returns whether one was picked.
    pub fn begin_drag(&mut self, p: DVec2) -> bool {
        self.drag = self.pick(p).map(|obstacle| Drag {
            obstacle,
            last_world: p,
        });
        self.drag.is_some()
    }

    /// Whether a drag is in progress.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// Move the dragged obstacle with the pointer to `p`; the world edit re-plans at once. An
    /// edit the scenario rules refuse (a robot or the target would end up inside) leaves the
    /// world as it was and returns the reason.
    pub fn drag_to(&mut self, p: DVec2) -> Result<()> {
        let Some(drag) = &mut self.drag else {
            return Ok(());
        };
        let delta = p - drag.last_world;
        if delta.length() < 1e-6 {
            return Ok(());
        }
        let k = drag.obstacle;
        let mut moved = self
            .sim
            .scenario()
            .obstacles
            .get(k)
            .cloned()
            .ok_or_else(|| Error::InvalidArgument(format!("no obstacle {k}")))?;
        moved.translate(delta);
        self.sim.set_obstacle(k, moved)?;
        drag.last_world = p;
        self.refresh();
        Ok(())
    }

    /// End the drag.
    pub fn end_drag(&mut self) {
        self.drag = None;
    }

    /// The world-space centre of obstacle `k`.
    pub fn obstacle_center(&self, k: usize) -> Option<DVec2> {
        let o = self.sim.scenario().obstacles.get(k)?;
        Some(match o.shape() {
            crate::panel::Shape::Circle { center, .. } => center,
            crate::panel::Shape::Polygon(p) => crate::geometry::centroid(&p),
        })
    }

    /// Status text for read-outs.
    pub fn status_text(&self) -> &'static str {
        match self.sim.status() {
            Status::Running if self.paused => "paused",
            Status::Running => "running",
            Status::Reached => "reached the target",
            Status::Stalled => "stalled",
            Status::Timeout => "out of time",
        }
    }
}

/// The value at a path like `a.b[2][0]` inside `v`.
fn json_path_mut<'a>(
    v: &'a mut serde_json::Value,
    path: &str,
) -> Option<&'a mut serde_json::Value> {
    let mut cur = v;
    for part in path.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            cur = cur.as_object_mut()?.get_mut(name)?;
        }
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            let i: usize = idx.strip_suffix(']')?.parse().ok()?;
            cur = cur.as_array_mut()?.get_mut(i)?;
        }
    }
    Some(cur)
}

/// Trajectories of the run so far as CSV (`time_s, x0, y0, theta0, ...`).
pub fn trajectories_csv(sim: &Simulation) -> String {
    use std::fmt::Write as _;
    let mut out = String::from("time_s");
    for i in 0..sim.robots().len() {
        let _ = write!(out, ",x{i},y{i},theta{i},v{i},w{i}");
    }
    out.push('\n');
    for rec in &sim.log {
        let _ = write!(out, "{:.3}", rec.time_s);
        for (p, c) in rec.poses.iter().zip(&rec.commands) {
            let _ = write!(
                out,
                ",{:.6},{:.6},{:.6},{:.6},{:.6}",
                p[0], p[1], p[2], c[0], c[1]
            );
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn dragging_an_obstacle_replans() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        s.tick(0.0).unwrap();
        let before = s.sim.events.len();
        let c = s.obstacle_center(1).unwrap();
        assert!(s.begin_drag(c));
        s.drag_to(c + DVec2::new(-0.2, 0.1)).unwrap();
        s.end_drag();
        assert!(s.sim.events.len() > before);
        assert!((s.obstacle_center(1).unwrap() - c - DVec2::new(-0.2, 0.1)).length() < 1e-12);
    }

    #[test]
    fn set_param_restarts_or_refuses() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        s.set_param("formation.distances[2][2]", "0.4").unwrap();
        assert_eq!(s.sim.scenario().formation.distances[2].2, 0.4);
        assert!(s.set_param("control.k_leader", "-1").is_err());
        assert!(s.set_param("control.no_such", "1").is_err());
        assert_eq!(s.sim.scenario().control.k_leader, 1.0);
    }

    #[test]
    fn refused_drag_keeps_the_world() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        let c = s.obstacle_center(0).unwrap();
        assert!(s.begin_drag(c));
        // Onto the leader: refused, obstacle stays.
        let leader = s.sim.robots()[0].position;
        assert!(s.drag_to(leader).is_err());
        assert!((s.obstacle_center(0).unwrap() - c).length() < 1e-12);
    }
}
