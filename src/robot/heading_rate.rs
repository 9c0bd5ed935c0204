//! The rate at which a robot's desired heading turns, for the steering law's feed-forward.
//!
//! The paper's heading law `w = -K (theta - theta_d)` (eqs. 18-19, 22-23) holds a still
//! heading, but a desired heading that turns at a rate `r` it trails by `r / K`: at the
//! followers' `K = 0.225 1/s` a turn of 0.1 rad/s leaves them 25 degrees behind, and the
//! formation's sides stretch and shrink through every bend. Adding the rate itself,
//! `w = r - K (theta - theta_d)`, makes the heading error decay as `exp(-K t)` in a steady
//! turn as on a straight. The rate is read off the desired heading's change between steps and
//! low-passed, since the desired velocity jitters from step to step (a re-plan, the guard);
//! a change faster than any bend is a jump, left to the feedback. The simulation feeds it
//! forward only where no mover is near the robot, now or over the next seconds: near one the
//! safety filter's backup horizon assumes the paper's slower turns.

use crate::geometry::wrap_angle;

/// Time constant of the rate's low-pass filter (s): long enough to smooth a step's jitter,
/// short against a bend around an obstacle (several seconds at the robots' speeds).
pub const HEADING_RATE_TIME_CONSTANT_S: f64 = 0.25;

/// The fastest turn read as a bend (rad/s): a step whose heading changes faster is a jump (the
/// law switched goals, a circulation flipped sides, the own flow's crowd moved) and restarts
/// the estimate, since fed forward it would spin the robot toward the jump at the turn-rate cap
/// as feedback already turns it. A bend of 0.1 m radius at the robots' 0.05 m/s cap.
pub const MAX_BEND_RATE_RADPS: f64 = 0.5;

/// A desired heading's filtered rate of turn, updated once per step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadingRate {
    /// The desired heading at the last update (rad); `None` before the first or after a step
    /// that desired none.
    last_rad: Option<f64>,
    /// The filtered rate (rad/s).
    rate_radps: f64,
}

impl HeadingRate {
    /// Note this step's desired heading (`None` where the robot desires no motion, which
    /// restarts the estimate) after `dt_s`, and return the filtered rate (rad/s; 0 on the first
    /// step of an estimate).
    pub fn update(&mut self, heading_rad: Option<f64>, dt_s: f64) -> f64 {
        match (self.last_rad, heading_rad) {
            (Some(last), Some(now)) if dt_s > 0.0 => {
                let raw_radps = wrap_angle(now - last) / dt_s;
                if raw_radps.abs() > MAX_BEND_RATE_RADPS {
                    self.rate_radps = 0.0;
                } else {
                    let alpha = (dt_s / HEADING_RATE_TIME_CONSTANT_S).min(1.0);
                    self.rate_radps += alpha * (raw_radps - self.rate_radps);
                }
            }
            _ => self.rate_radps = 0.0,
        }
        self.last_rad = heading_rad;
        self.rate_radps
    }

    /// The filtered rate (rad/s).
    pub fn rate_radps(&self) -> f64 {
        self.rate_radps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_turn_is_read_at_its_rate_and_a_pause_restarts_it() {
        let dt_s = 0.05;
        let mut rate = HeadingRate::default();
        assert_eq!(rate.update(Some(3.0), dt_s), 0.0);
        // 0.2 rad/s across the +-pi seam: the filter converges to it within 1e-9 rad/s.
        let mut heading = 3.0;
        for _ in 0..400 {
            heading = wrap_angle(heading + 0.2 * dt_s);
            rate.update(Some(heading), dt_s);
        }
        assert!(
            (rate.rate_radps() - 0.2).abs() < 1e-9,
            "{}",
            rate.rate_radps()
        );
        // After one time constant of a still heading, 1 - (1 - dt/tau)^5 of the change is seen.
        for _ in 0..5 {
            rate.update(Some(heading), dt_s);
        }
        let expected = 0.2 * (1.0 - dt_s / HEADING_RATE_TIME_CONSTANT_S).powi(5);
        assert!((rate.rate_radps() - expected).abs() < 1e-12);
        // A jump (0.1 rad in one step, 2 rad/s) is no bend: the estimate starts again.
        assert_eq!(rate.update(Some(heading + 0.1), dt_s), 0.0);
        // No desired heading: the estimate starts again from zero.
        assert_eq!(rate.update(None, dt_s), 0.0);
        assert_eq!(rate.update(Some(1.0), dt_s), 0.0);
    }
}
