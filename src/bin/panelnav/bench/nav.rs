//! `panelnav bench nav`: the flow planner with each follower law against the APF baseline on
//! random solvable scenarios.

use crate::wall_ms;
use anyhow::{Result, bail};
use glam::DVec2;
use panelnav::panel;
use panelnav::sim::{PlannerKind, Simulation};
use rayon::prelude::*;

/// Most scenarios one `bench nav` runs.
pub const MAX_COUNT: usize = 100_000;

/// One planner's run in `bench nav`.
struct NavRun {
    summary: panelnav::sim::metrics::Summary,
    wall_ms: f64,
}

/// The value at fraction `q` of `values` (sorted copy, nearest rank); NaN when empty.
fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((q * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)]
}

/// Which random scenes `bench nav` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenes {
    /// [`panelnav::sim::random::random_scenario`]: the paper's arena, 2-6 obstacles.
    Easy,
    /// [`panelnav::sim::random::random_hard_scenario`]: traps, thin walls, spurs.
    Hard,
    /// [`panelnav::sim::random::random_dynamic_scenario`]: moving obstacles, 1-7 robots.
    Dynamic,
}

/// `panelnav bench nav`: random solvable scenarios; the flow planner with each follower law
/// against the APF baseline.
pub fn run(count: usize, seed: u64, scenes: Scenes) -> Result<()> {
    if count > MAX_COUNT {
        bail!("--count {count}: at most {MAX_COUNT} scenarios");
    }
    if seed.checked_add(count as u64).is_none() {
        bail!(
            "--seed {seed} with --count {count}: the seeds would pass {}",
            u64::MAX
        );
    }
    use panelnav::sim::random::{random_dynamic_scenario, random_hard_scenario, random_scenario};
    use panelnav::sim::scenario::FollowerLaw;
    use panelnav::sim::shortest::shortest_path_length;
    let t0 = wall_ms();
    let configs = [
        ("flow", PlannerKind::Flow, FollowerLaw::SlotFlow),
        ("flow/paper", PlannerKind::Flow, FollowerLaw::Paper),
        ("apf", PlannerKind::Apf, FollowerLaw::SlotFlow),
    ];
    let rows: Vec<(Option<f64>, Vec<NavRun>)> = (0..count as u64)
        .into_par_iter()
        .map(|i| -> Result<_> {
            let sc = match scenes {
                Scenes::Easy => random_scenario(seed + i),
                Scenes::Hard => random_hard_scenario(seed + i),
                Scenes::Dynamic => random_dynamic_scenario(seed + i),
            };
            let inflated: Vec<Vec<DVec2>> =
                panel::build_bodies(&sc.shapes(), sc.inflation() * 0.999, 0.05)?
                    .into_iter()
                    .map(|b| b.contour)
                    .collect();
            let shortest = shortest_path_length(sc.robots[0].position, sc.target.0, &inflated);
            let runs = configs
                .iter()
                .map(|&(_, kind, law)| -> Result<NavRun> {
                    let mut sc = sc.clone();
                    sc.control.follower_law = law;
                    let t = wall_ms();
                    let summary = Simulation::new(sc, kind)?.run()?;
                    Ok(NavRun {
                        summary,
                        wall_ms: wall_ms() - t,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            Ok((shortest, runs))
        })
        .collect::<Result<_>>()?;
    match scenes {
        Scenes::Hard => println!(
            "navigation benchmark: {count} hard random scenes from seed {seed} (4 x 5 m; concave traps, thin walls, wall spurs; 3 robots on even seeds, 5 on odd)"
        ),
        Scenes::Easy => println!(
            "navigation benchmark: {count} random scenarios from seed {seed} (3-robot formation, 2-6 obstacles)"
        ),
        Scenes::Dynamic => println!(
            "navigation benchmark: {count} random dynamic scenes from seed {seed} (2.4 x 4.4 m; 1-7 robots; 2-5 obstacles, at least one moving at up to half the leader's speed cap)"
        ),
    }
    println!(
        "{:>10} {:>8} {:>8} {:>10} {:>10} {:>6} {:>13} {:>19} {:>21} {:>11}",
        "planner",
        "whole",
        "leader",
        "collisions",
        "robot coll",
        "stalls",
        "path/shortest",
        "formation rms p50/p90",
        "min clearance min/p10",
        "wall ms/run"
    );
    for (k, (name, _, _)) in configs.iter().enumerate() {
        let runs: Vec<(&NavRun, Option<f64>)> = rows.iter().map(|(s, r)| (&r[k], *s)).collect();
        let share = |f: &dyn Fn(&NavRun) -> bool| {
            100.0 * runs.iter().filter(|r| f(r.0)).count() as f64 / count.max(1) as f64
        };
        let ratios: Vec<f64> = runs
            .iter()
            .filter(|r| r.0.summary.leader_reached)
            .filter_map(|r| r.1.map(|s| r.0.summary.path_length_m / s))
            .collect();
        let mean = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let formation: Vec<f64> = runs
            .iter()
            .map(|r| r.0.summary.formation_rms_error_m)
            .collect();
        let clearance: Vec<f64> = runs.iter().map(|r| r.0.summary.min_clearance_m).collect();
        println!(
            "{name:>10} {:>7.1}% {:>7.1}% {:>10} {:>10} {:>6} {:>13.3} {:>9.1}/{:>6.1} mm {:>11.1}/{:>6.1} mm {:>11.1}",
            share(&|r| r.summary.reached),
            share(&|r| r.summary.leader_reached),
            runs.iter().map(|r| r.0.summary.collisions).sum::<u32>(),
            runs.iter()
                .map(|r| r.0.summary.robot_collisions)
                .sum::<u32>(),
            runs.iter().filter(|r| r.0.summary.stalled).count(),
            mean(&ratios),
            1e3 * quantile(&formation, 0.5),
            1e3 * quantile(&formation, 0.9),
            1e3 * quantile(&clearance, 0.0),
            1e3 * quantile(&clearance, 0.1),
            mean(&runs.iter().map(|r| r.0.wall_ms).collect::<Vec<_>>()),
        );
    }
    println!(
        "whole: the leader at the target and every follower within 0.1 m of its slot; leader: the leader alone"
    );
    println!(
        "flow: slot-flow followers (default); flow/paper: eq. (20) followers; apf: APF leader, slot-flow followers"
    );
    println!(
        "collisions: robot-obstacle contacts (moving obstacles included); robot coll: robot-robot contacts"
    );
    println!(
        "path/shortest: leader path over the visibility-graph shortest path around the inflated obstacles where they start (runs the leader finished); total wall {:.1} s on {} threads",
        (wall_ms() - t0) / 1e3,
        rayon::current_num_threads()
    );
    Ok(())
}
