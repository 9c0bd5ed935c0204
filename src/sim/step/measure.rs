//! The measure stage: the step's contribution to the run's metrics (contacts, clearance,
//! formation error, follower gaps) and, when the run is recorded, its line of the log.

use crate::robot::Command;
use crate::sim::followers::{FollowerGoals, Goal};
use crate::sim::metrics::{MetricsAccumulator, StepRecord, StepSample};
use crate::sim::world::World;
use glam::DVec2;

/// What the measure stage found in a step, for its log line.
pub(crate) struct Measured {
    /// Current length of each formation pair (m), in `formation.distances` order.
    pub sides_m: Vec<f64>,
    /// Smallest gap between any robot body and any true obstacle (m).
    pub clearance_m: f64,
}

/// Fold the step that ended at `time_s` (robots at `positions`, driven by `commands`) into
/// `totals`.
pub(crate) fn run(
    totals: &mut MetricsAccumulator,
    world: &World,
    commands: &[Command],
    goals: &FollowerGoals,
    positions: &[DVec2],
    time_s: f64,
    leader_arrived: bool,
) -> Measured {
    let sc = &world.scenario;
    let clearances: Vec<f64> = positions.iter().map(|&p| world.clearance(p)).collect();
    let normals: Vec<DVec2> = positions.iter().map(|&p| world.outward_normal(p)).collect();
    let velocities: Vec<DVec2> = world
        .robots
        .iter()
        .zip(commands)
        .map(|(r, c)| c.v_mps * r.heading())
        .collect();
    let sides: Vec<(f64, f64)> = sc
        .formation
        .distances
        .iter()
        .map(|&(i, j, want)| (positions[i].distance(positions[j]), want))
        .collect();
    let holds = |k: usize| k == 0 || matches!(goals.goals().get(k), Some(Some(Goal::Slot(_))));
    let sides_in_slots: Vec<bool> = sc
        .formation
        .distances
        .iter()
        .map(|&(i, j, _)| holds(i) && holds(j))
        .collect();
    let two_radii = 2.0 * sc.robot_radius;
    let robot_gaps: Vec<f64> = (0..positions.len())
        .flat_map(|i| (i + 1..positions.len()).map(move |j| (i, j)))
        .map(|(i, j)| positions[i].distance(positions[j]) - two_radii)
        .collect();
    let clearance_m = totals.observe(&StepSample {
        time_s,
        clearances_m: &clearances,
        normals: &normals,
        positions_m: positions,
        velocities_mps: &velocities,
        robot_gaps_m: &robot_gaps,
        follower_gap_m: goals.gap_m(positions),
        sides_m: &sides,
        sides_in_slots: &sides_in_slots,
        en_route: !leader_arrived,
    });
    Measured {
        sides_m: sides.iter().map(|s| s.0).collect(),
        clearance_m,
    }
}

/// The log line of the step that ended at `time_s` in `world`, driven by `commands`
/// (`replanned`: a refactorising re-plan happened in it).
pub(crate) fn record(
    world: &World,
    commands: &[Command],
    measured: Measured,
    time_s: f64,
    replanned: bool,
) -> StepRecord {
    StepRecord {
        time_s,
        poses: world
            .robots
            .iter()
            .map(|r| [r.position.x, r.position.y, r.theta])
            .collect(),
        commands: commands.iter().map(|c| [c.v_mps, c.w_radps]).collect(),
        distances_m: measured.sides_m,
        clearance_m: measured.clearance_m,
        replanned,
    }
}
