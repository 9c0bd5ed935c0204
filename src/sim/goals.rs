//! The followers' goal points, step by step: each follower's formation slot, or its place in
//! line behind the leader where the slot is blocked, with the goal point's velocity.

use super::followers::{self, Goal, Slots};
use super::world::{GUARD_RANGE_M, World};
use crate::panel::Body;
use glam::DVec2;

/// Every follower's goal this step and how fast it moves.
#[derive(Clone, Debug)]
pub struct FollowerGoals {
    slots: Slots,
    /// `None` for the leader.
    goals: Vec<Option<Goal>>,
    /// Each goal point's velocity over the last step (m/s).
    velocities_mps: Vec<DVec2>,
}

impl FollowerGoals {
    /// Goals for the world's robots and formation (none are set before the first update).
    pub fn new(world: &World) -> Self {
        let n = world.robots.len();
        FollowerGoals {
            slots: Slots::new(&world.robots, &world.scenario.formation.distances),
            goals: vec![None; n],
            velocities_mps: vec![DVec2::ZERO; n],
        }
    }

    /// Update every follower's goal for the leader's pose and `leader_trail`, around the
    /// planning `bodies`, at `time_s`; `turn_frame` turns the formation frame toward the
    /// leader's heading over one step first.
    pub fn update(
        &mut self,
        world: &World,
        leader_trail: &[DVec2],
        bodies: &[Body],
        time_s: f64,
        turn_frame: bool,
    ) {
        let leader = world.robots[0];
        let dt = world.scenario.sim.dt;
        if turn_frame {
            self.slots.turn_toward(leader.theta, dt);
        }
        let margin = DVec2::splat(world.scenario.robot_radius + GUARD_RANGE_M * 0.5);
        let (lo, hi) = world.scenario.arena.corners();
        let free_area = (lo + margin, hi - margin);
        for i in 1..world.robots.len() {
            let goal = self
                .slots
                .goal(i, &leader, leader_trail, bodies, free_area, time_s);
            // The goal point's velocity feeds the tracking law; a switch between slot and line
            // is a jump, not a velocity.
            self.velocities_mps[i] = match (self.goals[i], goal) {
                (Some(Goal::Slot(a)), Goal::Slot(b)) | (Some(Goal::InLine(a)), Goal::InLine(b)) => {
                    (b - a) / dt
                }
                _ => DVec2::ZERO,
            };
            self.goals[i] = Some(goal);
        }
    }

    /// Each robot's goal (`None` for the leader and before the first update).
    pub fn goals(&self) -> &[Option<Goal>] {
        &self.goals
    }

    /// Velocity of follower `i`'s goal point over the last step (m/s).
    pub fn velocity_mps(&self, i: usize) -> DVec2 {
        self.velocities_mps.get(i).copied().unwrap_or(DVec2::ZERO)
    }

    /// Largest distance of any follower at `positions` from its goal point (m; 0 without
    /// followers).
    pub fn gap_m(&self, positions: &[DVec2]) -> f64 {
        self.goals
            .iter()
            .zip(positions)
            .filter_map(|(g, p)| g.map(|g| g.point().distance(*p)))
            .fold(0.0, f64::max)
    }

    /// Followers at `positions` within [`followers::ARRIVAL_TOLERANCE_M`] of their goals.
    pub fn followers_home(&self, positions: &[DVec2]) -> usize {
        self.goals
            .iter()
            .zip(positions)
            .filter(|(g, p)| {
                g.is_some_and(|g| g.point().distance(**p) <= followers::ARRIVAL_TOLERANCE_M)
            })
            .count()
    }

    /// Every follower at `positions` is home (see [`FollowerGoals::followers_home`]).
    pub fn all_home(&self, positions: &[DVec2]) -> bool {
        self.goals.iter().zip(positions).all(|(g, p)| {
            g.is_none_or(|g| g.point().distance(*p) <= followers::ARRIVAL_TOLERANCE_M)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open_world() -> World {
        let mut sc = crate::sim::presets::preset("paper-fig4").expect("preset");
        sc.obstacles.clear();
        // Clear of the arena's lower wall, where the slots would be squeezed in.
        for r in &mut sc.robots {
            r.position.y += 0.5;
        }
        World::new(sc)
    }

    #[test]
    fn goals_ride_with_the_leader_and_report_their_velocity() {
        let mut w = open_world();
        let mut g = FollowerGoals::new(&w);
        assert!(g.goals().iter().all(Option::is_none));
        let trail = vec![w.robots[0].position];
        g.update(&w, &trail, &[], 0.0, false);
        assert!(g.goals()[0].is_none());
        let before: Vec<DVec2> = (1..3)
            .map(|i| g.goals()[i].expect("goal").point())
            .collect();
        // The leader moves 1 cm straight ahead: the slots move with it, at 1 cm per step.
        let dt = w.scenario.sim.dt;
        let step = w.robots[0].heading() * 0.01;
        w.robots[0].position += step;
        let trail = vec![trail[0], w.robots[0].position];
        g.update(&w, &trail, &[], dt, false);
        for (i, b) in (1..3).zip(before) {
            let now = g.goals()[i].expect("goal");
            assert!(matches!(now, Goal::Slot(_)), "{now:?}");
            assert!((now.point() - b - step).length() < 1e-12);
            assert!((g.velocity_mps(i) - step / dt).length() < 1e-9);
        }
    }

    #[test]
    fn home_and_gap_measure_the_followers_against_their_goals() {
        let w = open_world();
        let mut g = FollowerGoals::new(&w);
        g.update(&w, &[w.robots[0].position], &[], 0.0, false);
        let mut at_goals: Vec<DVec2> = (0..3)
            .map(|i| g.goals()[i].map_or(w.robots[0].position, |x| x.point()))
            .collect();
        assert_eq!(g.gap_m(&at_goals), 0.0);
        assert_eq!(g.followers_home(&at_goals), 2);
        assert!(g.all_home(&at_goals));
        at_goals[2].x += followers::ARRIVAL_TOLERANCE_M * 2.0;
        assert!((g.gap_m(&at_goals) - followers::ARRIVAL_TOLERANCE_M * 2.0).abs() < 1e-12);
        assert_eq!(g.followers_home(&at_goals), 1);
        assert!(!g.all_home(&at_goals));
    }
}
