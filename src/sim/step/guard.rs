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
                clear_of_movers: ctx.clear_of_movers.get(i).copied().unwrap_or(true),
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
    /// No mover is near the robot, now or soon ([`super::context::clear_of_movers`]): its
    /// heading rate may be fed forward.
    pub clear_of_movers: bool,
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
/// heading rate fed forward where the intent asks for it and no mover is near.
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
            // Fed forward only clear of movers (see `clear_of_movers` for why).
            if intent.feed_heading_rate && input.clear_of_movers {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::steer;

    /// A follower whose intent heading has turned at 0.1 rad/s for 2 s, clear of every surface:
    /// its command clear of movers or near one (`clear_of_movers`), with `evasion` (zero or
    /// none: the robot does not evade).
    fn commands_after_a_steady_turn(
        evasion: Option<DVec2>,
        clear_of_movers: bool,
    ) -> (Command, Command) {
        let control = Control::default();
        let robot = Unicycle {
            position: DVec2::ZERO,
            theta: 0.2,
        };
        let dt_s = 0.05;
        let mut rate = HeadingRate::default();
        let mut last = Command::default();
        for k in 0..=40 {
            let intent = Intent {
                velocity_mps: DVec2::from_angle(0.1 * dt_s * k as f64) * 0.03,
                gain: control.k_follower,
                max_speed_mps: control.max_speed,
                feed_heading_rate: true,
            };
            let input = GuardInput {
                contacts: &[],
                evasion,
                clear_of_movers,
                control: &control,
                dt_s,
            };
            last = guard_and_steer(&robot, &intent, &input, &mut rate);
        }
        let desired = DVec2::from_angle(0.1 * dt_s * 40.0) * 0.03;
        let plain = steer(
            robot.theta,
            desired,
            control.k_follower,
            control.max_speed,
            control.max_turn_rate,
        );
        (last, plain)
    }

    #[test]
    fn the_heading_rate_is_fed_forward_clear_of_movers_only() {
        // The filtered rate after 2 s (8 time constants) is within 0.1 % of 0.1 rad/s.
        for (evasion, world) in [(None, "still world"), (Some(DVec2::ZERO), "movers far")] {
            let (fed, plain) = commands_after_a_steady_turn(evasion, true);
            assert!(
                (fed.w_radps - plain.w_radps - 0.1).abs() < 1e-3,
                "{world}: {fed:?} against the paper's law {plain:?}"
            );
        }
        let (near, plain) = commands_after_a_steady_turn(Some(DVec2::ZERO), false);
        assert_eq!(near, plain, "near a mover the paper's law steers");
    }
}
