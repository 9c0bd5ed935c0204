//! The intents stage: what each robot wants to do this step, before the guard and the
//! steering law: the leader's planner velocity and each follower's law.

use super::context::StepContext;
use crate::robot::FormationPotential;
use crate::sim::PlannerKind;
use crate::sim::followers::{FollowerGoals, LawInput, follower_velocity};
use crate::sim::plan::flow_probe::flow_or_escape;
use crate::sim::plan::{Replanner, apf};
use crate::sim::scenario::FollowerLaw;
use crate::sim::world::World;
use glam::DVec2;

/// What a robot wants this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Intent {
    /// Desired planar velocity (m/s), before the guard and saturation.
    pub velocity_mps: DVec2,
    /// Heading gain of the steering law.
    pub gain: f64,
    /// Speed cap (m/s).
    pub max_speed_mps: f64,
    /// Steer with the desired heading's rate fed forward ([`crate::robot::steer_turning`]):
    /// the slot-flow followers, whose paper gain trails every bend; the leader and eq. (20)
    /// followers keep the paper's law, and so does every robot near a mover (the guard reads
    /// this only clear of movers: [`super::context::clear_of_movers`]).
    pub feed_heading_rate: bool,
}

/// The parts of the simulation the intents stage reads.
pub(crate) struct Planners<'a> {
    /// The leader's planner.
    pub kind: PlannerKind,
    /// The plan: the leader's flow and the bodies.
    pub plan: &'a Replanner,
    /// The followers' goals.
    pub goals: &'a FollowerGoals,
    /// The formation potential of eq. (20).
    pub formation: &'a FormationPotential,
}

/// Every robot's intent, the leader first. `kept` holds each follower's circulations of its
/// own flow from the last step; the followers that ride one replace theirs.
pub(crate) fn run(
    ctx: &StepContext,
    world: &World,
    planners: &Planners,
    kept: &mut [Vec<f64>],
) -> Vec<Intent> {
    let ctl = &world.scenario.control;
    let input = LawInput {
        scenario: &world.scenario,
        plan: planners.plan,
        goals: planners.goals,
        formation: planners.formation,
        robots: &world.robots,
        positions: &ctx.positions,
        follower_flow: &ctx.follower_flow,
        wall_motions: &ctx.wall_motions,
        leader_arrived: ctx.leader_arrived,
        still_world: !world.has_moving_obstacles(),
    };
    (0..world.robots.len())
        .map(|i| {
            if i == 0 {
                Intent {
                    velocity_mps: leader_velocity(ctx, world, planners),
                    gain: ctl.k_leader,
                    max_speed_mps: ctl.max_speed * ctl.leader_speed_fraction.min(1.0),
                    feed_heading_rate: false,
                }
            } else {
                let mut none = Vec::new();
                let kept = kept.get_mut(i).unwrap_or(&mut none);
                Intent {
                    velocity_mps: follower_velocity(&input, i, kept),
                    gain: ctl.k_follower,
                    max_speed_mps: ctl.max_speed,
                    feed_heading_rate: ctl.follower_law == FollowerLaw::SlotFlow,
                }
            }
        })
        .collect()
}

/// Desired planar velocity of the leader from its planner (m/s, before saturation); zero
/// once it has arrived (it waits there for the followers).
fn leader_velocity(ctx: &StepContext, world: &World, planners: &Planners) -> DVec2 {
    if ctx.leader_arrived {
        return DVec2::ZERO;
    }
    let p = ctx.positions[0];
    let sc = &world.scenario;
    let k = sc.control.speed_gain;
    match planners.kind {
        PlannerKind::Flow => k * flow_or_escape(planners.plan.flow(), p),
        PlannerKind::Apf => {
            k * apf::velocity(
                p,
                sc.target.0,
                planners.plan.bodies(),
                sc.flow.freestream_speed.max(1.0),
            )
        }
    }
}
