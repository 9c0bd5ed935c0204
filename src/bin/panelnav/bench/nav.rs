//! `panelnav bench nav`: the flow planner with each follower law against the APF baseline on
//! random solvable scenarios, with the wall time of each stage of the step.

use crate::wall_ms;
use anyhow::{Context, Result, bail};
use glam::DVec2;
use panelnav::geometry::Shape;
use panelnav::panel;
use panelnav::sim::random::{
    DynamicScenes, random_dynamic_scenario_with, random_hard_scenario, random_scenario,
};
use panelnav::sim::scenario::{FollowerLaw, Scenario};
use panelnav::sim::shortest_path::shortest_path_length;
use panelnav::sim::{Options, PlannerKind, Simulation, Stage, StageTimes, Status, Summary};
use rayon::prelude::*;

/// Most scenarios one `bench nav` runs.
pub const MAX_COUNT: usize = 100_000;

/// Most flagged scenes the table lists (`--scenes-out` writes them all).
const FLAGGED_LISTED: usize = 30;

/// One planner's run in `bench nav`.
struct NavRun {
    summary: Summary,
    wall_ms: f64,
    stages: StageTimes,
    /// Error of the tracker's velocity estimates (m/s), sampled every step: of contours on
    /// a moving obstacle, and of contours on a still one.
    velocity_errors: VelocityErrors,
}

/// The tracker's velocity errors over a run (m/s) and its angular velocity errors (rad/s).
#[derive(Default)]
struct VelocityErrors {
    moving: Vec<f64>,
    still: Vec<f64>,
    /// Angular velocity errors of contours on spinning obstacles (polygons: a disc's spin
    /// cannot be seen, nor felt by the flow).
    spinning: Vec<f64>,
    /// The spin given contours on polygons that do not spin (moving or still).
    not_spinning: Vec<f64>,
}

impl VelocityErrors {
    /// Sample `sim`'s estimates: each sensed contour against the true obstacle under its
    /// centroid (the true velocity of that obstacle's wall at the centroid, and its angular
    /// velocity; none when no obstacle lies within 5 cm of it).
    fn sample(&mut self, sim: &Simulation) {
        let world = sim.world();
        let shapes = world.true_shapes();
        for (hull, estimate) in sim.sensed_hulls().iter().zip(sim.contour_motions()) {
            if hull.is_empty() {
                continue;
            }
            let c = panelnav::geometry::centroid(hull);
            let nearest = shapes
                .iter()
                .enumerate()
                .map(|(k, s)| (k, s.signed_distance(c)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let Some((k, d)) = nearest else { continue };
            if d > 0.05 {
                continue;
            }
            let omega = estimate.angular_velocity_radps;
            // A disc's spin moves none of its wall along its normal: the flow cannot feel it
            // and the laser cannot see it, so only its velocity is scored.
            let disc = matches!(shapes[k], Shape::Circle { .. });
            match world.obstacle_motion(k) {
                Some(m) => {
                    self.moving
                        .push((estimate.wall_velocity(c) - m.wall_velocity(c)).length());
                    if !disc {
                        if m.angular_velocity_radps != 0.0 {
                            self.spinning.push((omega - m.angular_velocity_radps).abs());
                        } else {
                            self.not_spinning.push(omega.abs());
                        }
                    }
                }
                None => {
                    self.still.push(estimate.wall_velocity(c).length());
                    if !disc {
                        self.not_spinning.push(omega.abs());
                    }
                }
            }
        }
    }
}

/// What varies between `bench nav` runs besides the scene kind.
#[derive(Clone, Debug, Default)]
pub struct NavOptions {
    /// Laser range noise (m, one standard deviation) for every scene; `None`: the scenes' own.
    pub noise: Option<f64>,
    /// The dynamic scenes' family (the obstacles' top speed, the formation sizes).
    pub dynamic: DynamicScenes,
    /// Also run the flow and APF planners without the safety filter.
    pub unfiltered: bool,
    /// Write here, as scenario files, the scenes where a filtered run had a contact or the
    /// flow planner lost the formation, so that `panelnav sim` replays them.
    pub scenes_out: Option<std::path::PathBuf>,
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

/// The mean of `v`; NaN when empty.
fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The random scene of kind `scenes` for `seed`.
fn scene(scenes: Scenes, seed: u64, family: &DynamicScenes) -> Scenario {
    match scenes {
        Scenes::Easy => random_scenario(seed),
        Scenes::Hard => random_hard_scenario(seed),
        Scenes::Dynamic => random_dynamic_scenario_with(seed, family),
    }
}

/// Which random scenes `bench nav` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenes {
    /// [`random_scenario`]: the paper's arena, 2-6 obstacles.
    Easy,
    /// [`random_hard_scenario`]: traps, thin walls, spurs.
    Hard,
    /// [`random_dynamic_scenario`]: moving obstacles, 1-7 robots.
    Dynamic,
}

impl Scenes {
    /// The kind's name in written file names.
    fn name(self) -> &'static str {
        match self {
            Scenes::Easy => "easy",
            Scenes::Hard => "hard",
            Scenes::Dynamic => "dynamic",
        }
    }
}

/// One planner configuration's figures over the scenes.
#[derive(serde::Serialize)]
struct Row {
    planner: &'static str,
    scenes: usize,
    whole_pct: f64,
    leader_pct: f64,
    collisions: u32,
    robot_collisions: u32,
    collisions_at_fault: u32,
    passive_collisions: u32,
    stalls: usize,
    path_over_shortest: f64,
    formation_rms_p50_mm: f64,
    formation_rms_p90_mm: f64,
    /// The same over only the sides held in the slots (no robot of the side in line).
    formation_rms_in_slots_p50_mm: f64,
    formation_rms_in_slots_p90_mm: f64,
    min_clearance_min_mm: f64,
    min_clearance_p10_mm: f64,
    /// The tracker's velocity error on moving obstacles' contours, p50 and p90 (mm/s).
    velocity_error_moving_p50_mmps: f64,
    velocity_error_moving_p90_mmps: f64,
    /// The velocity the tracker gives still obstacles' contours, p90 (mm/s).
    velocity_error_still_p90_mmps: f64,
    /// The tracker's angular velocity error on spinning obstacles' contours, p50 and p90
    /// (deg/s).
    angular_velocity_error_spinning_p50_degps: f64,
    angular_velocity_error_spinning_p90_degps: f64,
    /// The spin the tracker gives contours of obstacles that do not spin, p90 (deg/s).
    angular_velocity_error_not_spinning_p90_degps: f64,
    wall_ms_per_run: f64,
    /// Mean wall time of each stage per simulated step, over every run (µs).
    stage_us_per_step: StageTimes,
}

/// `panelnav bench nav`: random solvable scenarios; the flow planner with each follower law
/// against the APF baseline, with `options`. `json`: one JSON object per planner instead of the
/// table.
pub fn run(
    count: usize,
    seed: u64,
    scenes: Scenes,
    options: &NavOptions,
    json: bool,
) -> Result<()> {
    if count > MAX_COUNT {
        bail!("--count {count}: at most {MAX_COUNT} scenarios");
    }
    if seed.checked_add(count as u64).is_none() {
        bail!(
            "--seed {seed} with --count {count}: the seeds would pass {}",
            u64::MAX
        );
    }
    let t0 = wall_ms();
    if let Some(noise) = options.noise
        && !(noise.is_finite() && (0.0..=0.5).contains(&noise))
    {
        bail!("--noise {noise}: a laser range noise from 0 to 0.5 m");
    }
    let family = &options.dynamic;
    if !(family.speed_max.is_finite() && (0.0..=2.0).contains(&family.speed_max)) {
        bail!(
            "--speed-max {}: a fraction of the leader's speed cap from 0 to 2",
            family.speed_max
        );
    }
    if !(family.spin_max_radps.is_finite() && (0.0..=10.0).contains(&family.spin_max_radps)) {
        bail!(
            "--spin-max {}: a spin from 0 to 10 rad/s (the scenario format's bound)",
            family.spin_max_radps
        );
    }
    if let Some(bad) = family.robots.iter().find(|&&n| !(1..=7).contains(&n)) {
        bail!("--robots {bad}: formations of 1 to 7 robots");
    }
    let mut configs = vec![
        ("flow", PlannerKind::Flow, FollowerLaw::SlotFlow, true),
        ("flow/paper", PlannerKind::Flow, FollowerLaw::Paper, true),
        ("apf", PlannerKind::Apf, FollowerLaw::SlotFlow, true),
    ];
    if options.unfiltered {
        configs.push((
            "flow/nofilt",
            PlannerKind::Flow,
            FollowerLaw::SlotFlow,
            false,
        ));
        configs.push(("apf/nofilt", PlannerKind::Apf, FollowerLaw::SlotFlow, false));
    }
    if let Some(dir) = &options.scenes_out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--scenes-out {}: creating the folder", dir.display()))?;
    }
    let results: Vec<(Option<f64>, Vec<NavRun>, Scenario)> = (0..count as u64)
        .into_par_iter()
        .map(|i| -> Result<_> {
            let mut sc = scene(scenes, seed + i, family);
            if let Some(noise) = options.noise {
                sc.sensor.noise_std = noise;
            }
            let inflated: Vec<Vec<DVec2>> =
                panel::build_bodies(&sc.shapes(), sc.inflation() * 0.999, 0.05)?
                    .into_iter()
                    .map(|b| b.contour)
                    .collect();
            let shortest = shortest_path_length(sc.robots[0].position, sc.target.0, &inflated);
            let runs = configs
                .iter()
                .map(|&(_, kind, law, filtered)| -> Result<NavRun> {
                    let mut sc = sc.clone();
                    sc.control.follower_law = law;
                    let t = wall_ms();
                    let options = Options::default()
                        .with_planner(kind)
                        .with_safety_filter(filtered)
                        .with_clock(wall_ms);
                    let mut sim = Simulation::new(sc, options)?;
                    let mut velocity_errors = VelocityErrors::default();
                    while sim.step()? == Status::Running {
                        velocity_errors.sample(&sim);
                    }
                    let summary = sim.summary();
                    Ok(NavRun {
                        summary,
                        wall_ms: wall_ms() - t,
                        stages: sim.stage_times().clone(),
                        velocity_errors,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            Ok((shortest, runs, sc))
        })
        .collect::<Result<_>>()?;
    let rows: Vec<Row> = configs
        .iter()
        .enumerate()
        .map(|(k, &(name, _, _, _))| {
            let runs: Vec<(&NavRun, Option<f64>)> =
                results.iter().map(|(s, r, _)| (&r[k], *s)).collect();
            row(name, &runs, count)
        })
        .collect();
    // The scenes worth a second look: a contact under the filter, or the flow planner's
    // formation not home.
    let flagged: Vec<(u64, &Vec<NavRun>, &Scenario)> = results
        .iter()
        .enumerate()
        .filter(|(_, (_, runs, _))| {
            runs.iter().zip(&configs).any(|(r, c)| {
                let s = &r.summary;
                c.3 && (s.collisions + s.robot_collisions > 0 || (c.0 == "flow" && !s.reached()))
            })
        })
        .map(|(i, (_, runs, sc))| (seed + i as u64, runs, sc))
        .collect();
    // Contacts first (the at-fault ones before the passive), then the formations not home:
    // the list is cut at FLAGGED_LISTED, and a contact must not hide behind "... and N more".
    let mut flagged = flagged;
    flagged.sort_by_key(|(scene_seed, runs, _)| {
        let filtered = || runs.iter().zip(&configs).filter(|(_, c)| c.3);
        let at_fault: u32 = filtered().map(|(r, _)| r.summary.collisions_at_fault).sum();
        let contacts: u32 = filtered()
            .map(|(r, _)| r.summary.collisions + r.summary.robot_collisions)
            .sum();
        (at_fault == 0, contacts == 0, *scene_seed)
    });
    if let Some(dir) = &options.scenes_out {
        for (scene_seed, _, sc) in &flagged {
            let path = dir.join(format!("{}-seed-{scene_seed}.json", scenes.name()));
            std::fs::write(&path, serde_json::to_string_pretty(sc)?)
                .with_context(|| format!("writing {}", path.display()))?;
        }
    }
    if json {
        for row in &rows {
            out!("{}", serde_json::to_string(row)?);
        }
        return Ok(());
    }
    match scenes {
        Scenes::Hard => out!(
            "navigation benchmark: {count} hard random scenes from seed {seed} (4 x 5 m; concave traps, thin walls, wall spurs; 3 robots on even seeds, 5 on odd)"
        ),
        Scenes::Easy => out!(
            "navigation benchmark: {count} random scenarios from seed {seed} (3-robot formation, 2-6 obstacles)"
        ),
        Scenes::Dynamic => out!(
            "navigation benchmark: {count} random dynamic scenes from seed {seed} (2.4 x 4.4 m; {} robots; 2-5 obstacles, at least one moving at up to {:.2} x the leader's speed cap, three in ten movers spinning at up to {:.2} rad/s)",
            if family.robots.is_empty() {
                "1-7".to_string()
            } else {
                family
                    .robots
                    .iter()
                    .map(|n| n.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            },
            family.speed_max,
            family.spin_max_radps
        ),
    }
    out!(
        "laser range noise: {}",
        options.noise.map_or(
            // The random scenes are built on paper-fig4, so they share its laser.
            format!(
                "the scenes' own ({:.1} mm, 1 sigma)",
                1e3 * scene(scenes, seed, family).sensor.noise_std
            ),
            |n| format!("{:.1} mm (1 sigma)", 1e3 * n)
        )
    );
    out!(
        "{:>11} {:>7} {:>7} {:>10} {:>10} {:>8} {:>7} {:>6} {:>13} {:>19} {:>13} {:>21} {:>19} {:>10} {:>23} {:>16} {:>11}",
        "planner",
        "whole",
        "leader",
        "collisions",
        "robot coll",
        "at fault",
        "passive",
        "stalls",
        "path/shortest",
        "formation rms p50/p90",
        "in slots",
        "min clearance min/p10",
        "vel err moving p50/p90",
        "still p90",
        "spin err spinning p50/p90",
        "not spinning p90",
        "wall ms/run"
    );
    for r in &rows {
        out!(
            "{:>11} {:>6.1}% {:>6.1}% {:>10} {:>10} {:>8} {:>7} {:>6} {:>13.3} {:>9.1}/{:>6.1} mm {:>5.1}/{:>5.1} mm {:>11.1}/{:>6.1} mm {:>9.1}/{:>6.1} mm/s {:>5.1} mm/s {:>11.2}/{:>5.2} deg/s {:>10.2} deg/s {:>11.1}",
            r.planner,
            r.whole_pct,
            r.leader_pct,
            r.collisions,
            r.robot_collisions,
            r.collisions_at_fault,
            r.passive_collisions,
            r.stalls,
            r.path_over_shortest,
            r.formation_rms_p50_mm,
            r.formation_rms_p90_mm,
            r.formation_rms_in_slots_p50_mm,
            r.formation_rms_in_slots_p90_mm,
            r.min_clearance_min_mm,
            r.min_clearance_p10_mm,
            r.velocity_error_moving_p50_mmps,
            r.velocity_error_moving_p90_mmps,
            r.velocity_error_still_p90_mmps,
            r.angular_velocity_error_spinning_p50_degps,
            r.angular_velocity_error_spinning_p90_degps,
            r.angular_velocity_error_not_spinning_p90_degps,
            r.wall_ms_per_run,
        );
    }
    out!("\nstage times, µs per simulated step (mean over every step of every run):");
    out_part!("{:>11}", "planner");
    for stage in Stage::ALL {
        out_part!(" {:>9}", stage.name());
    }
    out!(" {:>9}", "total");
    for r in &rows {
        out_part!("{:>11}", r.planner);
        let mut total = 0.0;
        for stage in Stage::ALL {
            let us = r.stage_us_per_step.per_step_us(stage);
            total += us;
            out_part!(" {us:>9.1}");
        }
        out!(" {total:>9.1}");
    }
    out!(
        "\nwhole: the leader at the target and every follower within 0.1 m of its slot; leader: the leader alone"
    );
    out!(
        "flow: slot-flow followers (default); flow/paper: eq. (20) followers; apf: APF leader, slot-flow followers; /nofilt: without the safety filter (every other row has it)"
    );
    out!(
        "collisions: robot-obstacle contacts (moving obstacles included); robot coll: robot-robot contacts; at fault: contacts of either kind begun with the robot's own velocity into the surface, passive: the rest"
    );
    out!(
        "formation rms: per run, the RMS error of the formation's sides from 20 s until the leader arrives; in slots: the same over only the sides whose two robots hold the formation (none stands in line behind the leader where its slot is blocked); p50/p90 over the runs"
    );
    out!(
        "vel err: the tracker's velocity estimate of each sensed contour against the true wall velocity at its centroid, every step (moving obstacles), and the speed it gives still ones (p90)"
    );
    out!(
        "spin err: the tracker's angular velocity estimate of each sensed contour on a polygon (a disc's spin can be neither seen nor felt by the flow) against the true obstacle's, every step: on spinning polygons (p50/p90), and the spin it gives the others, moving or still (p90); NaN where no contour was of that kind"
    );
    out!(
        "path/shortest: leader path over the visibility-graph shortest path around the inflated obstacles where they start (runs the leader finished); total wall {:.1} s on {} threads",
        (wall_ms() - t0) / 1e3,
        rayon::current_num_threads()
    );
    if flagged.is_empty() {
        out!("\nno scene had a contact under the filter or lost the flow planner's formation");
    } else {
        out!(
            "\nscenes with a contact under the filter (at fault first), or where flow's formation did not come home ({}{}):",
            flagged.len(),
            options
                .scenes_out
                .as_ref()
                .map_or(String::new(), |d| format!(", written to {}", d.display()))
        );
        for (scene_seed, runs, _) in flagged.iter().take(FLAGGED_LISTED) {
            out_part!("  seed {scene_seed:>6}:");
            for (r, c) in runs.iter().zip(&configs).filter(|(_, c)| c.3) {
                let s = &r.summary;
                out_part!(
                    "  {} {}{} {}+{} contacts ({} at fault) clearance {:.1} mm;",
                    c.0,
                    if s.reached() { "home" } else { "NOT home" },
                    if s.leader_reached {
                        ""
                    } else {
                        " (leader too)"
                    },
                    s.collisions,
                    s.robot_collisions,
                    s.collisions_at_fault,
                    1e3 * s.min_clearance_m
                );
            }
            out!("");
        }
        if flagged.len() > FLAGGED_LISTED {
            out!("  ... and {} more", flagged.len() - FLAGGED_LISTED);
        }
    }
    out!(
        "stages: context (positions, delayed flow, wall motions, evasions, guard contacts), intents (leader planner, follower laws with their own-flow solves), guard (guard and steering), safety (the safety filter), integrate, replan (sensing and re-plan), goals, measure, status"
    );
    Ok(())
}

/// The figures of one planner configuration `name` over its `runs` (with each scene's
/// shortest path, where there is one) of `count` scenes.
fn row(name: &'static str, runs: &[(&NavRun, Option<f64>)], count: usize) -> Row {
    let share = |f: &dyn Fn(&Summary) -> bool| {
        100.0 * runs.iter().filter(|r| f(&r.0.summary)).count() as f64 / count.max(1) as f64
    };
    let ratios: Vec<f64> = runs
        .iter()
        .filter(|r| r.0.summary.leader_reached)
        .filter_map(|r| r.1.map(|s| r.0.summary.path_length_m / s))
        .collect();
    let formation: Vec<f64> = runs
        .iter()
        .map(|r| r.0.summary.formation_rms_error_m)
        .collect();
    let in_slots: Vec<f64> = runs
        .iter()
        .map(|r| r.0.summary.formation_rms_in_slots_m)
        .collect();
    let clearance: Vec<f64> = runs.iter().map(|r| r.0.summary.min_clearance_m).collect();
    let moving: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.0.velocity_errors.moving.iter().copied())
        .collect();
    let still: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.0.velocity_errors.still.iter().copied())
        .collect();
    let spinning: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.0.velocity_errors.spinning.iter().copied())
        .collect();
    let not_spinning: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.0.velocity_errors.not_spinning.iter().copied())
        .collect();
    let mut stages = StageTimes::default();
    for r in runs {
        stages.add(&r.0.stages);
    }
    Row {
        planner: name,
        scenes: count,
        whole_pct: share(&|s| s.reached()),
        leader_pct: share(&|s| s.leader_reached),
        collisions: runs.iter().map(|r| r.0.summary.collisions).sum(),
        robot_collisions: runs.iter().map(|r| r.0.summary.robot_collisions).sum(),
        collisions_at_fault: runs.iter().map(|r| r.0.summary.collisions_at_fault).sum(),
        passive_collisions: runs.iter().map(|r| r.0.summary.passive_collisions).sum(),
        stalls: runs.iter().filter(|r| r.0.summary.stalled()).count(),
        path_over_shortest: mean(&ratios),
        formation_rms_p50_mm: 1e3 * quantile(&formation, 0.5),
        formation_rms_p90_mm: 1e3 * quantile(&formation, 0.9),
        formation_rms_in_slots_p50_mm: 1e3 * quantile(&in_slots, 0.5),
        formation_rms_in_slots_p90_mm: 1e3 * quantile(&in_slots, 0.9),
        min_clearance_min_mm: 1e3 * quantile(&clearance, 0.0),
        min_clearance_p10_mm: 1e3 * quantile(&clearance, 0.1),
        velocity_error_moving_p50_mmps: 1e3 * quantile(&moving, 0.5),
        velocity_error_moving_p90_mmps: 1e3 * quantile(&moving, 0.9),
        velocity_error_still_p90_mmps: 1e3 * quantile(&still, 0.9),
        angular_velocity_error_spinning_p50_degps: quantile(&spinning, 0.5).to_degrees(),
        angular_velocity_error_spinning_p90_degps: quantile(&spinning, 0.9).to_degrees(),
        angular_velocity_error_not_spinning_p90_degps: quantile(&not_spinning, 0.9).to_degrees(),
        wall_ms_per_run: mean(&runs.iter().map(|r| r.0.wall_ms).collect::<Vec<_>>()),
        stage_us_per_step: stages,
    }
}
