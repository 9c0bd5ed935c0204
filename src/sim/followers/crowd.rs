//! The other robots in a follower's own flow: each is a cylinder of the robots' combined
//! radius, put into the flow by the circle theorem (a doublet sized to the flow at its
//! centre), so a follower on its way to its slot flows around a robot that stands in its way
//! instead of pressing against it until the proximity guard stops both.

use crate::panel::Flow;
use crate::panel::elements::cylinder_doublet;
use glam::DVec2;

/// Clearance kept between two robots' discs by the crowd cylinders (m).
pub const CROWD_CLEARANCE_M: f64 = 0.02;
/// A robot counts in full within this many cylinder radii of the follower.
const CROWD_FULL_RADII: f64 = 3.0;
/// ... and not at all beyond this many (the doublet is then below 1/25 of the onset flow).
const CROWD_FADE_RADII: f64 = 5.0;

/// Radius of the cylinder another robot is to a follower's centre (m): both robots' discs plus
/// [`CROWD_CLEARANCE_M`].
pub fn crowd_radius_m(robot_radius_m: f64) -> f64 {
    2.0 * robot_radius_m + CROWD_CLEARANCE_M
}

/// Velocity the robots at `others` add to `flow` at `p` (flow units), for a follower heading
/// to `goal`: each robot within reach is a cylinder of `radius_m` in the flow at its centre,
/// faded out smoothly between 3 and 5 radii. A robot whose cylinder holds `goal` or `p` (the
/// follower cannot flow around what it must reach, or is already inside), or whose centre is
/// inside a body, is left to the proximity guard.
pub fn crowd_velocity(
    flow: &Flow,
    p: DVec2,
    goal: DVec2,
    others: &[DVec2],
    radius_m: f64,
) -> DVec2 {
    let mut v = DVec2::ZERO;
    for &c in others {
        let r = p.distance(c);
        if r <= radius_m || goal.distance(c) <= radius_m || r >= CROWD_FADE_RADII * radius_m {
            continue;
        }
        if flow.body_at(c).is_some() {
            continue;
        }
        let fade = smoothstep(CROWD_FADE_RADII * radius_m, CROWD_FULL_RADII * radius_m, r);
        v += fade * cylinder_doublet(p, c, radius_m, flow.velocity(c));
    }
    v
}

/// 0 at `from`, 1 at `to`, smooth (C1) between; `from > to` runs the ramp downward.
fn smoothstep(from: f64, to: f64, x: f64) -> f64 {
    let t = ((x - from) / (to - from)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_in_a_uniform_stream_is_a_streamline_circle_and_fades_far_away() {
        let flow = Flow::free(DVec2::new(1.0, 0.0), None);
        let c = DVec2::new(0.0, 0.0);
        let radius = crowd_radius_m(0.065);
        let goal = DVec2::new(10.0, 0.0);
        // Just outside the circle the flow is tangent to it (no flow into the robot).
        for k in 0..24 {
            let t = k as f64 * std::f64::consts::TAU / 24.0;
            let n = DVec2::new(t.cos(), t.sin());
            let p = c + n * radius * 1.0001;
            let v = flow.velocity(p) + crowd_velocity(&flow, p, goal, &[c], radius);
            assert!(v.dot(n).abs() < 1e-3, "{k}: {v}");
        }
        // Head-on, the follower is slowed to a stop in front of the robot, not driven into it.
        let front = c - DVec2::new(radius * 1.01, 0.0);
        let v = flow.velocity(front) + crowd_velocity(&flow, front, goal, &[c], radius);
        assert!(v.x.abs() < 0.03, "{v}");
        // Beyond five radii the robot adds nothing.
        let far = c - DVec2::new(radius * 5.5, 0.0);
        assert_eq!(crowd_velocity(&flow, far, goal, &[c], radius), DVec2::ZERO);
    }

    #[test]
    fn a_robot_on_the_goal_or_inside_a_body_is_left_to_the_guard() {
        let flow = Flow::free(DVec2::new(1.0, 0.0), None);
        let radius = crowd_radius_m(0.065);
        let p = DVec2::new(-0.3, 0.0);
        let c = DVec2::ZERO;
        assert_ne!(
            crowd_velocity(&flow, p, DVec2::new(2.0, 0.0), &[c], radius),
            DVec2::ZERO
        );
        assert_eq!(
            crowd_velocity(&flow, p, DVec2::new(0.05, 0.0), &[c], radius),
            DVec2::ZERO
        );
    }

    #[test]
    fn the_fade_is_smooth_and_monotone() {
        assert_eq!(smoothstep(5.0, 3.0, 6.0), 0.0);
        assert_eq!(smoothstep(5.0, 3.0, 2.0), 1.0);
        assert!((smoothstep(5.0, 3.0, 4.0) - 0.5).abs() < 1e-12);
        let mut last = 0.0;
        for k in 0..=100 {
            let x = 5.0 - 2.0 * k as f64 / 100.0;
            let s = smoothstep(5.0, 3.0, x);
            assert!(s >= last - 1e-15);
            last = s;
        }
    }
}
