//! Giving obstacles a motion and resizing the formation from a viewer: a fling (an obstacle
//! dragged with Shift and let go keeps moving at the pointer's speed), a motion set outright
//! (velocity and spin), and a wedge formation of another size ([`crate::sim::wedge`]).
//!
//! The demo runs the simulation several times faster than wall time, and a hand moves an
//! obstacle across the arena in a fraction of a second, so a fling's velocity is the
//! pointer's over the last [`FLING_WINDOW_MS`] times [`FLING_GAIN`], at most
//! [`FLING_MAX_SPEED_MPS`] (the robots' top speed in the presets: faster obstacles run them
//! down). A fling slower than [`FLING_STOP_MPS`] stops the obstacle.

use super::{DragTarget, Session};
use crate::error::{Error, Result};
use crate::geometry::P2;
use crate::sim::scenario::{MAX_OBSTACLE_SPEED_MPS, MotionSpec};
use crate::sim::wedge;
use glam::DVec2;

/// How far back a fling measures the pointer's velocity (ms).
pub const FLING_WINDOW_MS: f64 = 150.0;
/// Obstacle speed per unit of pointer speed (both in m/s).
pub const FLING_GAIN: f64 = 0.1;
/// Fastest motion a fling gives (m/s).
pub const FLING_MAX_SPEED_MPS: f64 = 0.05;
/// A fling slower than this (after the gain) stops the obstacle (m/s).
pub const FLING_STOP_MPS: f64 = 0.005;
/// Most robots the formation-size control builds.
pub const MAX_FORMATION_SIZE: usize = 9;
/// Least gap between two robot bodies of a rebuilt formation (m).
pub const MIN_BODY_GAP_M: f64 = 0.1;
/// Leader-to-row-1 length of a rebuilt formation without a `0-1` side (m, the paper's).
pub const DEFAULT_LEG_M: f64 = 0.35;
/// Spacing across a row of a rebuilt formation without a `1-2` side (m, the paper's).
pub const DEFAULT_SIDE_M: f64 = 0.30;

/// Margin between a rebuilt formation's bodies and the arena walls (m).
pub const WALL_MARGIN_M: f64 = 0.02;

/// The least distance `t >= 0` to move every point of `points` along `ahead` so that all lie
/// inside `lo..=hi`; `None` when no such move exists.
fn fit_forward(points: &[DVec2], ahead: DVec2, lo: DVec2, hi: DVec2) -> Option<f64> {
    let (mut from, mut to) = (0.0_f64, f64::INFINITY);
    for p in points {
        for (x, a, l, h) in [(p.x, ahead.x, lo.x, hi.x), (p.y, ahead.y, lo.y, hi.y)] {
            if a.abs() < 1e-12 {
                if x < l || x > h {
                    return None;
                }
            } else {
                let (t0, t1) = ((l - x) / a, (h - x) / a);
                from = from.max(t0.min(t1));
                to = to.min(t0.max(t1));
            }
        }
    }
    (from <= to).then_some(from)
}

/// The velocity (m/s, before the gain) of a pointer released at `t_up_ms` that passed through
/// `samples` (`(wall ms, point)`, oldest first): from the oldest sample of the last
/// [`FLING_WINDOW_MS`] (or, when the pointer reported only once in that time, the sample
/// before) to the newest. Zero when the pointer rested longer than that before the release.
pub fn pointer_velocity(samples: &[(f64, DVec2)], t_up_ms: f64) -> DVec2 {
    let Some(&(t_last, p_last)) = samples.last() else {
        return DVec2::ZERO;
    };
    if t_up_ms - t_last > FLING_WINDOW_MS {
        return DVec2::ZERO;
    }
    let first = samples
        .iter()
        .position(|(t, _)| t_up_ms - t <= FLING_WINDOW_MS)
        .unwrap_or(samples.len() - 1);
    let first = if first + 1 == samples.len() {
        first.saturating_sub(1)
    } else {
        first
    };
    let (t0, p0) = samples[first];
    if t_last - t0 > 1.0 {
        (p_last - p0) / ((t_last - t0) / 1e3)
    } else {
        DVec2::ZERO
    }
}

/// The obstacle velocity (m/s) a fling at pointer velocity `pointer` gives: scaled by
/// [`FLING_GAIN`] and clamped to [`FLING_MAX_SPEED_MPS`]; `None` below [`FLING_STOP_MPS`].
pub fn fling_velocity(pointer: DVec2) -> Option<DVec2> {
    let v =
        (pointer * FLING_GAIN).clamp_length_max(FLING_MAX_SPEED_MPS.min(MAX_OBSTACLE_SPEED_MPS));
    (v.is_finite() && v.length() >= FLING_STOP_MPS).then_some(v)
}

impl Session {
    /// Start a fling at `p` at wall time `t_ms`: a drag as [`Session::begin_drag`] whose
    /// release sets a picked obstacle's motion ([`Session::end_drag_at`]).
    pub fn begin_fling(&mut self, p: DVec2, t_ms: f64) -> bool {
        if !self.begin_drag(p) {
            return false;
        }
        if let Some(d) = &mut self.drag
            && matches!(d.what, DragTarget::Obstacle(_))
        {
            d.samples = Some(vec![(t_ms, p)]);
        }
        true
    }

    /// [`Session::drag_to`], remembering where the pointer was at `t_ms` for a fling.
    pub fn drag_to_at(&mut self, p: DVec2, t_ms: f64) -> Result<()> {
        if let Some(samples) = self.drag.as_mut().and_then(|d| d.samples.as_mut()) {
            samples.push((t_ms, p));
            let stale = samples
                .iter()
                .filter(|(t, _)| t_ms - t > FLING_WINDOW_MS)
                .count();
            // Keep one sample from before the window: the start of a slow page's last interval.
            samples.drain(..stale.saturating_sub(1));
        }
        self.drag_to(p)
    }

    /// End the drag at `t_ms`. A fling gives its obstacle the motion of
    /// [`fling_velocity`] (keeping any spin), or stops it when slow; returns whether it did.
    pub fn end_drag_at(&mut self, t_ms: f64) -> Result<bool> {
        let Some(drag) = self.drag.take() else {
            return Ok(false);
        };
        let (DragTarget::Obstacle(k), Some(samples)) = (drag.what, drag.samples) else {
            return Ok(false);
        };
        let spin = self.obstacle(k)?.motion.map_or(0.0, |m| m.angular_velocity);
        let motion = fling_velocity(pointer_velocity(&samples, t_ms)).map(|v| MotionSpec {
            velocity: Some(P2(v)),
            angular_velocity: spin,
            ..MotionSpec::default()
        });
        self.set_motion(k, motion)?;
        Ok(true)
    }

    /// Give obstacle `k` `motion` (`None`: it stands still) as the run goes on (the planner
    /// switches to moving walls and tracking when the first obstacle moves). The scenario rules
    /// check it; a refused motion leaves the world as it was.
    pub fn set_motion(&mut self, k: usize, motion: Option<MotionSpec>) -> Result<()> {
        let mut o = self.obstacle(k)?;
        o.motion = motion;
        self.sim.set_obstacle(k, o)?;
        self.selected = Some(k);
        self.refresh();
        Ok(())
    }

    /// Move obstacle `k` at constant `velocity` (m/s) spinning at `angular_velocity` (rad/s);
    /// both zero stops it.
    pub fn set_velocity(&mut self, k: usize, velocity: DVec2, angular_velocity: f64) -> Result<()> {
        if !velocity.is_finite() || !angular_velocity.is_finite() {
            return Err(Error::scenario(
                format!("obstacles[{k}].motion"),
                "velocity and spin must be numbers",
            ));
        }
        let motion = (velocity != DVec2::ZERO || angular_velocity != 0.0).then(|| MotionSpec {
            velocity: (velocity != DVec2::ZERO).then_some(P2(velocity)),
            angular_velocity,
            ..MotionSpec::default()
        });
        self.set_motion(k, motion)
    }

    /// Rebuild the robots as a wedge of `n` (1 to [`MAX_FORMATION_SIZE`]) behind the leader's
    /// start pose, keeping the `0-1` side as the leg and the `1-2` side as the row spacing,
    /// and restart. Where the rows behind would leave the arena, the whole wedge moves forward
    /// along the leader's heading just enough to fit (with [`WALL_MARGIN_M`]). A wedge that
    /// does not fit the arena, overlaps an obstacle or puts robots closer than
    /// [`MIN_BODY_GAP_M`] is refused and nothing changes.
    pub fn set_formation_size(&mut self, n: usize) -> Result<()> {
        if !(1..=MAX_FORMATION_SIZE).contains(&n) {
            return Err(Error::InvalidArgument(format!(
                "the formation has 1 to {MAX_FORMATION_SIZE} robots, not {n}"
            )));
        }
        let mut sc = self.current_scenario();
        let side_of = |i: usize, j: usize| {
            sc.formation
                .distances
                .iter()
                .find(|t| (t.0, t.1) == (i, j) || (t.0, t.1) == (j, i))
                .map(|t| t.2)
        };
        let leg = side_of(0, 1).unwrap_or(DEFAULT_LEG_M);
        let side = side_of(1, 2).unwrap_or(DEFAULT_SIDE_M);
        let leader = *sc
            .robots
            .first()
            .ok_or_else(|| Error::InvalidArgument("the scenario has no leader".into()))?;
        let mut w = wedge::wedge(n, leader, leg, side)?;
        let radius = sc.robot_radius;
        let (lo, hi) = sc.arena.corners();
        let inset = DVec2::splat(radius + WALL_MARGIN_M);
        let ahead = DVec2::from_angle(leader.theta);
        let points: Vec<DVec2> = w.poses.iter().map(|p| p.position).collect();
        let shift = fit_forward(&points, ahead, lo + inset, hi - inset).ok_or_else(|| {
            Error::InvalidArgument(format!("a wedge of {n} robots does not fit in the arena"))
        })?;
        for p in &mut w.poses {
            p.position += ahead * shift;
        }
        for (i, a) in w.poses.iter().enumerate() {
            for b in &w.poses[i + 1..] {
                if a.position.distance(b.position) - 2.0 * radius < MIN_BODY_GAP_M - 1e-9 {
                    return Err(Error::InvalidArgument(format!(
                        "a wedge with sides {leg} m and {side} m puts robots closer than \
                         {MIN_BODY_GAP_M} m"
                    )));
                }
            }
        }
        sc.robots = w.poses;
        sc.formation.distances = w.distances;
        sc.formation.gains = w.gains;
        let selected = self.selected;
        self.load(sc).map_err(|e| {
            Error::InvalidArgument(format!("a wedge of {n} robots does not fit here: {e}"))
        })?;
        self.selected = selected;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::{Action, Outcome};
    use crate::sim::presets;

    fn session(name: &str) -> Session {
        Session::new(presets::preset(name).expect("preset"), None).expect("valid")
    }

    fn velocity_of(s: &Session, k: usize) -> Option<DVec2> {
        s.sim.scenario().obstacles[k]
            .motion
            .as_ref()
            .and_then(|m| m.velocity)
            .map(|v| v.0)
    }

    #[test]
    fn the_pointer_velocity_is_that_of_the_last_150_ms() {
        let p = |x: f64| DVec2::new(x, 0.0);
        // Slow at first, then 0.1 m in 100 ms: 1 m/s.
        let samples = [
            (0.0, p(0.0)),
            (400.0, p(0.01)),
            (500.0, p(0.02)),
            (600.0, p(0.12)),
        ];
        let v = pointer_velocity(&samples, 610.0);
        assert!((v - DVec2::new(1.0, 0.0)).length() < 1e-9, "{v}");
        // A pointer that rested before the release has no velocity.
        assert_eq!(pointer_velocity(&samples, 900.0), DVec2::ZERO);
        assert_eq!(pointer_velocity(&[], 0.0), DVec2::ZERO);
        // A pointer that reports seldom (a slow page): the last interval counts.
        let sparse = [(0.0, p(0.0)), (300.0, p(0.3))];
        let v = pointer_velocity(&sparse, 310.0);
        assert!((v - DVec2::new(1.0, 0.0)).length() < 1e-9, "{v}");
        assert_eq!(pointer_velocity(&sparse[1..], 310.0), DVec2::ZERO);
        // Gain, clamp and stop threshold.
        let slow = fling_velocity(DVec2::new(0.2, 0.0)).expect("moves");
        assert!((slow - DVec2::new(0.02, 0.0)).length() < 1e-12);
        let fast = fling_velocity(DVec2::new(30.0, -40.0)).expect("moves");
        assert!((fast.length() - FLING_MAX_SPEED_MPS).abs() < 1e-12);
        assert!((fast.normalize() - DVec2::new(0.6, -0.8)).length() < 1e-12);
        assert_eq!(fling_velocity(DVec2::new(0.01, 0.0)), None);
        assert_eq!(fling_velocity(DVec2::NAN), None);
    }

    #[test]
    fn a_fling_sets_the_motion_and_a_slow_one_stops_it() {
        let mut s = session("paper-fig4");
        for _ in 0..5 {
            s.sim.step().expect("step");
        }
        let c = s.obstacle_center(1).expect("obstacle 1");
        let fling = |s: &mut Session, to: DVec2, dt_ms: f64| {
            assert_eq!(
                s.apply(Action::FlingDown { at: c, t_ms: 0.0 })
                    .expect("down"),
                Outcome::Done
            );
            s.apply(Action::PointerMoveAt {
                at: c + (to - c) * 0.5,
                t_ms: dt_ms * 0.5,
            })
            .expect("move");
            s.apply(Action::PointerMoveAt {
                at: to,
                t_ms: dt_ms,
            })
            .expect("move");
            s.apply(Action::PointerUpAt { t_ms: dt_ms + 5.0 })
                .expect("up")
        };
        // 0.2 m left in 100 ms: 2 m/s of pointer, clamped to the demo's maximum.
        let to = c + DVec2::new(-0.2, 0.0);
        assert_eq!(fling(&mut s, to, 100.0), Outcome::Edited);
        let v = velocity_of(&s, 1).expect("moving");
        assert!(
            (v - DVec2::new(-FLING_MAX_SPEED_MPS, 0.0)).length() < 1e-9,
            "{v}"
        );
        assert_eq!(s.selected, Some(1));
        // The obstacle moves as the run goes on.
        let before = s.obstacle_center(1).expect("obstacle 1");
        for _ in 0..10 {
            s.sim.step().expect("step");
        }
        assert!(s.obstacle_center(1).expect("obstacle 1").x < before.x - 0.01);
        // A slow fling stops it.
        let c2 = s.obstacle_center(1).expect("obstacle 1");
        s.apply(Action::FlingDown { at: c2, t_ms: 0.0 })
            .expect("down");
        s.apply(Action::PointerMoveAt {
            at: c2 + DVec2::new(0.001, 0.0),
            t_ms: 100.0,
        })
        .expect("move");
        s.apply(Action::PointerUpAt { t_ms: 110.0 }).expect("up");
        assert_eq!(s.sim.scenario().obstacles[1].motion, None);
        // A plain drag leaves the motion alone; a motion never restarts the run.
        let t = s.sim.time_s();
        s.set_velocity(1, DVec2::new(0.0, 0.01), 0.0)
            .expect("valid");
        assert!(t > 0.0 && s.sim.time_s() == t);
        let c3 = s.obstacle_center(1).expect("obstacle 1");
        s.apply(Action::PointerDown(c3)).expect("down");
        s.apply(Action::PointerMoveAt {
            at: c3 + DVec2::new(0.1, 0.0),
            t_ms: 10.0,
        })
        .expect("move");
        assert_eq!(
            s.apply(Action::PointerUpAt { t_ms: 20.0 }).expect("up"),
            Outcome::Done
        );
        assert_eq!(velocity_of(&s, 1), Some(DVec2::new(0.0, 0.01)));
    }

    #[test]
    fn motion_edits_stop_and_refusals_keep_the_world() {
        let mut s = session("paper-fig4");
        assert_eq!(
            s.apply(Action::StopSelected).expect("nothing selected"),
            Outcome::Ignored
        );
        s.selected = Some(0);
        let edit = Action::SetSelectedMotion {
            velocity: DVec2::new(0.01, 0.02),
            angular_velocity: 0.1,
        };
        assert_eq!(s.apply(edit).expect("valid"), Outcome::Edited);
        let m = s.sim.scenario().obstacles[0].motion.clone().expect("moves");
        assert_eq!(m.velocity, Some(P2(DVec2::new(0.01, 0.02))));
        assert_eq!(m.angular_velocity, 0.1);
        // Faster than the scenario rules allow: refused, nothing changes.
        let before = s.current_scenario();
        let too_fast = Action::SetSelectedMotion {
            velocity: DVec2::new(3.0, 0.0),
            angular_velocity: 0.0,
        };
        let e = s.apply(too_fast).expect_err("too fast").to_string();
        assert!(e.contains("obstacles[0].motion.velocity"), "{e}");
        assert_eq!(s.current_scenario(), before);
        assert!(s.set_velocity(0, DVec2::NAN, 0.0).is_err());
        assert!(s.set_velocity(0, DVec2::ZERO, 50.0).is_err());
        assert_eq!(s.current_scenario(), before);
        // Spin only, then stop.
        s.set_velocity(0, DVec2::ZERO, 0.2).expect("spin");
        let m = s.sim.scenario().obstacles[0].motion.clone().expect("spins");
        assert_eq!((m.velocity, m.angular_velocity), (None, 0.2));
        assert_eq!(
            s.apply(Action::StopSelected).expect("stops"),
            Outcome::Edited
        );
        assert_eq!(s.sim.scenario().obstacles[0].motion, None);
    }

    #[test]
    fn the_formation_size_rebuilds_a_wedge_or_is_refused() {
        let mut s = session("paper-fig4");
        assert_eq!(
            s.apply(Action::SetFormationSize(5)).expect("fits"),
            Outcome::Edited
        );
        assert_eq!(s.sim.robots().len(), 5);
        let sc = s.current_scenario();
        assert_eq!(sc.robots.len(), 5);
        assert!(sc.formation.distances.iter().all(|t| t.0 < 5 && t.1 < 5));
        // The leg and spacing carry over: the first triangle is still the paper's.
        let d01 = sc.formation.distances.iter().find(|t| (t.0, t.1) == (0, 1));
        assert!(d01.is_some_and(|t| (t.2 - 0.35).abs() < 1e-9), "{d01:?}");
        // Back to one robot: no formation.
        s.set_formation_size(1).expect("fits");
        assert_eq!(s.sim.robots().len(), 1);
        assert!(s.current_scenario().formation.distances.is_empty());
        assert!(s.set_formation_size(0).is_err());
        assert!(s.set_formation_size(MAX_FORMATION_SIZE + 1).is_err());
        // Five robots do not fit behind the paper's leader: the wedge moved forward to fit,
        // its last row clear of the wall.
        let mut s = session("paper-fig4");
        s.set_formation_size(5).expect("fits");
        let r = s.sim.scenario().robot_radius;
        let lowest = s
            .sim
            .robots()
            .iter()
            .map(|b| b.position.y)
            .fold(9.0, f64::min);
        assert!((lowest - r - WALL_MARGIN_M).abs() < 1e-9, "{lowest}");
        let leader5 = s.sim.robots()[0].position;
        // A wedge onto an obstacle is refused and the session kept.
        let mut s = session("paper-fig4");
        s.sim
            .add_obstacle(crate::sim::scenario::ObstacleSpec::from_circle(
                crate::sim::scenario::CircleSpec {
                    center: P2(leader5),
                    radius: 0.05,
                },
            ))
            .expect("clear of the three robots");
        let before = s.current_scenario();
        let e = s.set_formation_size(5).expect_err("overlaps").to_string();
        assert!(e.contains("does not fit"), "{e}");
        assert_eq!(s.current_scenario(), before);
        assert_eq!(s.sim.robots().len(), 3);
        // A wedge longer than the arena is refused.
        s.set_param("formation.distances[0][2]", "2.0")
            .expect("valid");
        let e = s.set_formation_size(9).expect_err("too long").to_string();
        assert!(e.contains("arena"), "{e}");
        assert_eq!(s.sim.robots().len(), 3);
    }

    #[test]
    fn moving_obstacles_move_and_their_flow_changes_each_replan() {
        let mut s = session("crossing");
        s.tick(0.0).expect("tick");
        let start = s.obstacle_center(0).expect("obstacle 0");
        let mut changes = 0;
        for frame in 1..=50 {
            if s.tick(f64::from(frame) * 16.0).expect("tick") {
                changes += 1;
            }
        }
        assert!(s.obstacle_center(0).expect("obstacle 0").distance(start) > 1e-3);
        // A scan every 10 steps, 2 steps a frame: a new flow every 5 frames.
        assert!(changes >= 8, "{changes} flow changes in 50 frames");
        // The scene as saved (address bar, export) keeps the motion.
        let json = s.current_scenario().to_json();
        assert!(json.contains("\"motion\""), "{json}");
        let back = crate::sim::scenario::Scenario::from_json(&json).expect("round trip");
        assert_eq!(
            back.obstacles[0].motion,
            s.sim.scenario().obstacles[0].motion
        );
        let mut t = session("paper-fig4");
        t.load(back).expect("loads");
        assert!(t.sim.scenario().obstacles[0].motion.is_some());
    }
}
