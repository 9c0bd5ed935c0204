//! Evasion: a robot steps aside from a moving surface it senses approaching, and passes the
//! push on to the robots in its way ([`evasion_velocities`]). Stepping straight away fails
//! when that way is shut, by a still obstacle, an arena wall or a second moving obstacle:
//! stepping away only presses the robot into the other surface, the guard stops it, and the
//! gap closes on it. A pinned robot instead takes the direction that keeps the most clearance
//! a little ahead in time (along the wall, out of the closing gap's open end,
//! [`unpinned_evasion`]). So does a robot squeezed between two surfaces closing from opposite
//! sides, whose pushes away from each cancel ([`squeeze_escape`]): it would stand still while
//! the gap closes.

use super::World;
use crate::sensor::guard::GUARD_RANGE_M;
use glam::DVec2;

/// Range within which a robot steps aside from an approaching moving surface (m): in full
/// inside [`GUARD_RANGE_M`], fading to nothing here.
pub const EVASION_RANGE_M: f64 = 0.2;
/// A robot whose evasive pushes sum to less than this fraction of their summed speeds is
/// squeezed between surfaces closing from opposite sides.
pub const SQUEEZED_BELOW: f64 = 0.5;
/// How far ahead a pinned robot looks (s).
pub const ESCAPE_HORIZON_S: f64 = 2.0;
/// Directions a pinned robot considers, evenly spaced round the circle.
const ESCAPE_DIRECTIONS: usize = 32;
/// A new direction replaces the plain evasion only when it keeps this much more clearance (m).
const ESCAPE_GAIN_M: f64 = 0.005;

/// The velocity (m/s) with which a robot body at `p` in `world` must move to keep clear of the
/// moving obstacles that it senses approaching: for each surface within [`EVASION_RANGE_M`]
/// that moves toward the robot, that approach speed along the surface's outward normal, from
/// none at the evasion range through the full speed at [`GUARD_RANGE_M`] to twice it at
/// contact (zero in a still world). The step takes it from [`evasion_velocities`], which
/// passes it on between robots.
#[cfg(test)]
fn evasion_velocity(world: &World, p: DVec2) -> DVec2 {
    evasion_pushes(world, p).0
}

/// [`evasion_velocity`] and the summed speed of the pushes it adds up: pushes from opposite
/// sides (two movers closing a gap on the robot) cancel in the sum but not here.
fn evasion_pushes(world: &World, p: DVec2) -> (DVec2, f64) {
    let r = world.scenario.robot_radius;
    let mut out = DVec2::ZERO;
    let mut pushes_mps = 0.0;
    for (k, o) in world.scenario.obstacles.iter().enumerate() {
        let Some(motion) = world.obstacle_motion(k) else {
            continue;
        };
        let (closest, dist) = o.shape().nearest_surface(p);
        let clearance = dist - r;
        if clearance >= EVASION_RANGE_M {
            continue;
        }
        let away = (p - closest).normalize_or_zero() * dist.signum();
        let approach = motion.wall_velocity(closest).dot(away);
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

/// Every robot's evasive velocity in `world` (m/s): its own ([`evasion_velocity`]), passed on
/// to the robots in its way: a robot within [`GUARD_RANGE_M`] of one that evades toward it
/// evades as well, so a moving obstacle pushes a group aside instead of pinning one robot
/// against the next. A robot pinned against another surface escapes along it instead
/// ([`unpinned_evasion`]), a squeezed one out of the gap ([`squeeze_escape`]). Zero in a
/// still world.
pub fn evasion_velocities(world: &World) -> Vec<DVec2> {
    let robots = &world.robots;
    let pushes: Vec<(DVec2, f64)> = robots
        .iter()
        .map(|r| evasion_pushes(world, r.position))
        .collect();
    // Squeezed: pushes from opposite sides all but cancel.
    let squeezed: Vec<bool> = pushes
        .iter()
        .map(|(v, speed)| *speed > 0.0 && v.length() < SQUEEZED_BELOW * speed)
        .collect();
    let mut out: Vec<DVec2> = pushes.iter().map(|p| p.0).collect();
    let two_radii = 2.0 * world.scenario.robot_radius;
    // A push crosses at most a few robots of a formation.
    for _ in 0..3 {
        let before = out.clone();
        for (i, ri) in robots.iter().enumerate() {
            for (j, rj) in robots.iter().enumerate() {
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
    let max_speed = world.scenario.control.max_speed;
    robots
        .iter()
        .zip(out)
        .zip(squeezed)
        .map(|((r, e), squeezed)| {
            if squeezed {
                squeeze_escape(world, r.position, e, max_speed)
            } else {
                unpinned_evasion(world, r.position, e, max_speed)
            }
        })
        .collect()
}

/// Clearance (m) of a robot body at `p` from every obstacle and arena wall of `world`
/// `ahead_s` from now, each moving obstacle carried on at its present velocity (its turn
/// neglected, it is brief at these horizons) and the still ones where they are.
pub fn predicted_clearance(world: &World, p: DVec2, ahead_s: f64) -> f64 {
    let r = world.scenario.robot_radius;
    let mut least = f64::INFINITY;
    for (k, o) in world.scenario.obstacles.iter().enumerate() {
        // In the obstacle's frame the robot moves back by the obstacle's travel.
        let travel = world
            .obstacle_motion(k)
            .map_or(DVec2::ZERO, |m| m.velocity_mps * ahead_s);
        least = least.min(o.shape().signed_distance(p - travel) - r);
    }
    let (lo, hi) = world.scenario.arena.corners();
    let walls = (p - lo).min(hi - p).min_element() - r;
    least.min(walls)
}

/// Least clearance (m) of a robot body at `p` from the moving obstacles of `world`, now and
/// `ahead_s` from now (each carried on at its present velocity, as in
/// [`predicted_clearance`]); infinite where none moves.
pub fn mover_clearance(world: &World, p: DVec2, ahead_s: f64) -> f64 {
    let r = world.scenario.robot_radius;
    world
        .scenario
        .obstacles
        .iter()
        .enumerate()
        .filter_map(|(k, o)| {
            let travel = world.obstacle_motion(k)?.velocity_mps * ahead_s;
            let shape = o.shape();
            Some(
                shape
                    .signed_distance(p)
                    .min(shape.signed_distance(p - travel))
                    - r,
            )
        })
        .fold(f64::INFINITY, f64::min)
}

/// The evasive velocity `evade` (m/s) for a robot at `p` that can move at `max_speed_mps`,
/// unchanged when following it keeps the robot more than [`GUARD_RANGE_M`] clear over
/// [`ESCAPE_HORIZON_S`]; otherwise, where another direction keeps clearly more clearance,
/// that direction at full speed (the robot is pinned and must get out of the gap before it
/// closes). Zero stays zero.
pub fn unpinned_evasion(world: &World, p: DVec2, evade: DVec2, max_speed_mps: f64) -> DVec2 {
    let Some(dir) = evade.try_normalize() else {
        return evade;
    };
    let keep = escape_score(world, p, dir, max_speed_mps);
    if keep >= GUARD_RANGE_M {
        return evade;
    }
    best_escape(world, p, dir, keep, evade, max_speed_mps)
}

/// The way out for a robot at `p` squeezed between surfaces that close from opposite sides
/// (their pushes `evade` all but cancel): whichever direction keeps the most clearance over
/// [`ESCAPE_HORIZON_S`], at full speed, since the gap closes at the surfaces' summed speed.
pub fn squeeze_escape(world: &World, p: DVec2, evade: DVec2, max_speed_mps: f64) -> DVec2 {
    let dir = evade.try_normalize().unwrap_or(DVec2::X);
    let keep = escape_score(world, p, dir, max_speed_mps);
    let out = best_escape(world, p, dir, keep, evade, max_speed_mps);
    if out == evade {
        dir * max_speed_mps
    } else {
        out
    }
}

/// Worst predicted clearance (m) on the way from `p` along unit `d` at `max_speed_mps`,
/// half-way and at the end of [`ESCAPE_HORIZON_S`]: a way counts by its worst point, so a
/// direction that passes through a surface to open space beyond does not win.
fn escape_score(world: &World, p: DVec2, d: DVec2, max_speed_mps: f64) -> f64 {
    let reach_m = max_speed_mps * ESCAPE_HORIZON_S;
    let half = predicted_clearance(world, p + d * reach_m * 0.5, ESCAPE_HORIZON_S * 0.5);
    let end = predicted_clearance(world, p + d * reach_m, ESCAPE_HORIZON_S);
    half.min(end)
}

/// The best of [`ESCAPE_DIRECTIONS`] at full speed where it keeps clearly more clearance than
/// `keep` (that of `dir`), else `evade`.
fn best_escape(
    world: &World,
    p: DVec2,
    dir: DVec2,
    keep: f64,
    evade: DVec2,
    max_speed_mps: f64,
) -> DVec2 {
    let score = |d: DVec2| escape_score(world, p, d, max_speed_mps);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P2;
    use crate::sim::scenario::{CircleSpec, MotionSpec, ObstacleSpec, ShapeSpec};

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
    fn mover_clearance_counts_movers_now_and_ahead_and_nothing_else() {
        let r = 0.065;
        let p = DVec2::new(1.2, 2.0);
        // A disc 1 m to the right, its surface 0.8 m from p: 0.735 m of clearance now.
        let now = 1.0 - 0.2 - r;
        let coming = world_with_mover(DVec2::new(2.2, 2.0), DVec2::new(-0.1, 0.0));
        // In 4 s it has come 0.4 m closer; in 10 s its centre would be at p.
        assert!((mover_clearance(&coming, p, 4.0) - (now - 0.4)).abs() < 1e-9);
        assert!((mover_clearance(&coming, p, 10.0) - (-0.2 - r)).abs() < 1e-9);
        // Moving away, the clearance is today's.
        let leaving = world_with_mover(DVec2::new(2.2, 2.0), DVec2::new(0.1, 0.0));
        assert!((mover_clearance(&leaving, p, 4.0) - now).abs() < 1e-9);
        // A still disc, however near, and the arena walls are not movers.
        let mut still = leaving.scenario.clone();
        still.obstacles[0].motion = None;
        still.obstacles[0].outline = ShapeSpec::Circle(CircleSpec {
            center: P2(DVec2::new(1.5, 2.0)),
            radius: 0.2,
        });
        assert_eq!(mover_clearance(&World::new(still), p, 4.0), f64::INFINITY);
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
        let evade = evasion_velocity(&w, p);
        assert!(
            evade.x < 0.0,
            "the plain evasion points into the wall: {evade}"
        );
        let out = unpinned_evasion(&w, p, evade, 0.05);
        assert!(
            out.y.abs() > 0.9 * out.length(),
            "it runs along the wall: {out}"
        );
        assert!((out.length() - 0.05).abs() < 1e-12, "at full speed: {out}");
        // Following it keeps more clearance than stepping into the wall.
        let ahead = |v: DVec2| predicted_clearance(&w, p + v.normalize() * 0.1, 2.0);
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
        let evade = evasion_velocity(&w, p);
        assert!(evade.length() < 1e-9, "the pushes cancel: {evade}");
        // The plain evasion would leave it standing while the gap closes at 35 mm/s.
        assert!(unpinned_evasion(&w, p, evade, 0.05).length() < 1e-9);
        let out = squeeze_escape(&w, p, evade, 0.05);
        assert!((out.length() - 0.05).abs() < 1e-12, "at full speed: {out}");
        assert!(out.y.abs() > 0.9 * out.length(), "along the gap: {out}");
        // The simulation's evasions find the squeeze (the robots start elsewhere, so place
        // one robot there).
        let mut sc = w.scenario.clone();
        sc.robots.truncate(1);
        sc.robots[0].position = p;
        let v = evasion_velocities(&World::new(sc))[0];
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
        let evade = evasion_velocity(&w, p);
        assert!(evade.x < 0.0);
        assert_eq!(unpinned_evasion(&w, p, evade, 0.05), evade);
        assert_eq!(unpinned_evasion(&w, p, DVec2::ZERO, 0.05), DVec2::ZERO);
    }

    #[test]
    fn the_prediction_carries_moving_obstacles_on() {
        let w = world_with_mover(DVec2::new(1.0, 2.0), DVec2::new(0.1, 0.0));
        let p = DVec2::new(1.6, 2.0);
        let now = predicted_clearance(&w, p, 0.0);
        let later = predicted_clearance(&w, p, 2.0);
        assert!((now - (0.6 - 0.2 - 0.065)).abs() < 1e-9, "{now}");
        assert!((later - (now - 0.2)).abs() < 1e-9, "{later}");
    }
}
