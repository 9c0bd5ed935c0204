//! The safety stage: every robot's command (after the guard and the steering law, whichever
//! planner drives it) through the backup-horizon safety filter ([`crate::robot::safety`]), in
//! index order, each robot against the plans the others have committed to. See
//! `docs/safety.md` for the guarantee and its assumptions.
//!
//! What the filter is told: every obstacle's shape where it is now and, for a moving one, its
//! motion as the robots' short-range sensing reads it (the same reading the evasion uses, so
//! the velocity error is zero while an obstacle keeps its motion; a spinning obstacle is
//! predicted where its spin turns it, and a mover reflecting off the arena walls where the
//! world reflects it); the arena walls; the other robots' committed
//! plans: the new plan of a robot already filtered this step, the previous plan (shifted a
//! step) of the others.

use crate::robot::Command;
use crate::robot::safety::{self, Body, Hazard, Plan, SafetyConfig};
use crate::sim::world::World;

/// The filter's settings for the robots of `world`.
pub(crate) fn config(world: &World) -> SafetyConfig {
    let sc = &world.scenario;
    SafetyConfig::new(
        sc.sim.dt,
        sc.control.max_speed,
        sc.control.max_turn_rate,
        sc.robot_radius,
        sc.control.max_speed,
    )
}

/// The obstacles of `world` as the filter predicts them.
pub(crate) fn hazards(world: &World) -> Vec<Hazard> {
    let arena = world.scenario.arena.corners();
    world
        .scenario
        .obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let shape = o.shape();
            match world.obstacle_motion(k) {
                Some(m) => {
                    Hazard::spinning(&shape, m.center, m.velocity_mps, m.angular_velocity_radps)
                        .within(arena)
                }
                None => Hazard::still(Body::of_shape(&shape)),
            }
        })
        .collect()
}

/// Filter every robot's `desired` command, in index order; `plans` holds each robot's plan of
/// the step before and is replaced by this step's. Returns the commands to apply.
pub(crate) fn run(world: &World, desired: &[Command], plans: &mut [Option<Plan>]) -> Vec<Command> {
    let sc = &world.scenario;
    let arena = Some((sc.arena.min.0, sc.arena.max.0));
    safety::filter_robots(
        &world.robots,
        desired,
        plans,
        &hazards(world),
        arena,
        &config(world),
    )
    .into_iter()
    .map(|f| f.command)
    .collect()
}
