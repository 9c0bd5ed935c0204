//! The page's drag measured natively: the steps `tests/e2e/drag_replan.mjs` makes in the
//! browser (paused, known map, obstacle 1 of paper-fig4 and cluttered at about 1000 panels
//! dragged in 12 separate steps), each timed whole (`Session::drag_to`: the edit, its re-plan
//! and the leader's predicted path) and by part.
//!
//! ```sh
//! cargo run --release --example drag_steps [-- [--forest] [--each]]
//! ```
//!
//! `--forest` measures `forest` instead (obstacle 1 at the scene's own panel length, 9 cm and
//! 6 cm steps: the page's 3 px and 2 px at its scale); `--each` lists every step's re-plan.

use panelnav::Scenario;
use panelnav::glam::DVec2;
use panelnav::session::Session;
use panelnav::session::readout::Readout;
use std::sync::OnceLock;
use std::time::Instant;

static START: OnceLock<Instant> = OnceLock::new();

/// Wall time (ms) since the first call: the session's clock.
fn clock_ms() -> f64 {
    START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

fn main() -> Result<(), panelnav::Error> {
    println!(
        "scene        panels  path         re-plan ms (worst)  predicted path ms  drag step ms  (medians of 12)"
    );
    // The e2e's scenes and panel lengths (m), and its steps: 3 px right and 2 px down a step,
    // about 1 cm and 0.67 cm at the page's scale.
    // `forest`'s page step: its arena is 9x paper-fig4's across the same canvas, so 3 px is
    // about 9 cm there; its panel length is the scenario's own.
    let mut scenes = vec![
        (
            "paper-fig4".to_string(),
            Some("0.0043"),
            DVec2::new(0.01, -0.0067),
        ),
        (
            "cluttered".to_string(),
            Some("0.0075"),
            DVec2::new(0.01, -0.0067),
        ),
    ];
    if std::env::args().any(|a| a == "--forest") {
        scenes = vec![("forest".to_string(), None, DVec2::new(0.09, -0.06))];
    }
    for (preset, panel_length, step_m) in scenes {
        let preset = preset.as_str();
        let mut session = Session::new(Scenario::load(preset)?, Some(clock_ms))?;
        session.set_param("sensor.known_map", "true")?;
        if let Some(panel_length) = panel_length {
            session.set_param("flow.panel_length", panel_length)?;
        }
        session.paused = true;
        let Some(at) = session.obstacle_center(1) else {
            return Err(panelnav::Error::InvalidArgument(format!(
                "{preset} has no obstacle 1"
            )));
        };
        session.begin_drag(at);
        let (mut replan, mut path, mut step) = (Vec::new(), Vec::new(), Vec::new());
        let mut kind = "";
        let mut each = Vec::new();
        for k in 1..=12 {
            let before = Readout::of(&session).replans;
            let t0 = clock_ms();
            session.drag_to(at + step_m * k as f64)?;
            step.push(clock_ms() - t0);
            let readout = Readout::of(&session);
            if readout.replans == before {
                continue;
            }
            replan.push(readout.last_replan_ms);
            kind = readout.last_replan_path;
            each.push(format!(
                "{:.1} {kind}{}",
                readout.last_replan_ms,
                readout
                    .last_replan_fallback
                    .map_or(String::new(), |f| format!(" ({f})"))
            ));
            // The path the step traced, traced again alone.
            let t0 = clock_ms();
            let traced = session.sim.predicted_path();
            path.push(clock_ms() - t0);
            std::hint::black_box(traced);
        }
        session.end_drag();
        if std::env::args().any(|a| a == "--each") {
            println!("  each re-plan (ms): {}", each.join(", "));
        }
        let worst = replan.iter().copied().fold(0.0, f64::max);
        println!(
            "{preset:<12} {:>6}  {kind:<12} {:>10.1} {:>7.1}  {:>17.1}  {:>12.1}",
            Readout::of(&session).panels,
            median(replan),
            worst,
            median(path),
            median(step)
        );
    }
    Ok(())
}
