//! The integrate stage: every robot's unicycle dynamics under its command over one step, then
//! the moving obstacles' motion.

use crate::robot::Command;
use crate::sim::world::World;

/// Move the robots of `world` by `commands` over `dt_s`, then its obstacles. Returns the
/// leader's travel (m).
pub(crate) fn run(world: &mut World, commands: &[Command], dt_s: f64) -> f64 {
    let before = world.robots[0].position;
    for (robot, cmd) in world.robots.iter_mut().zip(commands) {
        robot.step(cmd.v_mps, cmd.w_radps, dt_s);
    }
    world.advance_obstacles(dt_s);
    before.distance(world.robots[0].position)
}
