//! `panelnav bench ghost`: what the planner comparison's APF ghost costs. Runs each of a few
//! presets for a fixed number of steps with the ghost on and times the flow run's step and the
//! ghost's step separately (mean ms per step).

use crate::wall_ms;
use anyhow::Result;
use panelnav::session::Session;
use panelnav::sim::presets;

/// Steps timed per preset.
const STEPS: u32 = 600;

/// Print the flow step and the ghost step times for a few presets.
pub fn run() -> Result<()> {
    out!(
        "{:>12} {:>7} {:>14} {:>15} {:>7}",
        "preset",
        "robots",
        "flow ms/step",
        "ghost ms/step",
        "ratio"
    );
    for name in ["u-trap", "paper-fig4", "cluttered", "crossing", "swarm-7"] {
        let mut s = Session::new(presets::preset(name)?, None)?;
        s.set_ghost(true)?;
        let (mut flow_ms, mut ghost_ms) = (0.0, 0.0);
        for _ in 0..STEPS {
            // The ghost first, as a frame does: it copies the scene's edits before either
            // steps, while both worlds (and their moving obstacles) are in step.
            let t0 = wall_ms();
            s.step_ghost()?;
            let t1 = wall_ms();
            s.sim.step()?;
            ghost_ms += t1 - t0;
            flow_ms += wall_ms() - t1;
        }
        let (f, g) = (flow_ms / STEPS as f64, ghost_ms / STEPS as f64);
        out!(
            "{name:>12} {:>7} {f:>14.3} {g:>15.3} {:>7.2}",
            s.sim.robots().len(),
            g / f.max(1e-9)
        );
    }
    Ok(())
}
