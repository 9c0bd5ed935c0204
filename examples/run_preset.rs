//! Run one scenario headless and print its summary: the library's front door.
//!
//! ```sh
//! cargo run --example run_preset                     # paper-fig4 with the flow planner
//! cargo run --example run_preset -- u-trap apf       # a preset with the APF baseline
//! cargo run --example run_preset -- my-scene.json    # a scenario file
//! ```

use panelnav::{Options, PlannerKind, Scenario, Simulation, Status};

fn main() -> Result<(), panelnav::Error> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "paper-fig4".into());
    let planner = match args.next().as_deref() {
        None | Some("flow") => PlannerKind::Flow,
        Some("apf") => PlannerKind::Apf,
        Some(other) => {
            return Err(panelnav::Error::InvalidArgument(format!(
                "unknown planner '{other}' (flow or apf)"
            )));
        }
    };
    // A preset name or a path to a scenario JSON file.
    let scenario = Scenario::load(&name)?;
    let summary = Simulation::new(scenario, Options::default().with_planner(planner))?.run()?;
    println!(
        "{}: {} after {:.1} s ({} steps), {} of the robots home",
        summary.scenario,
        summary.end_reason(),
        summary.time_s,
        summary.steps,
        summary.robots_reached
    );
    println!(
        "leader path {:.2} m, min clearance {:.3} m, {} contacts, {} re-plans",
        summary.path_length_m, summary.min_clearance_m, summary.collisions, summary.replans
    );
    if summary.status != Status::Reached {
        println!("(the formation did not arrive: {:?})", summary.status);
    }
    Ok(())
}
