//! The step's stages by name, and the wall time each has taken ([`StageTimes`]), measured with
//! the clock the caller injects (the core reads none itself).

use crate::sim::Clock;
use serde::Serialize;
use serde::ser::SerializeMap;

/// A stage of [`Simulation::step`](crate::sim::Simulation::step), in the order it runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Stage {
    /// Gather the step's context: positions, the followers' delayed flow, the walls' motion,
    /// the evasions, the guard's contacts.
    Context,
    /// What each robot wants: the leader's planner, the followers' law (their own flows are
    /// solved here, one right-hand side each).
    Intents,
    /// The proximity guard and the steering law turn each intent into a command.
    Guard,
    /// The backup-horizon safety filter changes the commands as little as keeps them safe.
    Safety,
    /// Unicycle dynamics and the obstacles' motion over `dt`.
    Integrate,
    /// Sense (when a scan is due) and re-plan the leader's flow.
    Replan,
    /// The followers' goals for the leader's new pose.
    Goals,
    /// The run's metrics and the per-step log.
    Measure,
    /// Arrival, stall and time-out.
    Status,
}

impl Stage {
    /// Every stage, in the order a step runs them.
    pub const ALL: [Stage; 9] = [
        Stage::Context,
        Stage::Intents,
        Stage::Guard,
        Stage::Safety,
        Stage::Integrate,
        Stage::Replan,
        Stage::Goals,
        Stage::Measure,
        Stage::Status,
    ];

    /// The stage's name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Context => "context",
            Stage::Intents => "intents",
            Stage::Guard => "guard",
            Stage::Safety => "safety",
            Stage::Integrate => "integrate",
            Stage::Replan => "replan",
            Stage::Goals => "goals",
            Stage::Measure => "measure",
            Stage::Status => "status",
        }
    }

    fn index(self) -> usize {
        Stage::ALL.iter().position(|&s| s == self).unwrap_or(0)
    }
}

/// Wall time spent in each stage over the steps run so far (all zero without a clock).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageTimes {
    ms: [f64; Stage::ALL.len()],
    steps: u64,
}

impl StageTimes {
    /// Total wall time of `stage` so far (ms).
    pub fn total_ms(&self, stage: Stage) -> f64 {
        self.ms[stage.index()]
    }

    /// Mean wall time of `stage` per step (µs; 0 before the first step).
    pub fn per_step_us(&self, stage: Stage) -> f64 {
        if self.steps == 0 {
            0.0
        } else {
            1e3 * self.total_ms(stage) / self.steps as f64
        }
    }

    /// Steps timed.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Add `other`'s times and steps (to sum over runs).
    pub fn add(&mut self, other: &StageTimes) {
        for (a, b) in self.ms.iter_mut().zip(other.ms) {
            *a += b;
        }
        self.steps += other.steps;
    }
}

/// `{"context": µs per step, ...}` in stage order.
impl Serialize for StageTimes {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(Stage::ALL.len()))?;
        for stage in Stage::ALL {
            map.serialize_entry(stage.name(), &self.per_step_us(stage))?;
        }
        map.end()
    }
}

/// Times the stages of one step into a [`StageTimes`] (reads nothing without a clock).
pub(crate) struct StageClock {
    clock: Option<Clock>,
    last_ms: f64,
}

impl StageClock {
    /// Start timing a step with `clock`.
    pub(crate) fn start(clock: Option<Clock>) -> Self {
        StageClock {
            last_ms: clock.map_or(0.0, |c| c()),
            clock,
        }
    }

    /// `stage` has just ended: add the time since the last stage ended to `times`.
    pub(crate) fn lap(&mut self, stage: Stage, times: &mut StageTimes) {
        if let Some(c) = self.clock {
            let now = c();
            times.ms[stage.index()] += now - self.last_ms;
            self.last_ms = now;
        }
    }

    /// The step is over: count it.
    pub(crate) fn finish(self, times: &mut StageTimes) {
        times.steps += 1;
    }
}
