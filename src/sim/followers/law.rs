//! What each robot wants to do this step, before the guard and the steering law: the leader's
//! planner velocity and the followers' slot-flow law (eq. (20) blended with their own flows).

use super::followers::{self, Goal};
use super::replanner::OwnFlowQuery;
use super::{PlannerKind, Simulation, apf, flow_or_escape, sight};
use crate::geometry;
use crate::panel::{Body, Flow, RigidMotion};
use crate::robot::slide;
use glam::DVec2;

impl Simulation {
    /// Desired planar velocity of follower `i` under the slot-flow law (m/s), and the
    /// circulations of its own flow where it rode one (kept for its next step).
    ///
    /// In formation and in sight of the leader it is eq. (20) on the leader's flow; a follower
    /// far from its slot, or with a body between it and the leader, rides its own flow to its
    /// slot instead (blended by distance). In line it tracks its place behind the leader,
    /// riding its own flow to it when far. `wall_motions` is this step's
    /// [`Replanner::wall_motions`](super::Replanner::wall_motions).
    pub(super) fn slot_flow_desired(
        &self,
        i: usize,
        positions: &[DVec2],
        follower_flow: &Flow,
        wall_motions: &[RigidMotion],
    ) -> (DVec2, Option<Vec<f64>>) {
        let p = positions[i];
        let Some(goal) = self.goals.goals()[i] else {
            return (DVec2::ZERO, None);
        };
        let ctl = &self.world.scenario.control;
        let (near, w) = match goal {
            // Once the leader waits at the target the formation is fixed: every follower
            // tracks its goal point, which eq. (20) alone would not bring it to (the sides
            // leave the triangle free to turn).
            Goal::Slot(point) | Goal::InLine(point) if self.leader_arrived_s.is_some() => (
                followers::tracking_velocity(self.goals.velocity_mps(i), p, point),
                followers::flow_weight(
                    p.distance(point),
                    followers::FLOW_BLEND_NEAR_M,
                    followers::FLOW_BLEND_FAR_M,
                ),
            ),
            Goal::Slot(slot) => {
                let q = flow_or_escape(follower_flow, p);
                // The formation pull may point into a planning contour (toward a leader beyond
                // an obstacle's corner): near one its inward part is removed, so only the flow,
                // which cannot enter, brings the follower close to a wall.
                let pull = slide(
                    -ctl.speed_gain * self.formation.gradient(positions, i),
                    &body_contacts(self.replanner.bodies(), p, FORMATION_SLIDE_RANGE_M),
                    FORMATION_SLIDE_RANGE_M,
                    0.0,
                );
                let paper = ctl.speed_gain * q + pull;
                let w = sight::sight_weight(p, positions[0], self.replanner.bodies()).max(
                    followers::flow_weight(
                        p.distance(slot),
                        followers::SLOT_BLEND_NEAR_M,
                        followers::SLOT_BLEND_FAR_M,
                    ),
                );
                (paper, w)
            }
            Goal::InLine(point) => (
                followers::tracking_velocity(self.goals.velocity_mps(i), p, point),
                followers::flow_weight(
                    p.distance(point),
                    followers::FLOW_BLEND_NEAR_M,
                    followers::FLOW_BLEND_FAR_M,
                ),
            ),
        };
        // Tracking a point in a straight line may cut a contour's corner: the same rule.
        let near = slide(
            near,
            &body_contacts(self.replanner.bodies(), p, FORMATION_SLIDE_RANGE_M),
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
            fallback_dir: self.world.robots[0].heading(),
            others: &others,
            previous: self.own_circulations.get(i).map_or(&[], Vec::as_slice),
            wall_motions,
        };
        match self.replanner.own_flow(&self.world, &query) {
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

    /// Desired planar velocity of the leader from its planner (m/s, before saturation); zero
    /// once it has arrived (it waits there for the followers).
    pub(super) fn leader_desired(&self) -> DVec2 {
        if self.leader_arrived_s.is_some() {
            return DVec2::ZERO;
        }
        let p = self.world.robots[0].position;
        let k = self.world.scenario.control.speed_gain;
        match self.planner_kind {
            PlannerKind::Flow => k * flow_or_escape(self.replanner.flow(), p),
            PlannerKind::Apf => {
                k * apf::velocity(
                    p,
                    self.world.scenario.target.0,
                    self.replanner.bodies(),
                    self.world.scenario.flow.freestream_speed.max(1.0),
                )
            }
        }
    }
}

/// Within this distance of a planning contour a follower's formation pull loses its inward
/// part (m).
pub const FORMATION_SLIDE_RANGE_M: f64 = 0.08;

/// `(distance, away)` pairs, as [`slide`] takes them, for the planning contours within `range_m`
/// of `p`: the distance to each contour (0 inside) and the unit vector from it to `p`.
pub(super) fn body_contacts(bodies: &[Body], p: DVec2, range_m: f64) -> Vec<(f64, DVec2)> {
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
