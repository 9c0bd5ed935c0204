//! Escaping a closing gap: a robot that a moving obstacle approaches steps straight away from
//! it ([`World::evasion_velocity`]) unless that way is shut, by a still obstacle, an arena
//! wall or a second moving obstacle. Then stepping away only presses it into the other
//! surface, the guard stops it, and the gap closes on it. A pinned robot instead takes the
//! direction that keeps the most clearance a little ahead in time (along the wall, out of the
//! closing gap's open end). So does a robot squeezed between two surfaces closing from opposite
//! sides, whose pushes away from each cancel: it would stand still while the gap closes.

use super::world::{GUARD_RANGE_M, World};
use glam::DVec2;

/// How far ahead a pinned robot looks (s).
pub const ESCAPE_HORIZON_S: f64 = 2.0;
/// Directions a pinned robot considers, evenly spaced round the circle.
const ESCAPE_DIRECTIONS: usize = 32;
/// A new direction replaces the plain evasion only when it keeps this much more clearance (m).
const ESCAPE_GAIN_M: f64 = 0.005;

impl World {
    /// Clearance (m) of a robot body at `p` from every obstacle and arena wall `ahead_s` from
    /// now, each moving obstacle carried on at its present velocity (its turn neglected, it
    /// is brief at these horizons) and the still ones where they are.
    pub fn predicted_clearance(&self, p: DVec2, ahead_s: f64) -> f64 {
        let r = self.scenario.robot_radius;
        let mut least = f64::INFINITY;
        for (k, o) in self.scenario.obstacles.iter().enumerate() {
            // In the obstacle's frame the robot moves back by the obstacle's travel.
            let travel = self
                .obstacle_motion(k)
                .map_or(DVec2::ZERO, |m| m.velocity_mps * ahead_s);
            least = least.min(o.shape().signed_distance(p - travel) - r);
        }
        let (lo, hi) = self.scenario.arena.corners();
        let walls = (p - lo).min(hi - p).min_element() - r;
        least.min(walls)
    }

    /// The evasive velocity `evade` (m/s) for a robot at `p` that can move at
    /// `max_speed_mps`, unchanged when following it keeps the robot more than
    /// [`GUARD_RANGE_M`] clear over [`ESCAPE_HORIZON_S`]; otherwise, where another direction
    /// keeps clearly more clearance, that direction at full speed (the robot is pinned and
    /// must get out of the gap before it closes). Zero stays zero.
    pub fn unpinned_evasion(&self, p: DVec2, evade: DVec2, max_speed_mps: f64) -> DVec2 {
        let Some(dir) = evade.try_normalize() else {
            return evade;
        };
        let keep = self.escape_score(p, dir, max_speed_mps);
        if keep >= GUARD_RANGE_M {
            return evade;
        }
        self.best_escape(p, dir, keep, evade, max_speed_mps)
    }

    /// The way out for a robot at `p` squeezed between surfaces that close from opposite sides
    /// (their pushes `evade` all but cancel): whichever direction keeps the most clearance over
    /// [`ESCAPE_HORIZON_S`], at full speed, since the gap closes at the surfaces' summed speed.
    pub fn squeeze_escape(&self, p: DVec2, evade: DVec2, max_speed_mps: f64) -> DVec2 {
        let dir = evade.try_normalize().unwrap_or(DVec2::X);
        let keep = self.escape_score(p, dir, max_speed_mps);
        let out = self.best_escape(p, dir, keep, evade, max_speed_mps);
        if out == evade {
            dir * max_speed_mps
        } else {
            out
        }
    }

    /// Worst predicted clearance (m) on the way from `p` along unit `d` at `max_speed_mps`,
    /// half-way and at the end of [`ESCAPE_HORIZON_S`]: a way counts by its worst point, so a
    /// direction that passes through a surface to open space beyond does not win.
    fn escape_score(&self, p: DVec2, d: DVec2, max_speed_mps: f64) -> f64 {
        let reach_m = max_speed_mps * ESCAPE_HORIZON_S;
        let half = self.predicted_clearance(p + d * reach_m * 0.5, ESCAPE_HORIZON_S * 0.5);
        let end = self.predicted_clearance(p + d * reach_m, ESCAPE_HORIZON_S);
        half.min(end)
    }

    /// The best of [`ESCAPE_DIRECTIONS`] at full speed where it keeps clearly more clearance
    /// than `keep` (that of `dir`), else `evade`.
    fn best_escape(
        &self,
        p: DVec2,
        dir: DVec2,
        keep: f64,
        evade: DVec2,
        max_speed_mps: f64,
    ) -> DVec2 {
        let score = |d: DVec2| self.escape_score(p, d, max_speed_mps);
        let (best_dir, best) = (0..ESCAPE_DIRECTIONS)
            .map(|k| DVec2::from_angle(k as f64 * std::f64::consts::TAU / ESCAPE_DIRECTIONS as f64))
            .map(|d| (d, score(d)))
            .fold((dir, keep), |acc, c| if c.1 > acc.1 { c } else { acc });
        if best > keep + ESCAPE_GAIN_M {
            best_dir * max_speed_mps.max(evade.length())
        } else {
            evade
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::P2;
    use crate::sim::motion::MotionSpec;
    use crate::sim::scenario::{CircleSpec, ObstacleSpec, ShapeSpec};
    use crate::sim::world::World;
    use glam::DVec2;

    /// An open arena with one circle of radius 0.2 at `center` moving at `velocity`.
    fn world_with_mover(center: DVec2, velocity: DVec2) -> World {
        let mut sc = crate::sim::presets::preset("paper-fig4").expect("preset");
        let mut o = ObstacleSpec::from(ShapeSpec::Circle(CircleSpec {
            center: P2(center),
            radius: 0.2,
        }));
        o.motion = Some(MotionSpec {
            velocity: Some(P2(velocity)),
            ..MotionSpec::default()
        });
        sc.obstacles = vec![o];
        World::new(sc)
    }

    #[test]
    fn a_robot_pinned_against_a_wall_escapes_along_it() {
        // The circle comes at the robot straight from the right; the arena's left wall is
        // just behind the robot.
        let (lo, _) = World::new(crate::sim::presets::preset("paper-fig4").expect("preset"))
            .scenario
            .arena
            .corners();
        let p = DVec2::new(lo.x + 0.065 + 0.01, 2.0);
        let w = world_with_mover(
            DVec2::new(p.x + 0.065 + 0.2 + 0.08, 2.0),
            DVec2::new(-0.02, 0.0),
        );
        let evade = w.evasion_velocity(p);
        assert!(
            evade.x < 0.0,
            "the plain evasion points into the wall: {evade}"
        );
        let out = w.unpinned_evasion(p, evade, 0.05);
        assert!(
            out.y.abs() > 0.9 * out.length(),
            "it runs along the wall: {out}"
        );
        assert!((out.length() - 0.05).abs() < 1e-12, "at full speed: {out}");
        // Following it keeps more clearance than stepping into the wall.
        let ahead = |v: DVec2| w.predicted_clearance(p + v.normalize() * 0.1, 2.0);
        assert!(ahead(out) > ahead(evade) + 0.02);
    }

    #[test]
    fn a_robot_squeezed_between_two_movers_leaves_the_gap_at_full_speed() {
        // Two discs close on the robot from left and right: their pushes cancel.
        let p = DVec2::new(1.2, 2.0);
        let mut w = world_with_mover(
            DVec2::new(p.x + 0.065 + 0.2 + 0.05, 2.0),
            DVec2::new(-0.0175, 0.0),
        );
        let mut left = w.scenario.obstacles[0].clone();
        left.outline = ShapeSpec::Circle(CircleSpec {
            center: P2(DVec2::new(p.x - 0.065 - 0.2 - 0.05, 2.0)),
            radius: 0.2,
        });
        left.motion = Some(MotionSpec {
            velocity: Some(P2(DVec2::new(0.0175, 0.0))),
            ..MotionSpec::default()
        });
        w.scenario.obstacles.push(left);
        let w = World::new(w.scenario);
        let evade = w.evasion_velocity(p);
        assert!(evade.length() < 1e-9, "the pushes cancel: {evade}");
        // The plain evasion would leave it standing while the gap closes at 35 mm/s.
        assert!(w.unpinned_evasion(p, evade, 0.05).length() < 1e-9);
        let out = w.squeeze_escape(p, evade, 0.05);
        assert!((out.length() - 0.05).abs() < 1e-12, "at full speed: {out}");
        assert!(out.y.abs() > 0.9 * out.length(), "along the gap: {out}");
        // The simulation's evasions find the squeeze (the robots start elsewhere, so place
        // one robot there).
        let mut sc = w.scenario.clone();
        sc.robots.truncate(1);
        sc.robots[0].position = p;
        let v = World::new(sc).evasion_velocities()[0];
        assert!(
            (v.length() - 0.05).abs() < 1e-12 && v.y.abs() > 0.9 * v.length(),
            "{v}"
        );
    }

    #[test]
    fn a_robot_with_room_behind_it_keeps_the_plain_evasion() {
        let p = DVec2::new(1.2, 2.0);
        let w = world_with_mover(
            DVec2::new(1.2 + 0.065 + 0.2 + 0.08, 2.0),
            DVec2::new(-0.02, 0.0),
        );
        let evade = w.evasion_velocity(p);
        assert!(evade.x < 0.0);
        assert_eq!(w.unpinned_evasion(p, evade, 0.05), evade);
        assert_eq!(w.unpinned_evasion(p, DVec2::ZERO, 0.05), DVec2::ZERO);
    }

    #[test]
    fn the_prediction_carries_moving_obstacles_on() {
        let w = world_with_mover(DVec2::new(1.0, 2.0), DVec2::new(0.1, 0.0));
        let p = DVec2::new(1.6, 2.0);
        let now = w.predicted_clearance(p, 0.0);
        let later = w.predicted_clearance(p, 2.0);
        assert!((now - (0.6 - 0.2 - 0.065)).abs() < 1e-9, "{now}");
        assert!((later - (now - 0.2)).abs() < 1e-9, "{later}");
    }
}
