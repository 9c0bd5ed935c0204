//! An interactive session: the simulation plus what a viewer adds (pause, reset, dragging,
//! the cached predicted path). Shared by the browser demo and the native window, so both behave
//! the same; it owns no GPU or window state.

pub mod action;
pub mod describe;
mod drag;
pub mod elements;
pub mod focus;
pub mod ghost;
pub mod guard;
pub mod layers;
pub mod lesson;
pub mod motion;
pub mod readout;
pub mod slot;
pub mod superposition;
pub mod topology;

use crate::error::{Error, Result};
use crate::sim::scenario::Scenario;
use crate::sim::{Clock, Options, Simulation, Status};
pub use action::{Action, Modifiers, Outcome};
use drag::Drag;
pub use drag::{DragTarget, PICK_SLACK_M};
pub use focus::Focus;
use glam::DVec2;
pub use layers::{Layer, Layers};

/// Pause after the goal is reached before the run restarts (ms).
pub const RESTART_AFTER_MS: f64 = 2500.0;

/// Size of the box a double-click adds (m).
pub const NEW_BOX_HALF_M: f64 = 0.12;
/// Radius of the circle a shift-double-click adds (m).
pub const NEW_CIRCLE_M: f64 = 0.12;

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
    /// The obstacle last picked (for keyboard rotate and delete).
    pub selected: Option<usize>,
    /// What the keyboard selected other than an obstacle (see [`Session::focus`]).
    keyboard_focus: Option<Focus>,
    /// The direction the arrow keys last moved the selection (a key fling follows it).
    key_direction: Option<DVec2>,
    /// Free flow elements placed by hand (the first lesson's vortex and source).
    elements: elements::FreeElements,
    /// Bumped whenever the free elements change.
    elements_version: usize,
    /// The (planner solves, elements version) the last frame drew.
    drawn_key: (usize, usize),
    /// Whether keys may add free elements.
    pub allow_free_elements: bool,
    /// The particles stand still (the picture keeps them where they are).
    pub particles_paused: bool,
    flow_version: usize,
    predicted: Vec<DVec2>,
    finished_at: Option<f64>,
    /// The parts of the flow the field picture shows.
    pub field_parts: superposition::FieldParts,
    /// The flow's topology as last computed for the stagnation layer.
    topology: topology::TopologyCache,
    /// The APF ghost leader, when the planner comparison is on.
    ghost: Option<ghost::Ghost>,
}

impl Session {
    /// A session on `scenario`; `clock` (ms) times re-plans.
    pub fn new(scenario: Scenario, clock: Option<Clock>) -> Result<Self> {
        let sim = Self::simulation(scenario.clone(), clock)?;
        Ok(Session {
            sim,
            initial: scenario,
            clock,
            // The stagnation layer costs streamline traces at every re-plan: switched on by hand.
            layers: Layers::default().without(Layer::Stagnation),
            paused: false,
            steps_per_frame: 2,
            drag: None,
            selected: None,
            keyboard_focus: None,
            key_direction: None,
            elements: Default::default(),
            elements_version: 0,
            drawn_key: (usize::MAX, 0),
            allow_free_elements: false,
            particles_paused: false,
            flow_version: usize::MAX,
            predicted: Vec::new(),
            finished_at: None,
            field_parts: superposition::FieldParts::SUM,
            topology: topology::TopologyCache::default(),
            ghost: None,
        })
    }

    fn simulation(scenario: Scenario, clock: Option<Clock>) -> Result<Simulation> {
        let mut options = Options::default().with_record(true);
        options.clock = clock;
        Simulation::new(scenario, options)
    }

    /// Replace the scenario (a preset, an import, an edited parameter) and restart. On error the
    /// current session is kept unchanged.
    pub fn load(&mut self, scenario: Scenario) -> Result<()> {
        let sim = Self::simulation(scenario.clone(), self.clock)?;
        self.sim = sim;
        self.initial = scenario;
        self.flow_version = usize::MAX;
        self.finished_at = None;
        self.drag = None;
        self.set_focus(None);
        self.elements = Default::default();
        self.elements_version = self.elements_version.wrapping_add(1);
        self.topology = topology::TopologyCache::default();
        self.restart_ghost()
    }

    /// The scenario as it is now: the initial poses with the obstacles and target as edited.
    pub fn current_scenario(&self) -> Scenario {
        let mut sc = self.initial.clone();
        sc.obstacles = self.sim.scenario().obstacles.clone();
        sc.target = self.sim.scenario().target;
        sc
    }

    /// Set one scenario value by its JSON path (`formation.distances[2][2]`, `control.k_leader`)
    /// to `value` (JSON text) and restart; the scenario rules check the result, and on error
    /// nothing changes.
    pub fn set_param(&mut self, path: &str, value: &str) -> Result<()> {
        let mut json = serde_json::to_value(self.current_scenario())
            .map_err(|e| Error::Internal(format!("scenario to JSON: {e}")))?;
        let new: serde_json::Value = serde_json::from_str(value)
            .map_err(|e| Error::scenario(path, format!("not a JSON value: {e}")))?;
        let slot = json_path_mut(&mut json, path)
            .ok_or_else(|| Error::scenario(path, "no such setting"))?;
        *slot = new;
        let sc = Scenario::from_json(&json.to_string())?;
        self.load(sc)
    }

    /// Restart from the initial poses, keeping the current obstacles and target.
    pub fn reset(&mut self) -> Result<()> {
        let scenario = self.current_scenario();
        self.sim = Self::simulation(scenario, self.clock)?;
        self.flow_version = usize::MAX;
        self.finished_at = None;
        self.topology = topology::TopologyCache::default();
        self.restart_ghost()
    }

    /// Advance by one displayed frame at wall time `now_ms` (restarts a finished run after a
    /// pause). Returns whether the flow changed since the last call (the field must be redrawn).
    pub fn tick(&mut self, now_ms: f64) -> Result<bool> {
        self.ghost_follow();
        if !self.paused {
            // A finished run waits for the ghost to finish before it restarts.
            let ghost_running = self.ghost_steps(self.steps_per_frame)?;
            if self.sim.status() == Status::Running {
                for _ in 0..self.steps_per_frame {
                    self.sim.step()?;
                }
            } else if ghost_running {
                self.finished_at = None;
            } else if now_ms - *self.finished_at.get_or_insert(now_ms) > RESTART_AFTER_MS {
                self.reset()?;
            }
        }
        self.refresh();
        Ok(self.take_drawn_change())
    }

    /// Whether the drawn flow changed since the last call (a re-plan or an edit of the free
    /// elements): the frame must evaluate the field again.
    fn take_drawn_change(&mut self) -> bool {
        let key = (self.sim.planner().solves, self.elements_version);
        let changed = key != self.drawn_key;
        self.drawn_key = key;
        changed
    }

    /// One step while paused.
    pub fn single_step(&mut self) -> Result<()> {
        self.ghost_follow();
        self.ghost_steps(1)?;
        self.sim.step()?;
        self.refresh();
        Ok(())
    }

    fn refresh(&mut self) -> bool {
        let solves = self.sim.planner().solves;
        let changed = solves != self.flow_version;
        if changed {
            self.flow_version = solves;
            self.predicted = self.sim.predicted_path();
        }
        changed
    }

    /// The leader's predicted path (the streamline from its position) as last traced.
    pub fn predicted(&self) -> &[DVec2] {
        &self.predicted
    }

    fn obstacle(&self, k: usize) -> Result<crate::sim::scenario::ObstacleSpec> {
        self.sim
            .scenario()
            .obstacles
            .get(k)
            .cloned()
            .ok_or_else(|| Error::InvalidArgument(format!("no obstacle {k}")))
    }

    /// Rotate obstacle `k` by `angle` (rad) about its centroid.
    pub fn rotate_obstacle(&mut self, k: usize, angle: f64) -> Result<()> {
        let mut o = self.obstacle(k)?;
        o.rotate(angle);
        self.sim.set_obstacle(k, o)?;
        self.selected = Some(k);
        self.refresh();
        Ok(())
    }

    /// Add a box (or a circle) centred at `p`.
    pub fn add_obstacle_at(&mut self, p: DVec2, circle: bool) -> Result<()> {
        use crate::sim::scenario::{CircleSpec, ObstacleSpec, P2};
        let o = if circle {
            ObstacleSpec::from_circle(CircleSpec {
                center: P2(p),
                radius: NEW_CIRCLE_M,
            })
        } else {
            let h = NEW_BOX_HALF_M;
            ObstacleSpec::from_polygon(
                [(-h, -h), (h, -h), (h, h), (-h, h)]
                    .iter()
                    .map(|&(x, y)| P2(p + DVec2::new(x, y)))
                    .collect(),
            )
        };
        self.sim.add_obstacle(o)?;
        self.set_focus(Some(Focus::Obstacle(
            self.sim.scenario().obstacles.len() - 1,
        )));
        self.refresh();
        Ok(())
    }

    /// Delete obstacle `k`.
    pub fn delete_obstacle(&mut self, k: usize) -> Result<()> {
        self.sim.remove_obstacle(k)?;
        self.set_focus(None);
        self.drag = None;
        self.refresh();
        Ok(())
    }

    /// The world-space centre of obstacle `k`.
    pub fn obstacle_center(&self, k: usize) -> Option<DVec2> {
        let o = self.sim.scenario().obstacles.get(k)?;
        Some(match o.shape() {
            crate::geometry::Shape::Circle { center, .. } => center,
            crate::geometry::Shape::Polygon(p) => crate::geometry::centroid(&p),
        })
    }

    /// Status text for read-outs.
    pub fn status_text(&self) -> &'static str {
        match self.sim.status() {
            Status::Running if self.paused => "paused",
            Status::Running if self.sim.leader_arrived_s().is_some() => {
                "leader at the target; followers forming up"
            }
            Status::Running => "running",
            Status::Reached => "reached the target",
            Status::FollowersLate => "leader at the target; a follower is late",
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
    let mut out = String::from("time_s");
    for i in 0..sim.robots().len() {
        out.push_str(&format!(",x{i},y{i},theta{i},v{i},w{i}"));
    }
    out.push('\n');
    for rec in sim.log() {
        out.push_str(&format!("{:.3}", rec.time_s));
        for (p, c) in rec.poses.iter().zip(&rec.commands) {
            out.push_str(&format!(
                ",{:.6},{:.6},{:.6},{:.6},{:.6}",
                p[0], p[1], p[2], c[0], c[1]
            ));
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
        let before = s.sim.events().len();
        let c = s.obstacle_center(1).unwrap();
        assert!(s.begin_drag(c));
        s.drag_to(c + DVec2::new(-0.2, 0.1)).unwrap();
        s.end_drag();
        assert!(s.sim.events().len() > before);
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
    fn a_refused_value_leaves_the_run_going() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        for _ in 0..40 {
            s.sim.step().unwrap();
        }
        let (t, leader) = (s.sim.time_s(), s.sim.robots()[0].position);
        let e = s.set_param("flow.panel_length", "1e-300").unwrap_err();
        assert!(e.to_string().contains("flow.panel_length"), "{e}");
        assert_eq!(s.sim.time_s(), t);
        assert_eq!(s.sim.robots()[0].position, leader);
        assert_eq!(s.sim.scenario().flow.panel_length, 0.04);
    }

    #[test]
    fn add_rotate_delete_and_drag_target_and_robot() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        s.add_obstacle_at(DVec2::new(0.4, 2.8), false).unwrap();
        assert_eq!(s.sim.scenario().obstacles.len(), 3);
        s.rotate_obstacle(2, 0.3).unwrap();
        let c = s.obstacle_center(2).unwrap();
        assert!(
            c.distance(DVec2::new(0.4, 2.8)) < 1e-9,
            "rotation keeps the centroid"
        );
        s.delete_obstacle(2).unwrap();
        assert_eq!(s.sim.scenario().obstacles.len(), 2);
        // Adding a box on the leader is refused.
        assert!(
            s.add_obstacle_at(s.sim.robots()[0].position, false)
                .is_err()
        );
        assert_eq!(s.sim.scenario().obstacles.len(), 2);
        // The target follows the pointer; a robot only while paused.
        let t = s.sim.scenario().target.0;
        assert_eq!(s.pick_drag(t), Some(DragTarget::Target));
        assert!(s.begin_drag(t));
        s.drag_to(t + DVec2::new(0.3, -0.2)).unwrap();
        s.end_drag();
        assert!(
            s.sim
                .scenario()
                .target
                .0
                .distance(t + DVec2::new(0.3, -0.2))
                < 1e-12
        );
        let r = s.sim.robots()[1].position;
        assert_ne!(s.pick_drag(r), Some(DragTarget::Robot(1)));
        s.paused = true;
        assert_eq!(s.pick_drag(r), Some(DragTarget::Robot(1)));
        s.begin_drag(r);
        s.drag_to(r + DVec2::new(-0.1, 0.05)).unwrap();
        assert!(
            s.sim.robots()[1]
                .position
                .distance(r + DVec2::new(-0.1, 0.05))
                < 1e-12
        );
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
