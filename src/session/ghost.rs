//! The planner comparison: an APF "ghost" leader ([`PlannerKind::Apf`], the classic artificial
//! potential field of [`crate::sim::plan::apf`]) driven on the same scene as the session's flow
//! leader, stepped in lockstep with it.
//!
//! The ghost is a leader-only [`Simulation`] of the session's scenario: the APF is a planner
//! for one robot, and followers behind it would ride a flow of their own and blur the
//! comparison. It senses and re-plans like `panelnav sim --planner apf` does (its own laser,
//! its own memory); edits of the session's world (a dragged, added or deleted obstacle, a
//! fling, a moved target) are copied into the ghost's world before the next step, while both
//! are running. Moving obstacles move in both worlds in step, so the copies agree.

use super::Session;
use crate::error::Result;
use crate::sim::scenario::Scenario;
use crate::sim::{PlannerKind, Simulation, Status};
use glam::DVec2;
use serde::Serialize;

/// An APF leader on a copy of the session's scene.
pub struct Ghost {
    sim: Simulation,
    /// Why the ghost stopped following the scene's edits (an edit it could not take).
    detached: Option<String>,
}

impl std::fmt::Debug for Ghost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The simulation is large and has no Debug: its read-out says what matters.
        f.debug_struct("Ghost")
            .field("readout", &self.readout())
            .finish()
    }
}

/// The ghost's state, as the page reads it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GhostReadout {
    /// `running`, `stalled`, `reached`, `out of time` or `detached`.
    pub state: &'static str,
    /// The ghost's simulated time (s).
    pub time_s: f64,
    /// The ghost leader's position (m).
    pub position: [f64; 2],
    /// Where it stalled (m), if it did.
    pub stalled_at: Option<[f64; 2]>,
    /// Points in its path so far.
    pub path_points: usize,
    /// The read-out line, e.g. `APF: stalled at (1.20, 1.43) after 40.0 s`.
    pub text: String,
}

/// The leader-only copy of `scenario`: the first robot, no formation.
fn leader_only(scenario: &Scenario) -> Scenario {
    let mut sc = scenario.clone();
    sc.robots.truncate(1);
    sc.formation.distances.clear();
    sc.formation.gains.clear();
    sc
}

impl Ghost {
    /// An APF ghost on `scenario` (its leader only).
    pub fn new(scenario: &Scenario) -> Result<Ghost> {
        // The ghost draws its path from the trail; it keeps no per-step log.
        let sim = Simulation::new(leader_only(scenario), PlannerKind::Apf)?;
        Ok(Ghost {
            sim,
            detached: None,
        })
    }

    /// The ghost's simulation.
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// Whether the ghost is still going (and following the scene).
    pub fn running(&self) -> bool {
        self.detached.is_none() && self.sim.status() == Status::Running
    }

    /// The ghost leader's path so far (m), one point per step.
    pub fn path(&self) -> &[DVec2] {
        self.sim.trails().first().map_or(&[], Vec::as_slice)
    }

    /// The ghost leader's position and heading now.
    pub fn pose(&self) -> (DVec2, f64) {
        let r = self.sim.robots()[0];
        (r.position, r.theta)
    }

    /// Where the ghost stalled, if it did.
    pub fn stalled_at(&self) -> Option<DVec2> {
        (self.sim.status() == Status::Stalled).then(|| self.pose().0)
    }

    /// One step, while running.
    pub fn step(&mut self) -> Result<()> {
        if self.running() {
            self.sim.step()?;
        }
        Ok(())
    }

    /// Copy the obstacles and target of `main` into the ghost's world where they differ. An
    /// edit the ghost cannot take (an obstacle moved onto the ghost) detaches it: it stops
    /// where it is and says why, until the run restarts.
    pub fn follow(&mut self, main: &Simulation) {
        if !self.running() {
            return;
        }
        let (want, have) = (main.scenario(), self.sim.scenario());
        if want.obstacles == have.obstacles && want.target == have.target {
            return;
        }
        let (obstacles, target) = (want.obstacles.clone(), want.target);
        let edit = self.sim.edit_world(|sc, _| {
            sc.obstacles = obstacles;
            sc.target = target;
            Ok(())
        });
        if let Err(e) = edit {
            self.detached = Some(e.to_string());
        }
    }

    /// The ghost's state now.
    pub fn readout(&self) -> GhostReadout {
        let (p, _) = self.pose();
        let t = self.sim.time_s();
        let (state, text) = match (&self.detached, self.sim.status()) {
            (Some(why), _) => (
                "detached",
                format!("APF: stopped following the scene ({why}); reset to restart"),
            ),
            (None, Status::Stalled) => (
                "stalled",
                format!("APF: stalled at ({:.2}, {:.2}) after {t:.1} s", p.x, p.y),
            ),
            (None, Status::Reached | Status::FollowersLate) => {
                let arrived = self.sim.leader_arrived_s().unwrap_or(t);
                ("reached", format!("APF: reached in {arrived:.1} s"))
            }
            (None, Status::Timeout) => ("out of time", format!("APF: out of time after {t:.1} s")),
            (None, Status::Running) => (
                "running",
                format!("APF: running, {t:.1} s at ({:.2}, {:.2})", p.x, p.y),
            ),
        };
        GhostReadout {
            state,
            time_s: t,
            position: [p.x, p.y],
            stalled_at: self.stalled_at().map(|q| [q.x, q.y]),
            path_points: self.path().len(),
            text,
        }
    }
}

/// The read-out line while the ghost is off.
pub const GHOST_OFF_TEXT: &str = "APF: off";

impl Session {
    /// The APF ghost, if it is on.
    pub fn ghost(&self) -> Option<&Ghost> {
        self.ghost.as_ref()
    }

    /// Switch the APF ghost on (started afresh from the run's initial poses on the current
    /// scene, and the run restarted with it, so both start together) or off.
    pub fn set_ghost(&mut self, on: bool) -> Result<()> {
        if on == self.ghost.is_some() {
            return Ok(());
        }
        if on {
            self.ghost = Some(Ghost::new(&self.current_scenario())?);
            self.reset()
        } else {
            self.ghost = None;
            Ok(())
        }
    }

    /// Start the ghost afresh (if it is on) on the current scene: after a reset or a load.
    pub(super) fn restart_ghost(&mut self) -> Result<()> {
        if self.ghost.is_some() {
            self.ghost = Some(Ghost::new(&self.current_scenario())?);
        }
        Ok(())
    }

    /// Copy the scene's edits into the ghost's world (while the main run is going: a finished
    /// run's obstacles stand still while the ghost's may still move).
    pub(super) fn ghost_follow(&mut self) {
        if self.sim.status() == Status::Running
            && let Some(g) = &mut self.ghost
        {
            g.follow(&self.sim);
        }
    }

    /// Advance the ghost by `steps`; returns whether it is still running.
    pub(super) fn ghost_steps(&mut self, steps: u32) -> Result<bool> {
        let Some(g) = &mut self.ghost else {
            return Ok(false);
        };
        for _ in 0..steps {
            g.step()?;
        }
        Ok(g.running())
    }

    /// Copy the scene's edits into the ghost and advance it one step, without stepping the
    /// flow run (for timing the ghost alone); returns whether it is still running.
    pub fn step_ghost(&mut self) -> Result<bool> {
        self.ghost_follow();
        self.ghost_steps(1)
    }

    /// The ghost's read-out line ([`GHOST_OFF_TEXT`] while it is off).
    pub fn ghost_text(&self) -> String {
        self.ghost
            .as_ref()
            .map_or_else(|| GHOST_OFF_TEXT.to_string(), |g| g.readout().text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    fn session(name: &str) -> Session {
        let mut s = Session::new(presets::preset(name).expect("preset"), None).expect("session");
        s.set_ghost(true).expect("ghost on");
        s
    }

    #[test]
    fn in_the_u_trap_the_ghost_stalls_and_the_flow_leader_does_not() {
        let mut s = session("u-trap");
        s.steps_per_frame = 10;
        let mut frames = 0;
        while s.ghost().is_some_and(Ghost::running) {
            s.tick(0.0).expect("tick");
            frames += 1;
            assert!(frames < 1000, "the ghost never finished");
        }
        let g = s.ghost().expect("on").readout();
        assert_eq!(g.state, "stalled", "{g:?}");
        assert!(g.text.starts_with("APF: stalled at ("), "{}", g.text);
        // It stalls in the trap's mouth: between the arms, below the cross-bar at y = 1.9 (in
        // front of the convex contour the laser made of the U).
        let [x, y] = g.stalled_at.expect("a stall point");
        assert!((0.8..1.6).contains(&x) && y < 1.9, "stalled at ({x}, {y})");
        // Lockstep: the flow run has advanced as far, and has not stalled.
        assert!((s.sim.time_s() - g.time_s).abs() < 1e-9);
        assert_eq!(s.sim.status(), Status::Running);
        assert!(g.path_points > 10);
    }

    #[test]
    fn the_ghost_sees_a_dragged_obstacle_and_restarts_with_the_run() {
        let mut s = session("u-trap");
        s.tick(0.0).expect("tick");
        // A point on the trap's left arm (its centroid lies in the open U).
        let c = DVec2::new(0.75, 1.5);
        assert!(s.begin_drag(c));
        s.drag_to(c + DVec2::new(0.3, 0.0)).expect("drag");
        s.end_drag();
        s.tick(0.0).expect("tick");
        let g = s.ghost().expect("on");
        assert_eq!(g.sim().scenario().obstacles, s.sim.scenario().obstacles);
        // Reset restarts both at the start poses.
        s.reset().expect("reset");
        let g = s.ghost().expect("on");
        assert_eq!(g.sim().time_s(), 0.0);
        assert_eq!(g.path().len(), 1);
        assert_eq!(g.sim().scenario().obstacles, s.sim.scenario().obstacles);
        // Off: no ghost, the off text.
        s.set_ghost(false).expect("off");
        assert!(s.ghost().is_none());
        assert_eq!(s.ghost_text(), GHOST_OFF_TEXT);
    }

    #[test]
    fn the_ghost_is_leader_only_and_an_edit_onto_it_detaches_it() {
        let s = session("paper-fig4");
        let g = s.ghost().expect("on");
        assert_eq!(g.sim().robots().len(), 1);
        assert_eq!(g.sim().robots()[0].position, s.sim.robots()[0].position);
        // A main run whose leader stands elsewhere takes a disc where the ghost stands; the
        // ghost cannot, and stops following.
        let sc = presets::preset("u-trap").expect("preset");
        let mut ghost = Ghost::new(&sc).expect("ghost");
        let ghost_at = ghost.pose().0;
        let mut moved = sc.clone();
        moved.robots[0].position = DVec2::new(0.3, 0.4);
        moved
            .obstacles
            .push(crate::sim::scenario::ObstacleSpec::from_circle(
                crate::sim::scenario::CircleSpec {
                    center: crate::sim::scenario::P2(ghost_at),
                    radius: 0.1,
                },
            ));
        let main = Simulation::new(moved, PlannerKind::Flow).expect("valid for the main run");
        ghost.follow(&main);
        let r = ghost.readout();
        assert_eq!(r.state, "detached", "{r:?}");
        assert!(r.text.contains("reset to restart"), "{}", r.text);
        assert!(!ghost.running());
        assert_eq!(ghost.sim().scenario().obstacles, sc.obstacles);
    }

    #[test]
    fn moving_obstacles_move_in_step_in_both_worlds() {
        let mut s = session("crossing");
        s.steps_per_frame = 5;
        for _ in 0..40 {
            s.tick(0.0).expect("tick");
        }
        let g = s.ghost().expect("on");
        assert!(g.running(), "{:?}", g.readout());
        assert_eq!(g.sim().time_s(), s.sim.time_s());
        // Moved (the crossing disc is no longer where it started) and equal in both worlds.
        let start = presets::preset("crossing").expect("preset").obstacles;
        assert_ne!(s.sim.scenario().obstacles, start);
        assert_eq!(g.sim().scenario().obstacles, s.sim.scenario().obstacles);
    }
}
