//! How a [`Simulation`](super::Simulation) runs: which planner drives the leader, whether it
//! keeps a per-step log, and the wall clock (if any) that times its re-plans and stages.

/// Which planner drives the leader.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlannerKind {
    /// Potential flow from the panel method (the paper).
    #[default]
    Flow,
    /// Classic artificial potential field (attractive goal + repulsive obstacles), the baseline.
    Apf,
}

impl PlannerKind {
    /// Name used on the command line and in [`Summary`](super::Summary)'s JSON.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Flow => "flow",
            PlannerKind::Apf => "apf",
        }
    }
}

/// Optional wall clock in milliseconds, injected by the caller (the core never reads one).
pub type Clock = fn() -> f64;

/// How a simulation runs. `Options::default()`: the flow planner, no log, no clock.
///
/// ```
/// use panelnav::{Options, PlannerKind};
/// let options = Options::default().with_planner(PlannerKind::Apf).with_record(true);
/// assert_eq!(options.planner, PlannerKind::Apf);
/// ```
#[derive(Clone, Copy, Debug, Default)]
#[non_exhaustive]
pub struct Options {
    /// The leader's planner.
    pub planner: PlannerKind,
    /// Keep a per-step log ([`Simulation::log`](super::Simulation::log)).
    pub record: bool,
    /// Wall clock (ms) that times every re-plan and every stage of a step; `None`: untimed.
    pub clock: Option<Clock>,
    /// Run without the safety filter (to measure what it does; every robot's command is then
    /// the guard's and the steering law's alone).
    pub without_safety_filter: bool,
}

impl Options {
    /// These options with the leader driven by `planner`.
    pub fn with_planner(mut self, planner: PlannerKind) -> Self {
        self.planner = planner;
        self
    }

    /// These options keeping (or not) a per-step log.
    pub fn with_record(mut self, record: bool) -> Self {
        self.record = record;
        self
    }

    /// These options with the safety filter on (the default) or off.
    pub fn with_safety_filter(mut self, on: bool) -> Self {
        self.without_safety_filter = !on;
        self
    }

    /// These options timing re-plans and stages with `clock` (ms).
    pub fn with_clock(mut self, clock: Clock) -> Self {
        self.clock = Some(clock);
        self
    }
}

impl From<PlannerKind> for Options {
    fn from(planner: PlannerKind) -> Self {
        Options::default().with_planner(planner)
    }
}
