//! The step's context: what the stages of one step read of the world and the plan, gathered
//! once at its start (the robots' positions, the followers' delayed flow, the walls' motion,
//! the evasions and what each robot's guard senses).

use crate::geometry::Shape;
use crate::panel::{Flow, RigidMotion};
use crate::sensor::{Sensing, guard};
use crate::sim::plan::{ContourMotions, Replanner};
use crate::sim::world::{World, evasion};
use glam::DVec2;
use std::sync::Arc;

/// What every stage of one step reads, as it was when the step began.
pub(crate) struct StepContext {
    /// Every robot's position (m); the leader first.
    pub positions: Vec<DVec2>,
    /// The flow the followers act on: the leader's, `sim.follower_delay` old.
    pub follower_flow: Arc<Flow>,
    /// Each planning body's wall motion, in flow units (empty in a still world).
    pub wall_motions: Vec<RigidMotion>,
    /// Each robot's evasive velocity (m/s; empty in a still world).
    pub evasions: Vec<DVec2>,
    /// Each robot is clear of every mover, now and over the feed-forward horizon (see
    /// [`clear_of_movers`]; all true in a still world).
    pub clear_of_movers: Vec<bool>,
    /// What each robot's proximity guard senses: `(gap, away)` pairs.
    pub contacts: Vec<Vec<(f64, DVec2)>>,
    /// The leader had arrived by the end of the last step.
    pub leader_arrived: bool,
}

impl StepContext {
    /// The context of a step that starts at `time_s`.
    pub(crate) fn gather(
        world: &World,
        sensing: &Sensing,
        plan: &Replanner,
        time_s: f64,
        leader_arrived: bool,
    ) -> Self {
        let sc = &world.scenario;
        let positions = world.positions();
        let follower_flow = plan.delayed_flow(time_s, sc.sim.follower_delay);
        let evasions = if world.has_moving_obstacles() {
            evasion::evasion_velocities(world)
        } else {
            Vec::new()
        };
        let clear_of_movers = positions
            .iter()
            .map(|&p| clear_of_movers(world, p))
            .collect();
        // The walls' motion is the same for every follower's own flow this step: once, here.
        let truth = true_motions(world, sensing);
        let wall_motions =
            plan.wall_motions(contour_motions(sensing, &truth), sc.control.speed_gain);
        let obstacles: Vec<Shape> = world.true_shapes();
        let contacts = (0..positions.len())
            .map(|i| guard::robot_contacts(&obstacles, &sc.arena, &positions, i, sc.robot_radius))
            .collect();
        StepContext {
            positions,
            follower_flow,
            wall_motions,
            evasions,
            clear_of_movers,
            contacts,
            leader_arrived,
        }
    }
}

/// A robot this far from every mover, now and [`FEED_FORWARD_HORIZON_S`] ahead, steers with its
/// intent's heading rate fed forward (m).
pub const FEED_FORWARD_CLEARANCE_M: f64 = 0.5;
/// How far ahead [`clear_of_movers`] looks (s).
pub const FEED_FORWARD_HORIZON_S: f64 = 4.0;

/// True when a robot at `p` in `world` is more than [`FEED_FORWARD_CLEARANCE_M`] from every
/// mover, now and [`FEED_FORWARD_HORIZON_S`] ahead (always in a still world). Near a mover
/// quicker turns put followers where the safety filter's backup horizon did not expect them
/// (two passive contacts in 1000 scenes at 1.0x movers with the rate fed forward everywhere,
/// none with the paper's law), so there the paper's law steers.
pub(crate) fn clear_of_movers(world: &World, p: DVec2) -> bool {
    evasion::mover_clearance(world, p, FEED_FORWARD_HORIZON_S) > FEED_FORWARD_CLEARANCE_M
}

/// The obstacles' true motions, where the plan may know them: with a known map, while the
/// sensing tracks motion (empty otherwise).
pub(crate) fn true_motions(world: &World, sensing: &Sensing) -> Vec<RigidMotion> {
    if sensing.tracking() && sensing.known_map() {
        world.wall_motions()
    } else {
        Vec::new()
    }
}

/// How the planning contours move, as the plan may know it: still unless the sensing tracks
/// motion; then the obstacles' true motions `truth` with a known map (see [`true_motions`]),
/// the tracker's estimates otherwise.
pub(crate) fn contour_motions<'a>(
    sensing: &'a Sensing,
    truth: &'a [RigidMotion],
) -> ContourMotions<'a> {
    if !sensing.tracking() {
        ContourMotions::Still
    } else if sensing.known_map() {
        ContourMotions::Known(truth)
    } else {
        ContourMotions::Tracked(sensing.contour_motions())
    }
}
