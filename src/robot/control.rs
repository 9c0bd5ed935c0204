//! Leader and follower controllers, eqs. (17)-(23), and the proximity guard that keeps every
//! robot off obstacles.

use crate::geometry::wrap_angle;
use glam::DVec2;

/// A velocity command for one unicycle.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Command {
    /// Linear speed (m/s).
    pub v_mps: f64,
    /// Turn rate (rad/s).
    pub w_radps: f64,
}

/// Turn a desired planar velocity into a unicycle command.
///
/// Heading: `w = -K wrap(theta - theta_d)` with `theta_d = atan2(vy, vx)` (eqs. 18-19, 22-23),
/// clamped to `max_turn_radps`. Speed: `|desired|` (eqs. 17, 21) saturated at `max_speed_mps`
/// and multiplied by `max(cos(heading error), 0)`, so that a robot facing away from the desired
/// direction turns on the spot instead of driving off sideways (the paper's robots start aligned
/// with the flow, where this factor is 1).
pub fn steer(
    theta: f64,
    desired: DVec2,
    gain: f64,
    max_speed_mps: f64,
    max_turn_radps: f64,
) -> Command {
    steer_turning(theta, desired, gain, 0.0, max_speed_mps, max_turn_radps)
}

/// [`steer`] with the desired heading's rate of turn fed forward:
/// `w = heading_rate - K wrap(theta - theta_d)`, clamped to `max_turn_radps`, so a robot keeps
/// up with a turning desired heading instead of trailing it by `heading_rate / K` (see
/// [`super::heading_rate`]). A zero rate is [`steer`].
pub fn steer_turning(
    theta: f64,
    desired: DVec2,
    gain: f64,
    heading_rate_radps: f64,
    max_speed_mps: f64,
    max_turn_radps: f64,
) -> Command {
    let speed = desired.length();
    if !(speed.is_finite() && speed > 1e-12) {
        return Command::default();
    }
    let theta_d = desired.y.atan2(desired.x);
    let err = wrap_angle(theta - theta_d);
    let w_radps = heading_rate_radps - gain * err;
    Command {
        v_mps: speed.min(max_speed_mps) * err.cos().max(0.0),
        w_radps: if w_radps.is_finite() { w_radps } else { 0.0 }
            .clamp(-max_turn_radps, max_turn_radps),
    }
}

/// Steering while a moving surface closes in: drive forward or backward, whichever faces the
/// desired velocity, turning at the full rate, so a robot need not turn round before it gets
/// out of the way. The speed toward the `contacts` is limited as by [`safe_speed`] with
/// `guard = (range_m, min_clearance_m)`.
pub fn steer_either_way(
    theta: f64,
    desired: DVec2,
    max_speed_mps: f64,
    max_turn_radps: f64,
    contacts: &[(f64, DVec2)],
    guard: (f64, f64),
) -> Command {
    let speed = desired.length();
    if !(speed.is_finite() && speed > 1e-12) {
        return Command::default();
    }
    let err = wrap_angle(theta - desired.y.atan2(desired.x));
    let (direction, err) = if err.abs() > std::f64::consts::FRAC_PI_2 {
        (-1.0, wrap_angle(err - std::f64::consts::PI))
    } else {
        (1.0, err)
    };
    let v = speed.min(max_speed_mps) * err.cos().max(0.0);
    let heading = DVec2::from_angle(theta);
    let v = safe_speed(
        v,
        heading * direction,
        contacts,
        max_speed_mps,
        guard.0,
        guard.1,
    );
    Command {
        v_mps: direction * v,
        w_radps: (-err / std::f64::consts::FRAC_PI_4 * max_turn_radps)
            .clamp(-max_turn_radps, max_turn_radps),
    }
}

/// Remove the part of a desired velocity that points into nearby surfaces, progressively from
/// `range_m` (none removed) to `min_clearance_m` (all removed), so a robot pushed toward an
/// obstacle (a follower pulled by the formation, say) slides along it instead of stopping.
/// `contacts` are as for [`safe_speed`].
pub fn slide(
    desired: DVec2,
    contacts: &[(f64, DVec2)],
    range_m: f64,
    min_clearance_m: f64,
) -> DVec2 {
    let mut v = desired;
    for &(clearance, away) in contacts {
        let inward = -v.dot(away);
        if inward <= 0.0 || clearance >= range_m {
            continue;
        }
        let w = 1.0 - ((clearance - min_clearance_m) / (range_m - min_clearance_m)).clamp(0.0, 1.0);
        v += away * (inward * w);
        // Exactly tangent at (or a hair above) the least clearance, a heading a hair off the
        // tangent would count as approaching and [`safe_speed`] would all but stop the robot
        // for good: lean out, fully at the least clearance and fading over the band above it.
        let lean = 1.0 - ((clearance - min_clearance_m) / SLIDE_LEAN_BAND_M).clamp(0.0, 1.0);
        if lean > 0.0 {
            v += away * (SLIDE_LEAN_OUT * lean * v.length());
        }
    }
    v
}

/// At the least clearance [`slide`] turns the desired velocity this far outward (the tangent
/// of the lean angle, about 6 degrees).
pub const SLIDE_LEAN_OUT: f64 = 0.1;
/// [`slide`] leans out within this much above the least clearance (m).
pub const SLIDE_LEAN_BAND_M: f64 = 0.002;

/// Largest safe forward speed given nearby surfaces.
///
/// `contacts` are `(clearance_m, away)` pairs: the gap between the robot's body and a surface and
/// the unit vector pointing from the surface to the robot. The approach speed toward each surface
/// is limited to `max_speed * (clearance - min_clearance) / (range - min_clearance)`, which falls
/// to zero at `min_clearance_m`: with a fixed step `dt < (range - min) / max_speed` the clearance
/// can therefore never drop below `min_clearance_m`. This is the guarantee the paper leaves to the
/// robots' infrared sensors.
pub fn safe_speed(
    v_mps: f64,
    heading: DVec2,
    contacts: &[(f64, DVec2)],
    max_speed_mps: f64,
    range_m: f64,
    min_clearance_m: f64,
) -> f64 {
    let mut v = v_mps;
    for &(clearance, away) in contacts {
        let approach = -heading.dot(away);
        if approach <= 0.0 || clearance >= range_m {
            continue;
        }
        let allowed = max_speed_mps
            * ((clearance - min_clearance_m) / (range_m - min_clearance_m)).clamp(0.0, 1.0);
        v = v.min(allowed / approach);
    }
    v.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steer_turns_toward_the_desired_direction() {
        let c = steer(0.0, DVec2::new(0.0, 1.0), 1.0, 0.05, 2.0);
        assert!(c.w_radps > 0.0);
        assert!(c.v_mps.abs() < 1e-12);
        let c = steer(0.0, DVec2::new(1.0, 0.0), 1.0, 0.05, 2.0);
        assert!((c.v_mps - 0.05).abs() < 1e-12 && c.w_radps.abs() < 1e-12);
    }

    #[test]
    fn the_fed_forward_rate_removes_the_lag_of_a_steady_turn() {
        // A desired heading turning at 0.1 rad/s, the followers' paper gain K = 0.225 1/s: the
        // plain law settles r / K = 0.444 rad behind it, the fed-forward one on it.
        let (rate_radps, gain, dt_s) = (0.1, 0.225, 0.05);
        let lag_after_a_minute = |feed: f64| {
            let (mut theta, mut theta_d) = (0.0_f64, 0.0_f64);
            for _ in 0..1200 {
                let desired = DVec2::from_angle(theta_d) * 0.03;
                let c = steer_turning(theta, desired, gain, feed * rate_radps, 0.05, 2.0);
                theta += c.w_radps * dt_s;
                theta_d += rate_radps * dt_s;
            }
            wrap_angle(theta_d - theta)
        };
        let plain = lag_after_a_minute(0.0);
        assert!(
            (plain - rate_radps / gain).abs() < 1e-3,
            "plain law lags {plain} rad"
        );
        let fed = lag_after_a_minute(1.0);
        assert!(fed.abs() < 1e-6, "fed-forward law lags {fed} rad");
        // No rate: exactly the paper's law.
        let desired = DVec2::new(0.02, 0.01);
        assert_eq!(
            steer_turning(0.3, desired, gain, 0.0, 0.05, 2.0),
            steer(0.3, desired, gain, 0.05, 2.0)
        );
    }

    #[test]
    fn steering_either_way_backs_off_from_behind_and_drives_ahead_in_front() {
        // Desired velocity straight behind: reverse without turning.
        let c = steer_either_way(0.0, DVec2::new(-0.02, 0.0), 0.05, 2.0, &[], (0.1, 0.005));
        assert!(
            (c.v_mps + 0.02).abs() < 1e-12 && c.w_radps.abs() < 1e-12,
            "{c:?}"
        );
        // Ahead and a little left: forward, turning left.
        let c = steer_either_way(0.0, DVec2::new(0.02, 0.005), 0.05, 2.0, &[], (0.1, 0.005));
        assert!(c.v_mps > 0.0 && c.w_radps > 0.0, "{c:?}");
        // A wall right behind stops the reverse.
        let wall = [(0.005, DVec2::X)];
        let c = steer_either_way(0.0, DVec2::new(-0.02, 0.0), 0.05, 2.0, &wall, (0.1, 0.005));
        assert_eq!(c.v_mps, 0.0);
    }

    #[test]
    fn safe_speed_stops_at_min_clearance() {
        let v = safe_speed(0.05, DVec2::X, &[(0.01, -DVec2::X)], 0.05, 0.1, 0.01);
        assert_eq!(v, 0.0);
        let v = safe_speed(0.05, -DVec2::X, &[(0.01, -DVec2::X)], 0.05, 0.1, 0.01);
        assert_eq!(v, 0.05);
    }
    #[test]
    fn slide_keeps_the_tangent_and_leans_out_at_the_least_clearance() {
        let away = DVec2::new(0.0, 1.0);
        let desired = DVec2::new(0.1, -0.05);
        // Far from the surface nothing changes.
        assert_eq!(slide(desired, &[(0.2, away)], 0.1, 0.005), desired);
        // Half-way in, part of the inward component is gone.
        let mid = slide(desired, &[(0.0525, away)], 0.1, 0.005);
        assert!(
            (mid.x - 0.1).abs() < 1e-12 && (mid.y + 0.025).abs() < 1e-12,
            "{mid}"
        );
        // At the least clearance the robot slides along, leaning out, and a robot heading
        // that way may drive on (it would be stopped for good exactly on the tangent).
        let v = slide(desired, &[(0.005, away)], 0.1, 0.005);
        assert!((v.x - 0.1).abs() < 1e-12 && v.y > 0.0, "{v}");
        assert!((v.y - SLIDE_LEAN_OUT * 0.1).abs() < 1e-12, "{v}");
        let speed = safe_speed(0.1, v.normalize(), &[(0.005, away)], 0.1, 0.1, 0.005);
        assert!((speed - 0.1).abs() < 1e-12);
        // A hair above the least clearance it still leans out (about half as much half-way
        // up the band), so it is not left creeping exactly along the tangent, where
        // `safe_speed` would all but stop it; above the band it does not.
        let inward = DVec2::new(0.1, -0.01);
        let lean_at = |gap: f64| slide(inward, &[(0.005 + gap, away)], 0.1, 0.005).y;
        assert!(
            lean_at(1e-6) > 0.99 * SLIDE_LEAN_OUT * 0.1,
            "{}",
            lean_at(1e-6)
        );
        let half = lean_at(0.5 * SLIDE_LEAN_BAND_M);
        assert!((half - 0.5 * SLIDE_LEAN_OUT * 0.1).abs() < 2e-4, "{half}");
        let above = lean_at(SLIDE_LEAN_BAND_M);
        assert!(
            above < 0.0 && above > -1e-3,
            "only the inward part shrinks: {above}"
        );
    }
}
