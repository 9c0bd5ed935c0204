//! A seed sweep: the same random dynamic scene family run on many seeds, flow planner against
//! the APF baseline, with the share of formations that arrived. Each run is a pure function of
//! its scenario and seed, so the sweep is reproducible.
//!
//! ```sh
//! cargo run --release --example seed_sweep            # seeds 0..8
//! cargo run --release --example seed_sweep -- 100 40  # 40 seeds from 100
//! ```

use panelnav::sim::random::random_dynamic_scenario;
use panelnav::{PlannerKind, Simulation, Status};

fn main() -> Result<(), panelnav::Error> {
    let mut args = std::env::args().skip(1);
    let mut number = |default: u64| -> Result<u64, panelnav::Error> {
        match args.next() {
            None => Ok(default),
            Some(a) => a.parse().map_err(|_| {
                panelnav::Error::InvalidArgument(format!("'{a}': expected a whole number"))
            }),
        }
    };
    let first = number(0)?;
    let count = number(8)?;
    println!("{:>6} {:>8} {:>14} {:>14}", "seed", "robots", "flow", "apf");
    let mut arrived = [0u32; 2];
    for seed in first..first.saturating_add(count) {
        let scenario = random_dynamic_scenario(seed);
        let robots = scenario.robots.len();
        let mut cells = Vec::new();
        for (k, planner) in [PlannerKind::Flow, PlannerKind::Apf]
            .into_iter()
            .enumerate()
        {
            let summary = Simulation::new(scenario.clone(), planner)?.run()?;
            if summary.status == Status::Reached {
                arrived[k] += 1;
            }
            cells.push(format!("{:?} {:.0} s", summary.status, summary.time_s));
        }
        println!("{seed:>6} {robots:>8} {:>14} {:>14}", cells[0], cells[1]);
    }
    let share = |n: u32| 100.0 * f64::from(n) / count.max(1) as f64;
    println!(
        "whole formation home: flow {:.0} %, apf {:.0} % of {count} seeds",
        share(arrived[0]),
        share(arrived[1])
    );
    Ok(())
}
