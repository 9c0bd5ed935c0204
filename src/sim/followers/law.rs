//! The follower laws: what velocity each follower wants this step, before the guard and the
//! steering law. [`FollowerLaw::Paper`] is eq. (20) on the leader's (delayed) flow;
//! [`FollowerLaw::SlotFlow`] blends eq. (20) near the slot with the follower's own flow to its
//! goal point far from it or out of the leader's sight (see the module docs of
//! [`super`]), and tracks its place in line where the slot is blocked.

use super::goal::Goal;
use super::goals::FollowerGoals;
use super::own_flow::{OwnFlowQuery, own_flow};
use super::sight;
use crate::geometry;
use crate::panel::{Body, Flow, RigidMotion};
use crate::robot::{FormationPotential, Unicycle, slide};
use crate::sim::plan::Replanner;
use crate::sim::plan::flow_probe::flow_or_escape;
use crate::sim::scenario::{FollowerLaw, Scenario};
use glam::DVec2;

/// Beyond this distance from its goal point a follower in line rides its own flow alone (m).
pub const FLOW_BLEND_FAR_M: f64 = 0.30;
/// Within this distance a follower in line tracks its goal point alone (m).
pub const FLOW_BLEND_NEAR_M: f64 = 0.10;
/// Beyond this distance from its slot a follower in formation rides its own flow alone (m).
/// In formation eq. (20) holds the sides but not the triangle's orientation, so the blend
/// starts farther out than in line.
pub const SLOT_BLEND_FAR_M: f64 = 0.50;
/// Within this distance of its slot a follower in formation follows eq. (20) alone (m).
pub const SLOT_BLEND_NEAR_M: f64 = 0.25;
/// Proportional gain of the tracking law (1/s).
pub const TRACKING_GAIN_PER_S: f64 = 0.6;
/// Within this distance of a planning contour a follower's formation pull loses its inward
/// part (m).
pub const FORMATION_SLIDE_RANGE_M: f64 = 0.08;

/// What a follower law reads in a step.
#[derive(Clone, Copy)]
pub(crate) struct LawInput<'a> {
    /// The scenario (the control gains, the robots' radius).
    pub scenario: &'a Scenario,
    /// The plan: the current bodies and the factorisation the own flows are solved on.
    pub plan: &'a Replanner,
    /// The followers' goals this step.
    pub goals: &'a FollowerGoals,
    /// The formation potential of eq. (20).
    pub formation: &'a FormationPotential,
    /// Every robot's state at the start of the step; the leader first.
    pub robots: &'a [Unicycle],
    /// Their positions (m).
    pub positions: &'a [DVec2],
    /// The flow the followers act on (the leader's, delayed).
    pub follower_flow: &'a Flow,
    /// The walls' motion this step, in flow units (see [`Replanner::wall_motions`]).
    pub wall_motions: &'a [RigidMotion],
    /// The leader had arrived by the end of the last step (the formation is then fixed).
    pub leader_arrived: bool,
    /// No obstacle of the world moves (the formation pull is then [`FORMATION_STIFFNESS`]
    /// times eq. (20)'s).
    pub still_world: bool,
}

/// Desired planar velocity of follower `i` under the scenario's follower law (m/s, before
/// the guard). `kept` holds the circulations its own flow used last; the slot-flow law
/// replaces them with this step's where it rode its own flow (the follower keeps their sides).
pub(crate) fn follower_velocity(input: &LawInput, i: usize, kept: &mut Vec<f64>) -> DVec2 {
    let ctl = &input.scenario.control;
    match ctl.follower_law {
        FollowerLaw::Paper => {
            // Eq. (20), scaled to robot speed: G_i = k (q(p_i) - grad_i J).
            let q = flow_or_escape(input.follower_flow, input.positions[i]);
            ctl.speed_gain * (q - input.formation.gradient(input.positions, i))
        }
        FollowerLaw::SlotFlow => {
            let (desired, used) = slot_flow_velocity(input, i, kept);
            if let Some(used) = used {
                *kept = used;
            }
            desired
        }
    }
}

/// Desired planar velocity of follower `i` under the slot-flow law (m/s), and the
/// circulations of its own flow where it rode one.
///
/// In formation and in sight of the leader it is eq. (20) on the leader's flow; a follower
/// far from its slot, or with a body between it and the leader, rides its own flow to its
/// slot instead (blended by distance). In line it tracks its place behind the leader,
/// riding its own flow to it when far. `previous` are the circulations its own flow used last.
fn slot_flow_velocity(input: &LawInput, i: usize, previous: &[f64]) -> (DVec2, Option<Vec<f64>>) {
    let positions = input.positions;
    let bodies = input.plan.bodies();
    let p = positions[i];
    let Some(goal) = input.goals.goals()[i] else {
        return (DVec2::ZERO, None);
    };
    let ctl = &input.scenario.control;
    let (near, w) = match goal {
        // Once the leader waits at the target the formation is fixed: every follower
        // tracks its goal point, which eq. (20) alone would not bring it to (the sides
        // leave the triangle free to turn).
        Goal::Slot(point) | Goal::InLine(point) if input.leader_arrived => (
            tracking_velocity(input.goals.velocity_mps(i), p, point),
            flow_weight(p.distance(point), FLOW_BLEND_NEAR_M, FLOW_BLEND_FAR_M),
        ),
        Goal::Slot(slot) => {
            let q = flow_or_escape(input.follower_flow, p);
            // The formation pull may point into a planning contour (toward a leader beyond
            // an obstacle's corner): near one its inward part is removed, so only the flow,
            // which cannot enter, brings the follower close to a wall.
            let stiffness = if input.still_world {
                FORMATION_STIFFNESS
            } else {
                1.0
            };
            let pull = slide(
                -ctl.speed_gain * stiffness * input.formation.gradient(positions, i),
                &body_contacts(bodies, p, FORMATION_SLIDE_RANGE_M),
                FORMATION_SLIDE_RANGE_M,
                0.0,
            );
            let paper = ctl.speed_gain * q + pull;
            let w = sight::sight_weight(p, positions[0], bodies).max(flow_weight(
                p.distance(slot),
                SLOT_BLEND_NEAR_M,
                SLOT_BLEND_FAR_M,
            ));
            (paper, w)
        }
        Goal::InLine(point) => (
            tracking_velocity(input.goals.velocity_mps(i), p, point),
            flow_weight(p.distance(point), FLOW_BLEND_NEAR_M, FLOW_BLEND_FAR_M),
        ),
    };
    // Tracking a point in a straight line may cut a contour's corner: the same rule.
    let near = slide(
        near,
        &body_contacts(bodies, p, FORMATION_SLIDE_RANGE_M),
        FORMATION_SLIDE_RANGE_M,
        0.0,
    );
    if w <= 0.0 {
        return (near, None);
    }
    let others: Vec<DVec2> = positions
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .map(|(_, &q)| q)
        .collect();
    let query = OwnFlowQuery {
        position: p,
        goal: goal.point(),
        fallback_dir: input.robots[0].heading(),
        others: &others,
        previous,
        wall_motions: input.wall_motions,
    };
    match own_flow(input.plan, input.scenario, &query) {
        // Away from its goal a follower rides its streamline at full speed: where the
        // flow slows (beside a body, behind the formation) the speed would otherwise
        // follow it down and a late follower would crawl.
        Ok(own) => {
            let v = ctl.speed_gain * own.velocity;
            let v = v.normalize_or_zero() * v.length().max(ctl.max_speed);
            (v * w + near * (1.0 - w), Some(own.circulations))
        }
        Err(e) => {
            log::warn!("follower {i}: own flow unavailable ({e}); tracking its goal");
            (near, None)
        }
    }
}

/// How much stiffer than eq. (20)'s the slot-flow law's formation pull is in a still world. A
/// follower in formation rides the leader's flow at its own position, and beside a body that
/// flow is faster or slower than the leader's: the side settles where the pull makes up the
/// difference, so its error goes as one over the pull's gain. Doubled, paper-fig4's formation
/// RMS goes from 12.0 to 6.6 mm at the same run time. Among movers the paper's gain holds: the
/// stiffer pull, even gated to followers more than 1 m from every moving body, cost a contact
/// at fault and seven whole formations in 1000 scenes with movers up to the leader's speed
/// (`docs/safety.md`).
pub const FORMATION_STIFFNESS: f64 = 2.0;

/// `(distance, away)` pairs, as [`slide`] takes them, for the planning contours within `range_m`
/// of `p`: the distance to each contour (0 inside) and the unit vector from it to `p`.
fn body_contacts(bodies: &[Body], p: DVec2, range_m: f64) -> Vec<(f64, DVec2)> {
    bodies
        .iter()
        .filter_map(|b| {
            let (q, d) = geometry::closest_on_boundary(&b.contour, p);
            if d >= range_m {
                return None;
            }
            let inside = geometry::contains(&b.contour, p);
            let away = if inside { q - p } else { p - q }.try_normalize()?;
            Some((if inside { 0.0 } else { d }, away))
        })
        .collect()
}

/// Weight of the follower's own flow in its command at `distance_m` from its goal: 0 within
/// `near_m`, 1 beyond `far_m`, smooth between.
pub fn flow_weight(distance_m: f64, near_m: f64, far_m: f64) -> f64 {
    let t = ((distance_m - near_m) / (far_m - near_m)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The tracking command near a goal point: the goal point's own velocity plus a
/// proportional pull to it (m/s).
pub fn tracking_velocity(goal_velocity: DVec2, position: DVec2, goal: DVec2) -> DVec2 {
    goal_velocity + (goal - position) * TRACKING_GAIN_PER_S
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flow_weight_blends_smoothly() {
        assert_eq!(flow_weight(0.0, 0.1, 0.3), 0.0);
        assert_eq!(flow_weight(1.0, 0.1, 0.3), 1.0);
        assert!((flow_weight(0.2, 0.1, 0.3) - 0.5).abs() < 1e-12);
        assert!(flow_weight(0.15, 0.1, 0.3) < flow_weight(0.25, 0.1, 0.3));
    }
}
