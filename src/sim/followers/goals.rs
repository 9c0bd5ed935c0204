//! The followers' goal points, step by step: each follower's formation slot, or its place in
//! line behind the leader where the slot is blocked, with the goal point's velocity.

use super::goal::Goal;
use super::slots::Slots;
use crate::panel::Body;
use crate::sensor::guard::GUARD_RANGE_M;
use crate::sim::world::World;
use glam::DVec2;

/// A follower within this distance of its goal point has arrived (m).
pub const ARRIVAL_TOLERANCE_M: f64 = 0.10;

/// Every follower's goal this step and how fast it moves.
#[derive(Clone, Debug)]
pub struct FollowerGoals {
    slots: Slots,
    /// `None` for the leader.
    goals: Vec<Option<Goal>>,
    /// Each goal point's velocity over the last step (m/s).
    velocities_mps: Vec<DVec2>,
    /// When slots were last traded (s).
    last_trade_s: Option<f64>,
}

/// How the formation frame turns in a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameTurn {
    /// It keeps its heading.
    Hold,
    /// Toward the leader's heading (en route).
    LeaderHeading,
    /// So that the slots lie where the followers are (once the leader waits at the target,
    /// its heading means nothing: it may have arrived sideways or backwards, and slots laid
    /// out behind it could fall outside the arena or across an obstacle).
    TowardFollowers,
}

/// Followers trade slots only when that shortens their summed way by this much (m).
pub const TRADE_GAIN_M: f64 = 0.05;
/// Followers consider trading slots at most this often (s).
pub const TRADE_EVERY_S: f64 = 1.0;

impl FollowerGoals {
    /// Goals for the world's robots and formation (none are set before the first update).
    pub fn new(world: &World) -> Self {
        let n = world.robots.len();
        FollowerGoals {
            slots: Slots::new(&world.robots, &world.scenario.formation.distances),
            goals: vec![None; n],
            velocities_mps: vec![DVec2::ZERO; n],
            last_trade_s: None,
        }
    }

    /// Update every follower's goal for the leader's pose and `leader_trail`, around the
    /// planning `bodies`, at `time_s`; `turn` turns the formation frame over one step first.
    /// `positions` are the robots' positions in `world`.
    pub fn update(
        &mut self,
        world: &World,
        positions: &[DVec2],
        leader_trail: &[DVec2],
        bodies: &[Body],
        time_s: f64,
        turn: FrameTurn,
    ) {
        let leader = world.robots[0];
        let dt = world.scenario.sim.dt;
        match turn {
            FrameTurn::Hold => {}
            FrameTurn::LeaderHeading => self.slots.turn_toward(leader.theta, dt),
            FrameTurn::TowardFollowers => {
                if let Some(theta) = self.slots.heading_toward(positions) {
                    self.slots.turn_toward(theta, dt);
                }
            }
        }
        // A follower whose place in line changed has a goal that jumps: no velocity this step.
        for i in self.slots.order_line(positions, leader_trail) {
            self.goals[i] = None;
        }
        // The frame turns toward the followers exactly while the leader waits at the target.
        let settling = turn == FrameTurn::TowardFollowers;
        let margin = DVec2::splat(world.scenario.robot_radius + GUARD_RANGE_M * 0.5);
        let (lo, hi) = world.scenario.arena.corners();
        let free_area = (lo + margin, hi - margin);
        for i in 1..world.robots.len() {
            let goal = self.slots.goal(
                i,
                &leader,
                leader_trail,
                bodies,
                free_area,
                time_s,
                settling,
            );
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

    /// Once the leader waits at the target, let followers trade slots where that shortens
    /// their way: every pair whose straight-line distances to the swapped slots sum to at
    /// least [`TRADE_GAIN_M`] less is swapped, until no pair gains (at most once per
    /// [`TRADE_EVERY_S`]). The robots are alike, so the formation's shape is unchanged;
    /// without this two followers that arrive on each other's side block each other.
    /// Returns whether any slot changed hands.
    pub fn trade_slots(&mut self, world: &World, positions: &[DVec2], time_s: f64) -> bool {
        if self
            .last_trade_s
            .is_some_and(|t| time_s - t < TRADE_EVERY_S - 1e-9)
        {
            return false;
        }
        self.last_trade_s = Some(time_s);
        let leader = world.robots[0];
        let n = positions.len();
        let mut traded = false;
        // Each swap lowers the total distance by at least TRADE_GAIN_M, so this ends.
        for _ in 0..n * n {
            let mut best: Option<(f64, usize, usize)> = None;
            for i in 1..n {
                for j in i + 1..n {
                    let (si, sj) = (self.slots.slot(&leader, i), self.slots.slot(&leader, j));
                    let now = positions[i].distance(si) + positions[j].distance(sj);
                    let swapped = positions[i].distance(sj) + positions[j].distance(si);
                    let gain = now - swapped;
                    if gain >= TRADE_GAIN_M && best.is_none_or(|b| gain > b.0) {
                        best = Some((gain, i, j));
                    }
                }
            }
            let Some((_, i, j)) = best else { break };
            self.slots.swap(i, j);
            // A traded goal jumps: it has no velocity this step.
            self.goals[i] = None;
            self.goals[j] = None;
            traded = true;
        }
        traded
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

    /// Followers at `positions` within [`ARRIVAL_TOLERANCE_M`] of their goals.
    pub fn followers_home(&self, positions: &[DVec2]) -> usize {
        self.goals
            .iter()
            .zip(positions)
            .filter(|(g, p)| g.is_some_and(|g| g.point().distance(**p) <= ARRIVAL_TOLERANCE_M))
            .count()
    }

    /// Every follower at `positions` is home (see [`FollowerGoals::followers_home`]).
    pub fn all_home(&self, positions: &[DVec2]) -> bool {
        self.goals
            .iter()
            .zip(positions)
            .all(|(g, p)| g.is_none_or(|g| g.point().distance(*p) <= ARRIVAL_TOLERANCE_M))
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
        g.update(&w, &w.positions(), &trail, &[], 0.0, FrameTurn::Hold);
        assert!(g.goals()[0].is_none());
        let before: Vec<DVec2> = (1..3)
            .map(|i| g.goals()[i].expect("goal").point())
            .collect();
        // The leader moves 1 cm straight ahead: the slots move with it, at 1 cm per step.
        let dt = w.scenario.sim.dt;
        let step = w.robots[0].heading() * 0.01;
        w.robots[0].position += step;
        let trail = vec![trail[0], w.robots[0].position];
        g.update(&w, &w.positions(), &trail, &[], dt, FrameTurn::Hold);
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
        g.update(
            &w,
            &w.positions(),
            &[w.robots[0].position],
            &[],
            0.0,
            FrameTurn::Hold,
        );
        let mut at_goals: Vec<DVec2> = (0..3)
            .map(|i| g.goals()[i].map_or(w.robots[0].position, |x| x.point()))
            .collect();
        assert_eq!(g.gap_m(&at_goals), 0.0);
        assert_eq!(g.followers_home(&at_goals), 2);
        assert!(g.all_home(&at_goals));
        at_goals[2].x += ARRIVAL_TOLERANCE_M * 2.0;
        assert!((g.gap_m(&at_goals) - ARRIVAL_TOLERANCE_M * 2.0).abs() < 1e-12);
        assert_eq!(g.followers_home(&at_goals), 1);
        assert!(!g.all_home(&at_goals));
    }
}
