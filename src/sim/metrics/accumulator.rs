//! The run's running totals: contacts, clearance, formation error, leader path length and the
//! followers' recent distance from their goals, folded in one step at a time.

use super::time_window::TimeWindow;

/// Transient excluded from the formation error (s).
pub const FORMATION_TRANSIENT_S: f64 = 20.0;
/// Window at the end of a run over which `max_follower_gap_m` is taken (s).
pub const FOLLOWER_GAP_WINDOW_S: f64 = 10.0;

/// What one step contributes to the totals.
#[derive(Clone, Copy, Debug)]
pub struct StepSample<'a> {
    /// Simulated time after the step (s).
    pub time_s: f64,
    /// Each robot body's clearance to the nearest true obstacle (m; negative in contact).
    pub clearances_m: &'a [f64],
    /// The gap between every two robot bodies, pairs in order `(0,1), (0,2), .., (1,2), ..`
    /// (m; negative when they overlap).
    pub robot_gaps_m: &'a [f64],
    /// Largest distance of any follower from its goal point (m).
    pub follower_gap_m: f64,
    /// `(now, wanted)` length of each formation pair (m).
    pub sides_m: &'a [(f64, f64)],
    /// The leader has not arrived yet (the formation error is taken en route only).
    pub en_route: bool,
}

/// Running totals of a run.
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    collisions: u32,
    in_contact: Vec<bool>,
    min_clearance_m: f64,
    robot_collisions: u32,
    pairs_in_contact: Vec<bool>,
    min_robot_gap_m: f64,
    formation_sq_sum_m2: f64,
    formation_samples: u64,
    path_length_m: f64,
    follower_gaps_m: TimeWindow<f64>,
}

impl MetricsAccumulator {
    /// Empty totals for `robots` robots.
    pub fn new(robots: usize) -> Self {
        MetricsAccumulator {
            collisions: 0,
            in_contact: vec![false; robots],
            min_clearance_m: f64::INFINITY,
            robot_collisions: 0,
            pairs_in_contact: vec![false; robots * robots.saturating_sub(1) / 2],
            min_robot_gap_m: f64::INFINITY,
            formation_sq_sum_m2: 0.0,
            formation_samples: 0,
            path_length_m: 0.0,
            follower_gaps_m: TimeWindow::new(FOLLOWER_GAP_WINDOW_S),
        }
    }

    /// Add the leader's travel over one step (m).
    pub fn add_leader_travel(&mut self, distance_m: f64) {
        self.path_length_m += distance_m;
    }

    /// Fold in one step; returns the step's smallest clearance (m).
    pub fn observe(&mut self, s: &StepSample) -> f64 {
        let mut step_clearance = f64::INFINITY;
        for (touching_before, &c) in self.in_contact.iter_mut().zip(s.clearances_m) {
            step_clearance = step_clearance.min(c);
            let touching = c < 0.0;
            // A contact counts once, when it begins.
            if touching && !*touching_before {
                self.collisions += 1;
            }
            *touching_before = touching;
        }
        self.min_clearance_m = self.min_clearance_m.min(step_clearance);
        for (touching_before, &gap) in self.pairs_in_contact.iter_mut().zip(s.robot_gaps_m) {
            self.min_robot_gap_m = self.min_robot_gap_m.min(gap);
            let touching = gap < 0.0;
            if touching && !*touching_before {
                self.robot_collisions += 1;
            }
            *touching_before = touching;
        }
        self.follower_gaps_m.push(s.time_s, s.follower_gap_m);
        // En route only: after the transient and until the leader arrives (the formation then
        // re-forms round the waiting leader, which would dilute the figure with standing still).
        if s.time_s > FORMATION_TRANSIENT_S && s.en_route {
            for &(now, want) in s.sides_m {
                self.formation_sq_sum_m2 += (now - want) * (now - want);
                self.formation_samples += 1;
            }
        }
        step_clearance
    }

    /// Contacts begun so far.
    pub fn collisions(&self) -> u32 {
        self.collisions
    }

    /// Smallest clearance seen (m; `None` before any step or without obstacles).
    pub fn min_clearance_m(&self) -> Option<f64> {
        self.min_clearance_m
            .is_finite()
            .then_some(self.min_clearance_m)
    }

    /// Contacts between two robot bodies begun so far.
    pub fn robot_collisions(&self) -> u32 {
        self.robot_collisions
    }

    /// Smallest gap seen between two robot bodies (m; `None` with one robot).
    pub fn min_robot_separation_m(&self) -> Option<f64> {
        self.min_robot_gap_m
            .is_finite()
            .then_some(self.min_robot_gap_m)
    }

    /// RMS error of the formation sides en route (m; 0 before any sample).
    pub fn formation_rms_error_m(&self) -> f64 {
        if self.formation_samples > 0 {
            (self.formation_sq_sum_m2 / self.formation_samples as f64).sqrt()
        } else {
            0.0
        }
    }

    /// Largest follower gap over the last [`FOLLOWER_GAP_WINDOW_S`] (m).
    pub fn max_follower_gap_m(&self) -> f64 {
        self.follower_gaps_m.iter().map(|g| g.1).fold(0.0, f64::max)
    }

    /// Leader path length (m).
    pub fn path_length_m(&self) -> f64 {
        self.path_length_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample<'a>(t: f64, clear: &'a [f64], gap: f64, sides: &'a [(f64, f64)]) -> StepSample<'a> {
        StepSample {
            time_s: t,
            clearances_m: clear,
            robot_gaps_m: &[],
            follower_gap_m: gap,
            sides_m: sides,
            en_route: true,
        }
    }

    #[test]
    fn a_contact_counts_once_while_it_lasts() {
        let mut m = MetricsAccumulator::new(2);
        for (t, c) in [
            (0.1, [0.1, 0.2]),
            (0.2, [-0.01, 0.2]),
            (0.3, [-0.02, 0.2]),
            (0.4, [0.05, 0.2]),
            (0.5, [-0.01, -0.01]),
        ] {
            m.observe(&sample(t, &c, 0.0, &[]));
        }
        assert_eq!(m.collisions(), 3);
        assert_eq!(m.min_clearance_m(), Some(-0.02));
        assert_eq!(MetricsAccumulator::new(1).min_clearance_m(), None);
    }

    #[test]
    fn robot_contacts_count_per_pair_once_while_they_last() {
        let mut m = MetricsAccumulator::new(3);
        for (t, gaps) in [
            (0.1, [0.2, 0.3, 0.1]),
            (0.2, [-0.01, 0.3, 0.1]),
            (0.3, [-0.01, 0.3, -0.02]),
            (0.4, [0.05, 0.3, -0.01]),
        ] {
            m.observe(&StepSample {
                robot_gaps_m: &gaps,
                ..sample(t, &[1.0, 1.0, 1.0], 0.0, &[])
            });
        }
        assert_eq!(m.robot_collisions(), 2);
        assert_eq!(m.min_robot_separation_m(), Some(-0.02));
        assert_eq!(MetricsAccumulator::new(1).min_robot_separation_m(), None);
    }

    #[test]
    fn formation_error_skips_the_transient_and_the_arrival() {
        let mut m = MetricsAccumulator::new(1);
        m.observe(&sample(
            FORMATION_TRANSIENT_S - 1.0,
            &[1.0],
            0.0,
            &[(1.5, 1.0)],
        ));
        assert_eq!(m.formation_rms_error_m(), 0.0);
        m.observe(&sample(
            FORMATION_TRANSIENT_S + 1.0,
            &[1.0],
            0.0,
            &[(1.03, 1.0), (0.96, 1.0)],
        ));
        let arrived = StepSample {
            en_route: false,
            ..sample(FORMATION_TRANSIENT_S + 2.0, &[1.0], 0.0, &[(2.0, 1.0)])
        };
        m.observe(&arrived);
        let want = ((0.03f64.powi(2) + 0.04f64.powi(2)) / 2.0).sqrt();
        assert!((m.formation_rms_error_m() - want).abs() < 1e-12);
    }

    #[test]
    fn follower_gap_is_the_largest_of_the_last_window() {
        let mut m = MetricsAccumulator::new(1);
        m.observe(&sample(0.0, &[1.0], 0.9, &[]));
        m.observe(&sample(FOLLOWER_GAP_WINDOW_S - 1.0, &[1.0], 0.3, &[]));
        m.observe(&sample(FOLLOWER_GAP_WINDOW_S + 1.0, &[1.0], 0.1, &[]));
        assert_eq!(m.max_follower_gap_m(), 0.3);
        m.add_leader_travel(0.25);
        m.add_leader_travel(0.5);
        assert_eq!(m.path_length_m(), 0.75);
    }
}
