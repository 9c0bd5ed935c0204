//! The guard-and-steer stage: each robot's intent through the short-range proximity guard
//! (its inward part removed near a surface, the evasion from approaching movers added) and the
//! steering law, into a unicycle command. A pure function of the step's context.

use super::context::StepContext;
use super::intents::Intent;
use crate::robot::{Command, Unicycle, safe_speed, slide, steer, steer_either_way};
use crate::sensor::guard::GUARD_RANGE_M;
use crate::sim::scenario::Control;
use glam::DVec2;

/// Clearance the guard never lets a robot go below (m).
pub const GUARD_MIN_CLEARANCE_M: f64 = 0.005;

/// Every robot's command for `intents` (the leader first).
pub(crate) fn run(
    ctx: &StepContext,
    robots: &[Unicycle],
    intents: &[Intent],
    control: &Control,
) -> Vec<Command> {
    robots
        .iter()
        .zip(intents)
        .enumerate()
        .map(|(i, (robot, intent))| {
            guard_and_steer(
                robot,
                intent,
                &ctx.contacts[i],
                ctx.evasions.get(i).copied(),
                control,
            )
        })
        .collect()
}

/// The command for a robot in state `robot` that wants `intent`, whose guard senses
/// `contacts` (`(gap, away)` pairs) and that must evade approaching movers at `evasion` (m/s;
/// `None` in a still world).
///
/// The intent loses its part into every surface within [`GUARD_RANGE_M`]; the evasion is
/// added; an evading robot may drive backwards ([`steer_either_way`]), the others steer
/// forwards with their speed capped by the clearance ahead ([`safe_speed`]).
pub(crate) fn guard_and_steer(
    robot: &Unicycle,
    intent: &Intent,
    contacts: &[(f64, DVec2)],
    evasion: Option<DVec2>,
    control: &Control,
) -> Command {
    let mut desired = slide(
        intent.velocity_mps,
        contacts,
        GUARD_RANGE_M,
        GUARD_MIN_CLEARANCE_M,
    );
    if let Some(evade) = evasion {
        desired += evade;
    }
    if evasion.is_some_and(|v| v != DVec2::ZERO) {
        steer_either_way(
            robot.theta,
            desired,
            intent.max_speed_mps,
            control.max_turn_rate,
            contacts,
            (GUARD_RANGE_M, GUARD_MIN_CLEARANCE_M),
        )
    } else {
        let mut cmd = steer(
            robot.theta,
            desired,
            intent.gain,
            intent.max_speed_mps,
            control.max_turn_rate,
        );
        cmd.v_mps = safe_speed(
            cmd.v_mps,
            robot.heading(),
            contacts,
            control.max_speed,
            GUARD_RANGE_M,
            GUARD_MIN_CLEARANCE_M,
        );
        cmd
    }
}
