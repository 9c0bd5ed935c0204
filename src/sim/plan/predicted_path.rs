//! The leader's predicted path: where the planned flow would carry it from where it is now.

use crate::panel::Flow;
use crate::panel::streamline::{TraceOptions, trace};
use crate::sim::scenario::Scenario;
use glam::DVec2;

/// Longest predicted path (m).
pub const PREDICTED_MAX_LENGTH_M: f64 = 6.0;
/// The path's longest step as a fraction of the arena's diagonal, and at least
/// [`PREDICTED_MIN_MAX_STEP_M`]: the path is drawn, so its points follow the scene's scale
/// (0.03 m in paper-fig4, 0.12 m in the 4.5x wider forest, where 0.03 m steps were 2 px
/// on the page's canvas and the trace, 1200 velocities through 137 pillars, took a third
/// of a drag step). Curves still shorten the steps through the tolerance.
pub const PREDICTED_STEP_FRACTION: f64 = 1.0 / 140.0;
/// The least value of the path's longest step (m).
pub const PREDICTED_MIN_MAX_STEP_M: f64 = 0.03;

/// The predicted path of a leader at `leader` in `flow` in scenario `sc`: the streamline
/// through its position, to the sink or [`PREDICTED_MAX_LENGTH_M`]; empty when the leader is
/// inside a planning contour.
pub fn leader_path(flow: &Flow, leader: DVec2, sc: &Scenario) -> Vec<DVec2> {
    let opts = TraceOptions {
        max_length: PREDICTED_MAX_LENGTH_M,
        max_step: (sc.arena.min.0.distance(sc.arena.max.0) * PREDICTED_STEP_FRACTION)
            .max(PREDICTED_MIN_MAX_STEP_M),
        tolerance: 1e-4,
        sink_radius: sc.sim.goal_radius,
        bounds: Some((sc.arena.min.0, sc.arena.max.0)),
        max_steps: 600,
        ..Default::default()
    };
    if flow.body_at(leader).is_some() {
        return Vec::new();
    }
    trace(flow, leader, &opts).points
}

#[cfg(test)]
mod tests {
    use crate::sim::{PlannerKind, Simulation, presets};

    #[test]
    fn the_path_starts_at_the_leader_and_heads_for_the_target() {
        let sim =
            Simulation::new(presets::preset("paper-fig4").unwrap(), PlannerKind::Flow).unwrap();
        let path = sim.predicted_path();
        assert!(path.len() > 2);
        let leader = sim.robots()[0].position;
        assert!(path[0].distance(leader) < 1e-9);
        let target = sim.scenario().target.0;
        let end = path[path.len() - 1];
        assert!(end.distance(target) < leader.distance(target));
    }
}
