//! The run's running totals: contacts (each classified at fault or passive, see
//! [`contact_at_fault`]), clearance, formation error, leader path length and the followers'
//! recent distance from their goals, folded in one step at a time.

use super::time_window::TimeWindow;
use glam::DVec2;

/// Transient excluded from the formation error (s).
pub const FORMATION_TRANSIENT_S: f64 = 20.0;
/// Window at the end of a run over which `max_follower_gap_m` is taken (s).
pub const FOLLOWER_GAP_WINDOW_S: f64 = 10.0;
/// Speed into a surface above which a robot's contact is its own fault (m/s): below it the
/// robot was braked (or slid along the surface, or retreated) when the surface reached it.
/// Far below any commanded speed, far above rounding.
pub const AT_FAULT_SPEED_MPS: f64 = 1e-4;

/// The contact classification rule: a contact that begins while the robot's own velocity
/// `velocity_mps` points into the touched surface (whose outward normal at the robot is
/// `outward`) faster than [`AT_FAULT_SPEED_MPS`] is *at fault*; any other (a robot standing,
/// sliding along the surface or driving away from it, reached by a moving surface) is
/// *passive*.
pub fn contact_at_fault(velocity_mps: DVec2, outward: DVec2) -> bool {
    -velocity_mps.dot(outward) > AT_FAULT_SPEED_MPS
}

/// What one step contributes to the totals.
#[derive(Clone, Copy, Debug)]
pub struct StepSample<'a> {
    /// Simulated time after the step (s).
    pub time_s: f64,
    /// Each robot body's clearance to the nearest true obstacle (m; negative in contact).
    pub clearances_m: &'a [f64],
    /// The outward normal of that nearest obstacle's surface at each robot (unit; zero
    /// without obstacles).
    pub normals: &'a [DVec2],
    /// Each robot's position (m).
    pub positions_m: &'a [DVec2],
    /// Each robot's own velocity at the end of the step (m/s).
    pub velocities_mps: &'a [DVec2],
    /// The gap between every two robot bodies, pairs in order `(0,1), (0,2), .., (1,2), ..`
    /// (m; negative when they overlap).
    pub robot_gaps_m: &'a [f64],
    /// Largest distance of any follower from its goal point (m).
    pub follower_gap_m: f64,
    /// `(now, wanted)` length of each formation pair (m).
    pub sides_m: &'a [(f64, f64)],
    /// Per formation pair: both its robots hold the formation (the leader, or a follower whose
    /// goal is its slot, not a place in line); empty counts none.
    pub sides_in_slots: &'a [bool],
    /// The leader has not arrived yet (the formation error is taken en route only).
    pub en_route: bool,
}

/// Running totals of a run.
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    collisions: u32,
    at_fault: u32,
    in_contact: Vec<bool>,
    min_clearance_m: f64,
    robot_collisions: u32,
    pairs_in_contact: Vec<bool>,
    min_robot_gap_m: f64,
    formation_sq_sum_m2: f64,
    formation_samples: u64,
    in_slots_sq_sum_m2: f64,
    in_slots_samples: u64,
    path_length_m: f64,
    follower_gaps_m: TimeWindow<f64>,
}

impl MetricsAccumulator {
    /// Empty totals for `robots` robots.
    pub fn new(robots: usize) -> Self {
        MetricsAccumulator {
            collisions: 0,
            at_fault: 0,
            in_contact: vec![false; robots],
            min_clearance_m: f64::INFINITY,
            robot_collisions: 0,
            pairs_in_contact: vec![false; robots * robots.saturating_sub(1) / 2],
            min_robot_gap_m: f64::INFINITY,
            formation_sq_sum_m2: 0.0,
            formation_samples: 0,
            in_slots_sq_sum_m2: 0.0,
            in_slots_samples: 0,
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
        for (i, (touching_before, &c)) in self.in_contact.iter_mut().zip(s.clearances_m).enumerate()
        {
            step_clearance = step_clearance.min(c);
            let touching = c < 0.0;
            // A contact counts once, when it begins, and is classified then.
            if touching && !*touching_before {
                self.collisions += 1;
                let velocity = s.velocities_mps.get(i).copied().unwrap_or_default();
                let outward = s.normals.get(i).copied().unwrap_or_default();
                if contact_at_fault(velocity, outward) {
                    self.at_fault += 1;
                }
            }
            *touching_before = touching;
        }
        self.min_clearance_m = self.min_clearance_m.min(step_clearance);
        let n = s.positions_m.len();
        let mut pairs = (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j)));
        for (touching_before, &gap) in self.pairs_in_contact.iter_mut().zip(s.robot_gaps_m) {
            let pair = pairs.next();
            self.min_robot_gap_m = self.min_robot_gap_m.min(gap);
            let touching = gap < 0.0;
            if touching && !*touching_before {
                self.robot_collisions += 1;
                // At fault when either robot drove into the other.
                if pair.is_some_and(|(i, j)| pair_at_fault(s, i, j)) {
                    self.at_fault += 1;
                }
            }
            *touching_before = touching;
        }
        self.follower_gaps_m.push(s.time_s, s.follower_gap_m);
        // En route only: after the transient and until the leader arrives (the formation then
        // re-forms round the waiting leader, which would dilute the figure with standing still).
        if s.time_s > FORMATION_TRANSIENT_S && s.en_route {
            for (k, &(now, want)) in s.sides_m.iter().enumerate() {
                let sq = (now - want) * (now - want);
                self.formation_sq_sum_m2 += sq;
                self.formation_samples += 1;
                if s.sides_in_slots.get(k).copied().unwrap_or(false) {
                    self.in_slots_sq_sum_m2 += sq;
                    self.in_slots_samples += 1;
                }
            }
        }
        step_clearance
    }

    /// Contacts begun so far.
    pub fn collisions(&self) -> u32 {
        self.collisions
    }

    /// Contacts of either kind (robot-obstacle and robot-robot) begun at fault so far (see
    /// [`contact_at_fault`]; for two robots: either drove into the other).
    pub fn collisions_at_fault(&self) -> u32 {
        self.at_fault
    }

    /// Contacts of either kind begun so far that were not at fault: the robot(s) braked,
    /// sliding or retreating when the surface reached them.
    pub fn passive_collisions(&self) -> u32 {
        self.collisions + self.robot_collisions - self.at_fault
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

    /// RMS error en route of the formation sides whose two robots both hold the formation
    /// (neither stands in line behind the leader, where the shape is by design not the
    /// formation's) (m; 0 before any such sample).
    pub fn formation_rms_in_slots_m(&self) -> f64 {
        if self.in_slots_samples > 0 {
            (self.in_slots_sq_sum_m2 / self.in_slots_samples as f64).sqrt()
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

/// Whether robots `i` and `j` of `s` began their contact at fault: either one's velocity
/// pointed into the other.
fn pair_at_fault(s: &StepSample, i: usize, j: usize) -> bool {
    let (Some(&pi), Some(&pj)) = (s.positions_m.get(i), s.positions_m.get(j)) else {
        return false;
    };
    let v = |k: usize| s.velocities_mps.get(k).copied().unwrap_or_default();
    let from_j_to_i = (pi - pj).normalize_or_zero();
    contact_at_fault(v(i), from_j_to_i) || contact_at_fault(v(j), -from_j_to_i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample<'a>(t: f64, clear: &'a [f64], gap: f64, sides: &'a [(f64, f64)]) -> StepSample<'a> {
        StepSample {
            time_s: t,
            clearances_m: clear,
            normals: &[],
            positions_m: &[],
            velocities_mps: &[],
            robot_gaps_m: &[],
            follower_gap_m: gap,
            sides_m: sides,
            sides_in_slots: &[],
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
    fn a_contact_is_at_fault_when_the_robot_drove_into_the_surface() {
        let up = DVec2::Y;
        assert!(contact_at_fault(DVec2::new(0.01, -0.02), up));
        assert!(
            !contact_at_fault(DVec2::new(0.03, 0.0), up),
            "sliding along"
        );
        assert!(!contact_at_fault(DVec2::ZERO, up), "braked");
        assert!(!contact_at_fault(DVec2::new(0.0, 0.05), up), "retreating");
        // Two robots: the first driven into, the second touching while it retreats.
        let mut m = MetricsAccumulator::new(2);
        let positions = [DVec2::ZERO, DVec2::new(0.3, 0.0)];
        let step = |m: &mut MetricsAccumulator, t: f64, clear: [f64; 2], v: [DVec2; 2], gap| {
            m.observe(&StepSample {
                normals: &[up, up],
                positions_m: &positions,
                velocities_mps: &v,
                robot_gaps_m: &[gap],
                ..sample(t, &clear, 0.0, &[])
            });
        };
        let still = DVec2::ZERO;
        step(
            &mut m,
            0.1,
            [-0.01, 0.1],
            [DVec2::new(0.0, -0.03), still],
            0.1,
        );
        step(
            &mut m,
            0.2,
            [0.1, -0.01],
            [still, DVec2::new(0.0, 0.05)],
            0.1,
        );
        assert_eq!((m.collisions(), m.collisions_at_fault()), (2, 1));
        assert_eq!(m.passive_collisions(), 1);
        // A pair: the second robot drives toward the first (along -x): its fault.
        step(
            &mut m,
            0.3,
            [0.1, 0.1],
            [still, DVec2::new(-0.02, 0.0)],
            -0.001,
        );
        assert_eq!((m.robot_collisions(), m.collisions_at_fault()), (1, 2));
        // Next contact of the pair with both backing apart: passive.
        step(&mut m, 0.4, [0.1, 0.1], [still, still], 0.01);
        step(
            &mut m,
            0.5,
            [0.1, 0.1],
            [DVec2::new(-0.02, 0.0), DVec2::new(0.02, 0.0)],
            -0.001,
        );
        assert_eq!((m.robot_collisions(), m.collisions_at_fault()), (2, 2));
        assert_eq!(m.passive_collisions(), 2);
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
        // No side was marked as held in the slots: that figure has no sample.
        assert_eq!(m.formation_rms_in_slots_m(), 0.0);
    }

    #[test]
    fn the_in_slots_figure_counts_only_sides_held_in_the_slots() {
        let mut m = MetricsAccumulator::new(1);
        // The second side has a robot in line: counted in the whole figure only.
        m.observe(&StepSample {
            sides_in_slots: &[true, false],
            ..sample(
                FORMATION_TRANSIENT_S + 1.0,
                &[1.0],
                0.0,
                &[(1.03, 1.0), (1.5, 1.0)],
            )
        });
        assert!((m.formation_rms_in_slots_m() - 0.03).abs() < 1e-12);
        let whole = ((0.03f64.powi(2) + 0.5f64.powi(2)) / 2.0).sqrt();
        assert!((m.formation_rms_error_m() - whole).abs() < 1e-12);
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
