//! A follower's own flow: the current bodies re-solved for its goal (one right-hand-side solve
//! on the leader's factorisation), asked for by [`OwnFlowQuery`] and answered by [`OwnFlow`].

use super::crowd::{crowd_radius_m, crowd_velocity};
use crate::error::{Error, Result};
use crate::panel::{Flow, RigidMotion};
use crate::sim::plan::Replanner;
use crate::sim::plan::flow_probe::flow_or_slip;
use crate::sim::scenario::Scenario;
use glam::DVec2;

/// What [`own_flow`] needs to know of a follower.
#[derive(Clone, Copy, Debug)]
pub struct OwnFlowQuery<'a> {
    /// The follower's position (m).
    pub position: DVec2,
    /// Its goal point, where the sink goes (m).
    pub goal: DVec2,
    /// Freestream direction when it stands on its goal.
    pub fallback_dir: DVec2,
    /// The other robots' positions (m).
    pub others: &'a [DVec2],
    /// The circulations its own flow used last (`&[]`: none yet).
    pub previous: &'a [f64],
    /// The walls' motion this step, from [`Replanner::wall_motions`]: the same for every
    /// follower, so computed once per step rather than once per follower.
    pub wall_motions: &'a [RigidMotion],
}

/// A follower's own flow where it stands.
#[derive(Clone, Debug)]
pub struct OwnFlow {
    /// Flow velocity at the follower (flow units; robots move at `speed_gain` times it).
    pub velocity: DVec2,
    /// The circulation of each body in it (m^2/s).
    pub circulations: Vec<f64>,
}

/// A follower's own flow at its position: `plan`'s current bodies with the sink at its goal
/// and the freestream pointing there, the circulation chosen by the scenario's policy for a
/// robot there (keeping the sides it used last), and the other robots as cylinders (see
/// [`crowd_velocity`]). One right-hand-side solve on the plan's current factorisation.
pub fn own_flow(plan: &Replanner, sc: &Scenario, q: &OwnFlowQuery) -> Result<OwnFlow> {
    let dir = (q.goal - q.position)
        .try_normalize()
        .unwrap_or(q.fallback_dir);
    let conditions = plan.conditions_at(
        sc,
        q.position,
        q.goal,
        dir,
        q.previous,
        q.wall_motions.to_vec(),
    );
    let flow = match plan.planner().bodies() {
        Some(bodies) if bodies == plan.bodies() => {
            plan.planner().solve_rhs(plan.bodies(), &conditions)?
        }
        _ if plan.bodies().is_empty() => Flow::free(conditions.freestream, conditions.sink),
        _ => {
            return Err(Error::Internal(
                "no panel system for the current bodies".into(),
            ));
        }
    };
    let radius_m = crowd_radius_m(sc.robot_radius);
    Ok(OwnFlow {
        velocity: flow_or_slip(&flow, q.position)
            + crowd_velocity(&flow, q.position, q.goal, q.others, radius_m),
        circulations: conditions.circulations,
    })
}
