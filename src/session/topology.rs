//! The viewer's side of the flow topology: the stagnation points and dividing streamlines of
//! the current flow ([`crate::panel::topology`]), kept for the stagnation layer, and the
//! per-obstacle circulation that moves them (`obstacles[].circulation`).
//!
//! Tracing the dividing streamlines costs a few streamline traces, so while the flow is
//! re-solved at every scan the drawn topology follows it at most every
//! [`TOPOLOGY_REFRESH_MS`]; an edit of a circulation refreshes it at the next frame.

use super::{Layer, Session};
use crate::error::Result;
use crate::panel::stagnation::StagnationPoint;
use crate::panel::topology::{self, Topology};
use crate::sim::CirculationReadout;

/// Least wall time between two recomputations of the drawn topology (ms).
pub const TOPOLOGY_REFRESH_MS: f64 = 250.0;

/// The topology last computed and for which flow.
#[derive(Clone, Debug, Default)]
pub struct TopologyCache {
    topology: Option<Topology>,
    /// The planner's solve count it was computed for.
    solves: Option<usize>,
    /// When (wall ms).
    computed_ms: f64,
    /// Recompute at the next refresh whatever the time.
    stale: bool,
}

impl Session {
    /// The arena's corners, the bounds the topology is searched and traced in.
    fn arena_bounds(&self) -> (glam::DVec2, glam::DVec2) {
        let a = &self.sim.scenario().arena;
        (a.min.0, a.max.0)
    }

    /// Recompute the drawn topology at wall time `now_ms` if the stagnation layer is on and
    /// the flow changed (at most every [`TOPOLOGY_REFRESH_MS`] unless an edit asked for it).
    /// Returns whether it was recomputed.
    pub fn refresh_topology(&mut self, now_ms: f64) -> bool {
        if !self.layers.contains(Layer::Stagnation) {
            self.topology.topology = None;
            self.topology.solves = None;
            return false;
        }
        let solves = self.sim.planner().solves;
        let cache = &self.topology;
        let due = cache.stale
            || cache.solves.is_none()
            || (cache.solves != Some(solves) && now_ms - cache.computed_ms >= TOPOLOGY_REFRESH_MS);
        if !due {
            return false;
        }
        let bounds = self.arena_bounds();
        let t = topology::topology(self.drawn_flow(), bounds);
        self.topology = TopologyCache {
            topology: Some(t),
            solves: Some(solves),
            computed_ms: now_ms,
            stale: false,
        };
        true
    }

    /// The topology to draw, while the stagnation layer is on.
    pub fn topology(&self) -> Option<&Topology> {
        self.topology.topology.as_ref()
    }

    /// The stagnation points of the drawn flow (free elements included), computed now (not the
    /// drawn copy).
    pub fn stagnation_points(&self) -> Vec<StagnationPoint> {
        crate::panel::stagnation::stagnation_points(self.drawn_flow_cached(), self.arena_bounds())
    }

    /// Recompute the drawn topology at the next refresh (the drawn flow changed).
    pub(super) fn topology_stale(&mut self) {
        self.topology.stale = true;
    }

    /// Give obstacle `k` its own circulation (m^2/s; `None`: the policy's) and re-solve at
    /// once; it becomes the selected obstacle. A refused value changes nothing. The next
    /// [`Session::tick`] reports the new flow (so a paused viewer redraws the field too).
    pub fn set_obstacle_circulation(&mut self, k: usize, g: Option<f64>) -> Result<()> {
        self.sim.set_obstacle_circulation(k, g)?;
        self.selected = Some(k);
        self.topology.stale = true;
        Ok(())
    }

    /// The circulation read-out of obstacle `k`: its own value, the `auto` rule's and the one in
    /// use, with the sides they send the flow round.
    pub fn circulation_readout(&self, k: usize) -> Option<CirculationReadout> {
        self.sim.circulation_readout(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panel::stagnation::StagnationKind;
    use crate::sim::presets;

    #[test]
    fn a_circulation_moves_the_stagnation_points_and_the_layer_draws_them() {
        let mut sc = presets::preset("paper-fig4").expect("preset");
        sc.sensor.known_map = true;
        let mut s = Session::new(sc, None).expect("session");
        s.tick(0.0).expect("tick");
        assert!(!s.refresh_topology(0.0), "the layer starts off");
        assert!(s.topology().is_none());
        s.layers = s.layers.with(Layer::Stagnation);
        assert!(s.refresh_topology(0.0));
        let drawn = s.topology().expect("computed").clone();
        assert!(!drawn.dividing.is_empty());
        let on_body = |pts: &[StagnationPoint], body: usize| -> Vec<glam::DVec2> {
            pts.iter()
                .filter(|p| p.body == Some(body) && p.kind == StagnationKind::Attachment)
                .map(|p| p.position)
                .collect()
        };
        let before = on_body(&s.stagnation_points(), 0);
        assert_eq!(before.len(), 1, "one front point on obstacle 0");
        let auto = s.circulation_readout(0).and_then(|r| r.auto).expect("auto");
        s.set_obstacle_circulation(0, Some(-auto)).expect("set");
        let after = on_body(&s.stagnation_points(), 0);
        assert_eq!(after.len(), 1);
        assert!(
            before[0].distance(after[0]) > 0.05,
            "{before:?} -> {after:?}"
        );
        // A paused viewer still learns that the flow changed, and the drawn copy follows at
        // the next refresh, whatever the time.
        s.paused = true;
        assert!(s.tick(1.0).expect("tick"), "the new flow is reported");
        assert!(s.refresh_topology(1.0));
        assert_ne!(s.topology().expect("computed").points, drawn.points);
        assert_eq!(s.selected, Some(0));
    }
}
