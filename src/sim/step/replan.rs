//! The sense-and-re-plan stage: the sensing observes the world as it is after the step (when a
//! scan is due, or at once after an edit) and the re-planner takes the observation in.

use super::context::{contour_motions, true_motions};
use crate::error::Result;
use crate::sensor::{Sensing, Surroundings};
use crate::sim::plan::{ReplanEvent, Replanner};
use crate::sim::world::World;

/// Sense `world` at step `step_index` (time `time_s`) and re-plan; a refactorising re-plan is
/// logged in `events`. The flows the followers can no longer act on are forgotten.
pub(crate) fn run(
    world: &World,
    sensing: &mut Sensing,
    plan: &mut Replanner,
    events: &mut Vec<ReplanEvent>,
    step_index: u64,
    time_s: f64,
) -> Result<()> {
    let sc = &world.scenario;
    if !sensing.scan_due(step_index) {
        plan.forget_flows_before(time_s, sc.sim.follower_delay);
        return Ok(());
    }
    let obstacles = world.true_shapes();
    let positions = world.positions();
    let leader = world.robots[0];
    let around = Surroundings {
        obstacles: &obstacles,
        arena: &sc.arena,
        robots: &positions,
        leader_theta: leader.theta,
        target: sc.target.0,
        moving: world.has_moving_obstacles(),
    };
    let observation = sensing.observe(&around, step_index, time_s);
    let result = if observation.is_some() {
        let truth = true_motions(world, sensing);
        plan.update(
            sc,
            observation,
            leader.position,
            contour_motions(sensing, &truth),
            time_s,
        )
    } else {
        Ok(None)
    };
    plan.forget_flows_before(time_s, sc.sim.follower_delay);
    events.extend(result?);
    Ok(())
}
