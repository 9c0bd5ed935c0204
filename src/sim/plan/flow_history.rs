//! The flows planned lately, with their times: the followers act on the leader's plan as it
//! was `sim.follower_delay` seconds ago (the delay of passing it on).

use crate::panel::Flow;
use std::collections::VecDeque;
use std::sync::Arc;

/// `(time_s, flow)` of recent plans, oldest first, times never decreasing.
#[derive(Clone, Debug, Default)]
pub struct FlowHistory {
    flows: VecDeque<(f64, Arc<Flow>)>,
}

impl FlowHistory {
    /// Keep `flow`, planned at `time_s` (no earlier than the last one kept).
    pub fn push(&mut self, time_s: f64, flow: Arc<Flow>) {
        self.flows.push_back((time_s, flow));
    }

    /// The flow to act on at `cutoff_s` (the time now less the delay): the newest one planned
    /// at or before it, else the oldest kept; `None` before the first plan.
    pub fn at(&self, cutoff_s: f64) -> Option<&Arc<Flow>> {
        let newest_old_enough = self.flows.iter().rposition(|(t, _)| *t <= cutoff_s + 1e-12);
        self.flows.get(newest_old_enough.unwrap_or(0)).map(|f| &f.1)
    }

    /// Forget the flows that [`FlowHistory::at`] can no longer return for a cutoff of
    /// `cutoff_s` or later: those older than the one it returns now.
    pub fn forget_before(&mut self, cutoff_s: f64) {
        while self.flows.len() > 1 && self.flows[1].0 <= cutoff_s + 1e-12 {
            self.flows.pop_front();
        }
    }

    /// How many flows are kept.
    #[cfg(test)]
    fn len(&self) -> usize {
        self.flows.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn flow(x: f64) -> Arc<Flow> {
        Arc::new(Flow::free(DVec2::new(x, 0.0), None))
    }

    #[test]
    fn the_flow_to_act_on_is_the_newest_old_enough_and_forgetting_keeps_it() {
        let mut h = FlowHistory::default();
        assert!(h.at(0.0).is_none());
        for (t, x) in [(0.0, 1.0), (1.0, 2.0), (1.0, 3.0), (2.0, 4.0), (3.0, 5.0)] {
            h.push(t, flow(x));
        }
        let x = |h: &FlowHistory, c: f64| h.at(c).map(|f| f.freestream.x);
        // Before every plan: the oldest; between plans: the newest planned by then (of two at
        // the same time, the later).
        assert_eq!(x(&h, -1.0), Some(1.0));
        assert_eq!(x(&h, 1.5), Some(3.0));
        assert_eq!(x(&h, 3.0), Some(5.0));
        // Forgetting up to a cutoff changes no answer at that cutoff or later.
        let answers: Vec<_> = [1.5, 2.0, 2.5, 9.0].iter().map(|&c| x(&h, c)).collect();
        h.forget_before(1.5);
        assert_eq!(h.len(), 3);
        let after: Vec<_> = [1.5, 2.0, 2.5, 9.0].iter().map(|&c| x(&h, c)).collect();
        assert_eq!(answers, after);
        h.forget_before(9.0);
        assert_eq!(h.len(), 1);
        assert_eq!(x(&h, 0.0), Some(5.0));
    }
}
