//! The true world: the scenario as edited and the robots' states, with what the robots' bodies
//! touch in it (the short-range guard's contacts, the infrared ring's surface points, clearance).
//!
//! The planner never reads this directly; it sees the world through the laser (or the known
//! map) and the proximity points.

use crate::error::{Error, Result};
use crate::geometry::{self, Shape};
use crate::panel::RigidMotion;
use crate::robot::Unicycle;
use glam::DVec2;

use super::motion::{MotionSpec, MotionState};
use super::scenario::Scenario;

/// Range of the short-range proximity (infrared) guard (m).
pub const GUARD_RANGE_M: f64 = 0.10;
/// Range within which a robot steps aside from an approaching moving surface (m): in full
/// inside [`GUARD_RANGE_M`], fading to nothing here.
pub const EVASION_RANGE_M: f64 = 0.2;
/// A robot whose evasive pushes sum to less than this fraction of their summed speeds is
/// squeezed between surfaces closing from opposite sides.
pub const SQUEEZED_BELOW: f64 = 0.5;
/// Spacing of the surface points the infrared ring reports (m).
pub const PROXIMITY_STEP_M: f64 = 0.01;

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

    /// Check an edited world: the scenario rules hold, every robot is inside the arena and its
    /// body clear of every obstacle.
    pub fn check(&self) -> Result<()> {
        self.scenario.validate()?;
        for (r, robot) in self.robots.iter().enumerate() {
            if !self.scenario.arena.contains(robot.position) {
                return Err(Error::InvalidArgument(format!(
                    "robot {r} would leave the arena"
                )));
            }
            for (k, o) in self.scenario.obstacles.iter().enumerate() {
                if o.shape().signed_distance(robot.position) < self.scenario.robot_radius {
                    return Err(Error::InvalidArgument(format!(
                        "obstacle {k} would overlap robot {r}"
                    )));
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

    /// What the guard of robot `i` senses: the surfaces of [`World::contacts`] at its position
    /// and every other robot body within [`GUARD_RANGE_M`] (`(gap, away)`), so robots never
    /// drive into each other.
    pub fn contacts_of(&self, i: usize) -> Vec<(f64, DVec2)> {
        let p = self.robots[i].position;
        let mut out = self.contacts(p);
        let two_radii = 2.0 * self.scenario.robot_radius;
        for (j, other) in self.robots.iter().enumerate() {
            if j == i {
                continue;
            }
            let d = p.distance(other.position);
            let gap = d - two_radii;
            if gap < GUARD_RANGE_M {
                // Coincident robots push apart along a fixed, index-ordered direction.
                let away = (p - other.position).try_normalize().unwrap_or(if i < j {
                    -DVec2::X
                } else {
                    DVec2::X
                });
                out.push((gap, away));
            }
        }
        out
    }

    /// Surfaces within the guard range of a robot body at `p`: `(clearance, away)` pairs
    /// against the true obstacles and the arena walls (the robots' short-range sensing).
    pub fn contacts(&self, p: DVec2) -> Vec<(f64, DVec2)> {
        let r = self.scenario.robot_radius;
        let mut out = Vec::new();
        for o in &self.scenario.obstacles {
            let (closest, dist) = o.shape().nearest_surface(p);
            let clearance = dist - r;
            if clearance < GUARD_RANGE_M {
                let away = (p - closest).normalize_or_zero() * dist.signum();
                out.push((clearance, away));
            }
        }
        let (lo, hi) = self.scenario.arena.corners();
        for (d, away) in [
            (p.x - lo.x, DVec2::X),
            (hi.x - p.x, -DVec2::X),
            (p.y - lo.y, DVec2::Y),
            (hi.y - p.y, -DVec2::Y),
        ] {
            if d - r < GUARD_RANGE_M {
                out.push((d - r, away));
            }
        }
        out
    }

    /// The velocity (m/s) with which a robot body at `p` must move to keep clear of the
    /// moving obstacles that it senses approaching: for each surface within
    /// [`EVASION_RANGE_M`] that moves toward the robot, that approach speed along the surface's
    /// outward normal, from none at the evasion range through the full speed at
    /// [`GUARD_RANGE_M`] to twice it at contact (zero in a still world).
    pub fn evasion_velocity(&self, p: DVec2) -> DVec2 {
        self.evasion_pushes(p).0
    }

    /// [`World::evasion_velocity`] and the summed speed of the pushes it adds up: pushes from
    /// opposite sides (two movers closing a gap on the robot) cancel in the sum but not here.
    fn evasion_pushes(&self, p: DVec2) -> (DVec2, f64) {
        let r = self.scenario.robot_radius;
        let mut out = DVec2::ZERO;
        let mut pushes_mps = 0.0;
        for (o, motion) in self.scenario.obstacles.iter().zip(&self.motions) {
            let Some((_, state)) = motion else {
                continue;
            };
            let (closest, dist) = o.shape().nearest_surface(p);
            let clearance = dist - r;
            if clearance >= EVASION_RANGE_M {
                continue;
            }
            let away = (p - closest).normalize_or_zero() * dist.signum();
            let approach = state
                .rigid_motion(o.centroid())
                .wall_velocity(closest)
                .dot(away);
            if approach > 0.0 {
                // Up to the approach speed at the guard's range, twice it at contact: the gap
                // opens again instead of holding.
                let weight = ((EVASION_RANGE_M - clearance) / (EVASION_RANGE_M - GUARD_RANGE_M))
                    .clamp(0.0, EVASION_RANGE_M / (EVASION_RANGE_M - GUARD_RANGE_M));
                out += away * approach * weight;
                pushes_mps += approach * weight;
            }
        }
        (out, pushes_mps)
    }

    /// Every robot's evasive velocity (m/s): its own ([`World::evasion_velocity`]), passed on
    /// to the robots in its way: a robot within [`GUARD_RANGE_M`] of one that evades toward it
    /// evades as well, so a moving obstacle pushes a group aside instead of pinning one robot
    /// against the next. A robot pinned against another surface escapes along it instead
    /// ([`World::unpinned_evasion`]). Zero in a still world.
    pub fn evasion_velocities(&self) -> Vec<DVec2> {
        let pushes: Vec<(DVec2, f64)> = self
            .robots
            .iter()
            .map(|r| self.evasion_pushes(r.position))
            .collect();
        // Squeezed: pushes from opposite sides all but cancel.
        let squeezed: Vec<bool> = pushes
            .iter()
            .map(|(v, speed)| *speed > 0.0 && v.length() < SQUEEZED_BELOW * speed)
            .collect();
        let mut out: Vec<DVec2> = pushes.iter().map(|p| p.0).collect();
        let two_radii = 2.0 * self.scenario.robot_radius;
        // A push crosses at most a few robots of a formation.
        for _ in 0..3 {
            let before = out.clone();
            for (i, ri) in self.robots.iter().enumerate() {
                for (j, rj) in self.robots.iter().enumerate() {
                    if i == j || ri.position.distance(rj.position) - two_radii >= GUARD_RANGE_M {
                        continue;
                    }
                    let Some(toward_i) = (ri.position - rj.position).try_normalize() else {
                        continue;
                    };
                    let push = before[j].dot(toward_i);
                    let own = out[i].dot(toward_i);
                    if push > own {
                        out[i] += toward_i * (push - own);
                    }
                }
            }
        }
        // A robot whose way out is shut slips out of the closing gap instead.
        let max_speed = self.scenario.control.max_speed;
        self.robots
            .iter()
            .zip(out)
            .zip(squeezed)
            .map(|((r, e), squeezed)| {
                if squeezed {
                    self.squeeze_escape(r.position, e, max_speed)
                } else {
                    self.unpinned_evasion(r.position, e, max_speed)
                }
            })
            .collect()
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

    /// Surface points of the true obstacles within the guard's reach of any robot, every
    /// [`PROXIMITY_STEP_M`]: what the robots' short-range (infrared) ring senses.
    pub fn proximity_points(&self) -> Vec<DVec2> {
        let reach = self.scenario.robot_radius + GUARD_RANGE_M;
        let mut out = Vec::new();
        for o in &self.scenario.obstacles {
            let shape = o.shape();
            let near: Vec<DVec2> = self
                .robots
                .iter()
                .map(|r| r.position)
                .filter(|&p| shape.signed_distance(p) < reach)
                .collect();
            if near.is_empty() {
                continue;
            }
            let outline = match &shape {
                Shape::Circle { radius, .. } => {
                    let n = ((std::f64::consts::TAU * radius / PROXIMITY_STEP_M).ceil() as usize)
                        .clamp(8, 4096);
                    shape.outline(n)
                }
                Shape::Polygon(v) => v.clone(),
            };
            let m = outline.len();
            for k in 0..m {
                let (a, b) = (outline[k], outline[(k + 1) % m]);
                let steps = ((a.distance(b) / PROXIMITY_STEP_M).ceil() as usize).clamp(1, 100_000);
                for s in 0..steps {
                    let q = a.lerp(b, s as f64 / steps as f64);
                    if near.iter().any(|p| p.distance(q) <= reach) {
                        out.push(q);
                    }
                }
            }
        }
        out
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
    fn contacts_see_near_surfaces_and_walls_only() {
        let w = world_with_circle(DVec2::new(1.2, 1.7), 0.2);
        let r = w.scenario.robot_radius;
        // Just right of the circle: one contact pointing +x, no wall in range.
        let p = DVec2::new(1.2 + 0.2 + r + 0.03, 1.7);
        let c = w.contacts(p);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!((c[0].0 - 0.03).abs() < 1e-12 && (c[0].1 - DVec2::X).length() < 1e-12);
        // Near the lower-left corner: both walls, pushing away from them.
        let (lo, _) = w.scenario.arena.corners();
        let c = w.contacts(lo + DVec2::splat(r + 0.05));
        assert_eq!(c.len(), 2, "{c:?}");
        assert!(
            c.iter()
                .any(|(d, a)| (d - 0.05).abs() < 1e-12 && *a == DVec2::X)
        );
        assert!(
            c.iter()
                .any(|(d, a)| (d - 0.05).abs() < 1e-12 && *a == DVec2::Y)
        );
    }

    #[test]
    fn proximity_points_lie_on_the_surface_within_reach() {
        let mut w = world_with_circle(DVec2::new(1.2, 1.7), 0.2);
        let reach = w.scenario.robot_radius + GUARD_RANGE_M;
        w.robots[0].position = DVec2::new(1.2 + 0.2 + 0.1, 1.7);
        let pts = w.proximity_points();
        assert!(!pts.is_empty());
        for q in &pts {
            assert!((q.distance(DVec2::new(1.2, 1.7)) - 0.2).abs() < 1e-3, "{q}");
            assert!(q.distance(w.robots[0].position) <= reach + 1e-12);
        }
        // Far from every robot: nothing.
        for r in &mut w.robots {
            r.position = DVec2::new(0.3, 0.3);
        }
        assert!(w.proximity_points().is_empty());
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
