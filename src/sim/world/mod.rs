//! The true world: the scenario as edited, the robots' states and the obstacles' motion, with
//! the clearance of a robot body in it. The robots' sensors read it ([`crate::sensor`]: the
//! laser, the proximity ring, the guard's contacts); the planner never does: it sees what the
//! sensing observes (or, with a known map, the truth handed to it explicitly).
//!
//! Here too (one file each): the obstacles' motion state and how robots evade moving
//! obstacles.

pub(crate) mod evasion;
pub(crate) mod obstacle_motion;

use crate::error::{Error, Result};
use crate::geometry::{self, Shape};
use crate::panel::RigidMotion;
use crate::robot::Unicycle;
use glam::DVec2;

use super::scenario::{MotionSpec, Scenario};
use obstacle_motion::MotionState;

/// The scenario being simulated (with any edits) and the robots in it.
#[derive(Clone, Debug)]
pub struct World {
    /// Scenario, obstacles (where they are now) and target as edited; the robots' start poses
    /// stay as given.
    pub scenario: Scenario,
    /// Robot states; `robots[0]` is the leader.
    pub robots: Vec<Unicycle>,
    /// Each obstacle's motion state (`None`: it stands still), with the spec it was made from.
    motions: Vec<Option<(MotionSpec, MotionState)>>,
}

impl World {
    /// The world at the scenario's start poses.
    pub fn new(scenario: Scenario) -> Self {
        let robots = scenario
            .robots
            .iter()
            .map(|p| Unicycle {
                position: p.position,
                theta: p.theta,
            })
            .collect();
        let mut world = World {
            scenario,
            robots,
            motions: Vec::new(),
        };
        world.sync_motions();
        world
    }

    /// Make the motion states match the obstacles' motions after an edit: an obstacle whose
    /// motion is new or changed (or that moved in the list) starts its motion afresh from where
    /// it is; the others keep theirs.
    pub fn sync_motions(&mut self) {
        let old = std::mem::take(&mut self.motions);
        self.motions = self
            .scenario
            .obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let spec = o.motion.as_ref()?;
                match old.get(k) {
                    Some(Some((was, state))) if was == spec => Some((was.clone(), state.clone())),
                    _ => Some((spec.clone(), MotionState::new(spec, o.centroid()))),
                }
            })
            .collect();
    }

    /// True when some obstacle moves.
    pub fn has_moving_obstacles(&self) -> bool {
        self.motions.iter().any(Option::is_some)
    }

    /// Move every moving obstacle over one step of `dt_s`.
    pub fn advance_obstacles(&mut self, dt_s: f64) {
        let arena = self.scenario.arena.clone();
        for (o, motion) in self.scenario.obstacles.iter_mut().zip(&mut self.motions) {
            let Some((_, state)) = motion else {
                continue;
            };
            let bounds = geometry::bounds(&o.shape().outline(32));
            let (delta, turn) = state.advance(dt_s, bounds, &arena);
            o.translate(delta);
            if turn != 0.0 {
                o.rotate(turn);
            }
        }
    }

    /// The wall motion of every obstacle now (at rest for the still ones).
    pub fn wall_motions(&self) -> Vec<RigidMotion> {
        self.scenario
            .obstacles
            .iter()
            .zip(&self.motions)
            .map(|(o, m)| {
                m.as_ref()
                    .map_or(RigidMotion::STILL, |(_, s)| s.rigid_motion(o.centroid()))
            })
            .collect()
    }

    /// The wall motion of obstacle `k` now; `None` when it stands still (or there is none).
    pub fn obstacle_motion(&self, k: usize) -> Option<RigidMotion> {
        let (_, state) = self.motions.get(k)?.as_ref()?;
        Some(state.rigid_motion(self.scenario.obstacles.get(k)?.centroid()))
    }

    /// Robot positions (m).
    pub fn positions(&self) -> Vec<DVec2> {
        self.robots.iter().map(|r| r.position).collect()
    }

    /// The true obstacles' shapes.
    pub fn true_shapes(&self) -> Vec<Shape> {
        self.scenario.obstacles.iter().map(|o| o.shape()).collect()
    }

    /// Check an edited world: the scenario rules hold (else an [`Error::Scenario`] names the
    /// value), every robot is inside the arena and its body clear of every obstacle (else an
    /// [`Error::Edit`] of `world edit` says which).
    pub fn check(&self) -> Result<()> {
        self.scenario.validate()?;
        for (r, robot) in self.robots.iter().enumerate() {
            if !self.scenario.arena.contains(robot.position) {
                return Err(Error::edit(
                    "world edit",
                    format!("robot {r} would leave the arena"),
                ));
            }
            for (k, o) in self.scenario.obstacles.iter().enumerate() {
                if o.shape().signed_distance(robot.position) < self.scenario.robot_radius {
                    return Err(Error::edit(
                        "world edit",
                        format!("obstacle {k} would overlap robot {r}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Clearance of a robot body at `p` to the nearest true obstacle (m; infinite without
    /// obstacles).
    pub fn clearance(&self, p: DVec2) -> f64 {
        self.scenario
            .obstacles
            .iter()
            .map(|o| o.shape().signed_distance(p) - self.scenario.robot_radius)
            .fold(f64::INFINITY, f64::min)
    }

    /// The outward normal of the nearest true obstacle's surface at `p` (unit; zero without
    /// obstacles): the direction a robot there moves to get away from it.
    pub fn outward_normal(&self, p: DVec2) -> DVec2 {
        let nearest = self
            .scenario
            .obstacles
            .iter()
            .map(|o| o.shape().nearest_surface(p))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        nearest.map_or(DVec2::ZERO, |(closest, dist)| {
            (p - closest).normalize_or_zero() * dist.signum()
        })
    }

    /// True when a moving obstacle covers the target or lies within the inflation of it: the
    /// robots wait for it to pass.
    pub fn target_covered_by_moving_obstacle(&self) -> bool {
        let target = self.scenario.target.0;
        let reach = self.scenario.inflation() + self.scenario.robot_radius;
        self.scenario
            .obstacles
            .iter()
            .zip(&self.motions)
            .any(|(o, m)| m.is_some() && o.shape().signed_distance(target) < reach)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::{CircleSpec, ObstacleSpec, P2};

    fn world_with_circle(center: DVec2, radius: f64) -> World {
        let mut sc = crate::sim::presets::preset("paper-fig4").expect("preset");
        sc.obstacles = vec![ObstacleSpec::from_circle(CircleSpec {
            center: P2(center),
            radius,
        })];
        World::new(sc)
    }

    #[test]
    fn clearance_is_distance_to_the_surface_less_the_robot_radius() {
        let w = world_with_circle(DVec2::new(1.2, 1.7), 0.2);
        let r = w.scenario.robot_radius;
        let c = w.clearance(DVec2::new(1.2 + 0.5, 1.7));
        assert!((c - (0.3 - r)).abs() < 1e-12, "{c}");
        let empty = World::new(Scenario {
            obstacles: Vec::new(),
            ..w.scenario.clone()
        });
        assert_eq!(empty.clearance(DVec2::new(1.0, 1.0)), f64::INFINITY);
    }

    #[test]
    fn check_refuses_a_robot_in_an_obstacle_or_outside_the_arena() {
        let mut w = world_with_circle(DVec2::new(1.2, 1.7), 0.2);
        assert!(w.check().is_ok());
        w.robots[1].position = DVec2::new(1.25, 1.7);
        let e = w.check().expect_err("robot inside").to_string();
        assert!(e.contains("obstacle 0") && e.contains("robot 1"), "{e}");
        w.robots[1].position = DVec2::new(-1.0, 1.0);
        let e = w.check().expect_err("outside").to_string();
        assert!(e.contains("robot 1 would leave the arena"), "{e}");
    }
}
