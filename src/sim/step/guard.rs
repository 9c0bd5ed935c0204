//! The guard-and-steer stage: each robot's intent through the short-range proximity guard
//! (its inward part removed near a surface, the evasion from approaching movers added) and the
//! steering law, into a unicycle command. A pure function of the step's context.

use super::context::StepContext;
use super::intents::Intent;
use crate::robot::{
    Command, HeadingRate, Unicycle, safe_speed, slide, steer_either_way, steer_turning,
};
use crate::sensor::guard::GUARD_RANGE_M;
use crate::sim::scenario::Control;
use glam::DVec2;

/// Clearance the guard never lets a robot go below (m).
pub const GUARD_MIN_CLEARANCE_M: f64 = 0.005;

/// Every robot's command for `intents` (the leader first). `heading_rates` holds the rate of
/// each robot's intent heading from the last step and is updated with this step's.
pub(crate) fn run(
    ctx: &StepContext,
    robots: &[Unicycle],
    intents: &[Intent],
    control: &Control,
    heading_rates: &mut Vec<HeadingRate>,
    dt_s: f64,
) -> Vec<Command> {
    heading_rates.resize(robots.len(), HeadingRate::default());
    robots
        .iter()
        .zip(intents)
        .zip(heading_rates.iter_mut())
        .enumerate()
        .map(|(i, ((robot, intent), heading_rate))| {
            let guarded = GuardInput {
                contacts: &ctx.contacts[i],
                evasion: ctx.evasions.get(i).copied(),
                control,
                dt_s,
            };
            guard_and_steer(robot, intent, &guarded, heading_rate)
        })
        .collect()
}

/// What the guard and the steering law read for one robot besides its state and intent.
pub(crate) struct GuardInput<'a> {
    /// `(gap, away)` pairs of the surfaces the guard senses.
    pub contacts: &'a [(f64, DVec2)],
    /// The evasion from approaching movers (m/s; `None` in a still world).
    pub evasion: Option<DVec2>,
    /// The control limits.
    pub control: &'a Control,
    /// The step (s).
    pub dt_s: f64,
}

/// The command for a robot in state `robot` that wants `intent`, with the guard's `input`;
/// `heading_rate` is the rate of its intent's heading, updated here.
///
/// The intent loses its part into every surface within [`GUARD_RANGE_M`]; the evasion is
/// added; an evading robot may drive backwards ([`steer_either_way`]), the others steer
/// forwards with their speed capped by the clearance ahead ([`safe_speed`]), with the intent's
/// heading rate fed forward where the intent asks for it.
pub(crate) fn guard_and_steer(
    robot: &Unicycle,
    intent: &Intent,
    input: &GuardInput,
    heading_rate: &mut HeadingRate,
) -> Command {
    let control = input.control;
    let mut desired = slide(
        intent.velocity_mps,
        input.contacts,
        GUARD_RANGE_M,
        GUARD_MIN_CLEARANCE_M,
    );
    if let Some(evade) = input.evasion {
        desired += evade;
    }
    // The rate of the intent's heading, before the guard: the guard's turn along a surface it
    // slides the robot on is a correction, and fed forward it would turn the robot toward the
    // surface's bend ahead of the correction (measured: a thin-wall follower 8 mm off the wall
    // instead of 18). Updated every step, so the estimate is current when a robot stops
    // evading.
    let v = intent.velocity_mps;
    let intent_heading = (v.length() > 1e-12).then(|| v.y.atan2(v.x));
    let rate_radps = heading_rate.update(intent_heading, input.dt_s);
    if input.evasion.is_some_and(|v| v != DVec2::ZERO) {
        steer_either_way(
            robot.theta,
            desired,
            intent.max_speed_mps,
            control.max_turn_rate,
            input.contacts,
            (GUARD_RANGE_M, GUARD_MIN_CLEARANCE_M),
        )
    } else {
        let mut cmd = steer_turning(
            robot.theta,
            desired,
            intent.gain,
            if intent.feed_heading_rate {
                rate_radps
            } else {
                0.0
            },
            intent.max_speed_mps,
            control.max_turn_rate,
        );
        cmd.v_mps = safe_speed(
            cmd.v_mps,
            robot.heading(),
            input.contacts,
            control.max_speed,
            GUARD_RANGE_M,
            GUARD_MIN_CLEARANCE_M,
        );
        cmd
    }
}
