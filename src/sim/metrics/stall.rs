//! Stall detection: the leader counts as stalled when it covers less than
//! [`STALL_DISTANCE_M`] in [`STALL_WINDOW_S`], sampled once a simulated second.

use super::time_window::TimeWindow;
use glam::DVec2;

/// Window over which the leader must move to not count as stalled (s).
pub const STALL_WINDOW_S: f64 = 20.0;
/// Distance the leader must cover within the window (m).
pub const STALL_DISTANCE_M: f64 = 0.02;

/// Watches the leader's position once a second.
#[derive(Clone, Debug)]
pub struct StallDetector {
    steps_per_sample: u64,
    history: TimeWindow<DVec2>,
}

impl StallDetector {
    /// A detector for a simulation stepping at `dt_s`.
    pub fn new(dt_s: f64) -> Self {
        StallDetector {
            steps_per_sample: (1.0 / dt_s).round().max(1.0) as u64,
            history: TimeWindow::new(STALL_WINDOW_S),
        }
    }

    /// Start the window afresh (the leader is waiting for a reason, not stuck).
    pub fn restart(&mut self) {
        self.history = TimeWindow::new(STALL_WINDOW_S);
    }

    /// Observe the leader at `leader` after step `step_index` (time `time_s`); true when it has
    /// stalled: a full window has been sampled and the leader moved less than
    /// [`STALL_DISTANCE_M`] across it.
    pub fn observe(&mut self, step_index: u64, time_s: f64, leader: DVec2) -> bool {
        if !step_index.is_multiple_of(self.steps_per_sample) {
            return false;
        }
        self.history.push(time_s, leader);
        self.history.oldest().is_some_and(|&(t0, p0)| {
            time_s - t0 >= STALL_WINDOW_S - 1e-9 && p0.distance(leader) < STALL_DISTANCE_M
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(dt: f64, seconds: f64, speed_mps: f64) -> Option<f64> {
        let mut d = StallDetector::new(dt);
        let steps = (seconds / dt).round() as u64;
        (1..=steps).find_map(|k| {
            let t = k as f64 * dt;
            d.observe(k, t, DVec2::new(speed_mps * t, 0.0)).then_some(t)
        })
    }

    #[test]
    fn a_standing_leader_stalls_after_one_window() {
        let t = run(0.05, 60.0, 0.0).expect("stalls");
        assert!((t - (1.0 + STALL_WINDOW_S)).abs() < 1e-9, "{t}");
    }

    #[test]
    fn a_slow_but_moving_leader_does_not_stall() {
        // 1.5x the stall distance per window.
        let v = 1.5 * STALL_DISTANCE_M / STALL_WINDOW_S;
        assert_eq!(run(0.05, 120.0, v), None);
        // Half of it stalls.
        assert!(run(0.05, 120.0, v / 3.0).is_some());
    }
}
