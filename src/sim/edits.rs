//! Edits of the true world while a simulation runs (a dragged obstacle, a moved target or
//! robot): checked against the scenario rules and re-planned at once, or undone.

use super::Simulation;
use super::scenario::{self, Scenario};
use crate::error::{Error, Result};
use crate::robot::Unicycle;
use glam::DVec2;

impl Simulation {
    /// Apply an edit of the true world (obstacles, target, robot positions) and re-plan at once.
    /// The result must satisfy the scenario rules and keep every robot's current body clear of
    /// every obstacle; otherwise the world is restored and the reason returned.
    pub fn edit_world(
        &mut self,
        edit: impl FnOnce(&mut Scenario, &mut [Unicycle]) -> Result<()>,
    ) -> Result<()> {
        let saved = self.world.clone();
        let result = edit(&mut self.world.scenario, &mut self.world.robots)
            .and_then(|()| {
                self.world.sync_motions();
                self.world.check()
            })
            .and_then(|()| {
                self.replanner.mark_world_changed();
                self.replan()
            });
        if let Err(e) = result {
            self.world = saved;
            self.replanner.mark_world_changed();
            if let Err(again) = self.replan() {
                // The restored world planned before; if it no longer does, the flow stays the
                // last good one and `last_error` says why.
                log::warn!("re-plan of the restored world failed: {again}");
            }
            return Err(e);
        }
        Ok(())
    }

    /// Obstacle `k` is about to be dragged (a pointer went down on it): the re-planner prepares
    /// the move, so each drag step re-plans at the cost of that obstacle alone. Returns whether
    /// a drag was prepared (not for small systems, nor without a known map).
    pub fn prepare_obstacle_drag(&mut self, k: usize) -> bool {
        self.replanner.prepare_obstacle_motion(k)
    }

    /// The drag of [`Simulation::prepare_obstacle_drag`] ended.
    pub fn end_obstacle_drag(&mut self) {
        self.replanner.end_obstacle_motion();
    }

    /// Replace obstacle `k` (see [`Simulation::edit_world`]).
    pub fn set_obstacle(&mut self, k: usize, obstacle: scenario::ObstacleSpec) -> Result<()> {
        self.edit_world(|sc, _| {
            let slot = sc
                .obstacles
                .get_mut(k)
                .ok_or_else(|| Error::InvalidArgument(format!("no obstacle {k}")))?;
            *slot = obstacle;
            Ok(())
        })
    }

    /// Add an obstacle (see [`Simulation::edit_world`]).
    pub fn add_obstacle(&mut self, obstacle: scenario::ObstacleSpec) -> Result<()> {
        self.edit_world(|sc, _| {
            sc.obstacles.push(obstacle);
            Ok(())
        })
    }

    /// Remove obstacle `k` (see [`Simulation::edit_world`]).
    pub fn remove_obstacle(&mut self, k: usize) -> Result<()> {
        self.edit_world(|sc, _| {
            if k >= sc.obstacles.len() {
                return Err(Error::InvalidArgument(format!("no obstacle {k}")));
            }
            sc.obstacles.remove(k);
            Ok(())
        })
    }

    /// Move the target (see [`Simulation::edit_world`]).
    pub fn set_target(&mut self, target: DVec2) -> Result<()> {
        self.edit_world(|sc, _| {
            sc.target = scenario::P2(target);
            Ok(())
        })
    }

    /// Move robot `k` to `position` (see [`Simulation::edit_world`]).
    pub fn set_robot_position(&mut self, k: usize, position: DVec2) -> Result<()> {
        self.edit_world(|_, robots| {
            let r = robots
                .get_mut(k)
                .ok_or_else(|| Error::InvalidArgument(format!("no robot {k}")))?;
            r.position = position;
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::PlannerKind;
    use crate::sim::metrics::ReplanReason;

    fn sim() -> Simulation {
        let sc = crate::sim::presets::preset("paper-fig4").expect("preset");
        Simulation::new(sc, PlannerKind::Flow).expect("valid")
    }

    #[test]
    fn a_valid_edit_replans_at_once() {
        let mut s = sim();
        let before = s.events.len();
        s.set_target(DVec2::new(1.0, 3.0)).expect("target moves");
        assert_eq!(s.scenario().target.0, DVec2::new(1.0, 3.0));
        assert_eq!(s.events.len(), before + 1);
        assert_eq!(
            s.events.last().map(|e| e.reason),
            Some(ReplanReason::WorldChanged)
        );
    }

    #[test]
    fn a_refused_edit_restores_the_world_and_names_the_reason() {
        let mut s = sim();
        let obstacles = s.scenario().obstacles.clone();
        let leader = s.robots()[0].position;
        let mut over_leader = obstacles[1].clone();
        over_leader.translate(leader - DVec2::new(1.6, 2.3));
        let e = s
            .set_obstacle(1, over_leader)
            .expect_err("overlaps the leader");
        assert!(e.to_string().contains("obstacle 1"), "{e}");
        assert_eq!(s.scenario().obstacles, obstacles);
        assert!(s.last_error().is_none());
        assert!(s.remove_obstacle(7).is_err());
        assert!(s.set_robot_position(9, leader).is_err());
        assert_eq!(s.scenario().obstacles.len(), 2);
    }
}
