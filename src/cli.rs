//! Implementations of the CLI subcommands.

use crate::wall_ms;
use anyhow::{Context, Result, bail};
use glam::DVec2;
use panelnav::panel::{self, FlowConditions, Method, PanelSystem, Sink};
use panelnav::render::FieldPath;
use panelnav::render::scene::Layers;
use panelnav::sim::{PlannerKind, Simulation, Status, scenario::Scenario};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::Path;

/// `panelnav sim`.
pub fn sim(scenario: Scenario, kind: PlannerKind, json: bool, out: Option<&Path>) -> Result<()> {
    let t0 = wall_ms();
    let mut sim =
        Simulation::new_timed(scenario, kind, wall_ms).context("setting up the simulation")?;
    sim.record = out.is_some();
    let progress = std::io::stderr().is_terminal();
    let max_time = sim.scenario().sim.max_time;
    let mut steps = 0u64;
    while sim.step().context("running the simulation")? == Status::Running {
        steps += 1;
        if progress && steps.is_multiple_of(200) {
            eprint!(
                "\r  simulated {:.0} s of at most {max_time:.0} s",
                sim.time_s()
            );
        }
    }
    if progress {
        eprint!("\r{:60}\r", "");
    }
    let summary = sim.summary();
    let timing = sim.timing(wall_ms() - t0);
    if json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        println!("timing: {}", serde_json::to_string(&timing)?);
    }
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let pairs = &sim.scenario().formation.distances;
        let mut dist = String::from("time_s");
        for (i, j, _) in pairs {
            let _ = write!(dist, ",d{i}{j}_m,desired{i}{j}_m");
        }
        dist.push_str(",clearance_m\n");
        for rec in &sim.log {
            let _ = write!(dist, "{:.3}", rec.time_s);
            for (d, (_, _, want)) in rec.distances_m.iter().zip(pairs) {
                let _ = write!(dist, ",{d:.6},{want}");
            }
            let _ = writeln!(dist, ",{:.6}", rec.clearance_m);
        }
        std::fs::write(
            dir.join("trajectories.csv"),
            panelnav::session::trajectories_csv(&sim),
        )?;
        std::fs::write(dir.join("distances.csv"), dist)?;
        std::fs::write(
            dir.join("summary.json"),
            serde_json::to_string_pretty(&summary)?,
        )?;
        panelnav::plot::paths_png(&dir.join("paths.png"), &sim, 8).context("plotting the paths")?;
        let mut written = "trajectories.csv, distances.csv, summary.json, paths.png".to_string();
        if !pairs.is_empty() {
            panelnav::plot::distances_png(&dir.join("distances.png"), &sim)
                .context("plotting the distances")?;
            written.push_str(", distances.png");
        }
        eprintln!("wrote {written} to {}", dir.display());
    }
    Ok(())
}

/// The flow for planning with every obstacle of `scenario` known, from its first leader pose.
pub fn planning_flow(scenario: &Scenario) -> Result<panel::Flow> {
    let mut sc = scenario.clone();
    sc.sensor.known_map = true;
    let sim = Simulation::new(sc, PlannerKind::Flow).context("solving the planning flow")?;
    Ok(sim.flow().clone())
}

fn parse_grid(s: &str) -> Result<(usize, usize)> {
    let (a, b) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--grid '{s}': expected NXxNY"))?;
    let nx: usize = a
        .trim()
        .parse()
        .with_context(|| format!("--grid '{s}': bad NX"))?;
    let ny: usize = b
        .trim()
        .parse()
        .with_context(|| format!("--grid '{s}': bad NY"))?;
    if nx == 0 || ny == 0 || nx * ny > 4_000_000 {
        bail!("--grid '{s}': need 1 <= NX*NY <= 4000000");
    }
    Ok((nx, ny))
}

/// `panelnav field`.
pub fn field(
    scenario: &Scenario,
    mut points: Vec<DVec2>,
    grid: Option<&str>,
    bounds: Option<&str>,
    json: bool,
) -> Result<()> {
    let flow = planning_flow(scenario)?;
    if let Some(g) = grid {
        let (nx, ny) = parse_grid(g)?;
        let (lo, hi) = match bounds {
            Some(b) => {
                let v: Vec<f64> = b
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .with_context(|| format!("--bounds '{b}': expected X0,Y0,X1,Y1"))?;
                if v.len() != 4 || v.iter().any(|x| !x.is_finite()) || v[2] <= v[0] || v[3] <= v[1]
                {
                    bail!("--bounds '{b}': expected X0,Y0,X1,Y1 with X1 > X0 and Y1 > Y0");
                }
                (DVec2::new(v[0], v[1]), DVec2::new(v[2], v[3]))
            }
            None => (scenario.arena.min.0, scenario.arena.max.0),
        };
        for j in 0..ny {
            for i in 0..nx {
                let fx = if nx > 1 {
                    i as f64 / (nx - 1) as f64
                } else {
                    0.5
                };
                let fy = if ny > 1 {
                    j as f64 / (ny - 1) as f64
                } else {
                    0.5
                };
                points.push(lo + (hi - lo) * DVec2::new(fx, fy));
            }
        }
    } else if bounds.is_some() {
        bail!("--bounds needs --grid");
    }
    if points.is_empty() {
        bail!("give at least one --at X,Y or a --grid NXxNY");
    }
    let rows: Vec<(DVec2, DVec2, f64, bool)> = points
        .iter()
        .map(|&p| {
            let (v, psi) = flow.eval(p);
            (p, v, psi, flow.body_at(p).is_some())
        })
        .collect();
    if json {
        let items: Vec<serde_json::Value> = rows
            .iter()
            .map(|(p, v, psi, inside)| serde_json::json!({"x": p.x, "y": p.y, "u": v.x, "v": v.y, "psi": psi, "inside_body": inside}))
            .collect();
        println!("{}", serde_json::to_string(&items)?);
    } else {
        let mut s = String::from("x,y,u,v,psi\n");
        for (p, v, psi, _) in rows {
            let _ = writeln!(s, "{},{},{:.9e},{:.9e},{:.9e}", p.x, p.y, v.x, v.y, psi);
        }
        print!("{s}");
    }
    Ok(())
}

/// Parse `--layers` (comma-separated names; all layers when absent).
fn parse_layers(spec: Option<&str>) -> Result<Layers> {
    let Some(spec) = spec else {
        return Ok(Layers::default());
    };
    let mut layers = Layers::none();
    for name in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        layers.set(name, true).context("--layers")?;
    }
    Ok(layers)
}

/// `panelnav render`.
pub fn render(
    scenario: Scenario,
    out: &Path,
    size: &str,
    time_s: f64,
    layers: Option<&str>,
    path: Option<&str>,
) -> Result<()> {
    let layers = parse_layers(layers)?;
    let path = match path {
        None => None,
        Some("compute") => Some(FieldPath::Compute),
        Some("fragment") => Some(FieldPath::Fragment),
        Some(other) => bail!("--path: '{other}' is neither compute nor fragment"),
    };
    let (w, h) = parse_grid(size).with_context(|| format!("--size '{size}': expected WxH"))?;
    if w > 8192 || h > 8192 {
        bail!("--size '{size}': at most 8192x8192");
    }
    let mut sim =
        Simulation::new(scenario, PlannerKind::Flow).context("setting up the simulation")?;
    let steps = (time_s / sim.scenario().sim.dt).round() as u64;
    for _ in 0..steps {
        sim.step()?;
    }
    let image = pollster::block_on(panelnav::render::headless::render_simulation(
        &sim, w as u32, h as u32, &layers, path,
    ))
    .context("rendering on the GPU")?;
    image
        .save_png(out)
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "wrote {} ({}x{}, adapter: {})",
        out.display(),
        w,
        h,
        image.adapter
    );
    let arena = &sim.scenario().arena;
    let legend =
        panelnav::render::scene::Legend::of_flow(sim.flow(), arena.max.0.y - arena.min.0.y);
    eprintln!("legend: {}", legend.describe());
    Ok(())
}

fn time_ms<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = wall_ms();
    let v = f();
    (v, wall_ms() - t0)
}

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

/// `panelnav bench nav`: random solvable scenarios; the flow planner with each follower law
/// against the APF baseline.
pub fn bench_nav(count: usize, seed: u64, hard: bool) -> Result<()> {
    use panelnav::sim::random::{random_hard_scenario, random_scenario};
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
            let sc = if hard {
                random_hard_scenario(seed + i)
            } else {
                random_scenario(seed + i)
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
    if hard {
        println!(
            "navigation benchmark: {count} hard random scenes from seed {seed} (4 x 5 m; concave traps, thin walls, wall spurs; 3 robots on even seeds, 5 on odd)"
        );
    } else {
        println!(
            "navigation benchmark: {count} random scenarios from seed {seed} (3-robot formation, 2-6 obstacles)"
        );
    }
    println!(
        "{:>10} {:>8} {:>8} {:>10} {:>6} {:>13} {:>19} {:>21} {:>11}",
        "planner",
        "whole",
        "leader",
        "collisions",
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
            "{name:>10} {:>7.1}% {:>7.1}% {:>10} {:>6} {:>13.3} {:>9.1}/{:>6.1} mm {:>11.1}/{:>6.1} mm {:>11.1}",
            share(&|r| r.summary.reached),
            share(&|r| r.summary.leader_reached),
            runs.iter().map(|r| r.0.summary.collisions).sum::<u32>(),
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
        "path/shortest: leader path over the visibility-graph shortest path around the inflated obstacles (runs the leader finished); total wall {:.1} s on {} threads",
        (wall_ms() - t0) / 1e3,
        rayon::current_num_threads()
    );
    Ok(())
}

/// A flow with `n` panels: `k` circles on a ring inside the paper's arena, solved.
fn ring_flow(n: usize) -> Result<panel::Flow> {
    let k = (n / 60).clamp(1, 10);
    let per = n / k;
    let center = DVec2::new(1.2, 1.7);
    let mut bodies = Vec::new();
    for c in 0..k {
        let a = std::f64::consts::TAU * c as f64 / k as f64;
        let pos = center
            + if k > 1 {
                0.8 * DVec2::new(a.cos(), a.sin())
            } else {
                DVec2::ZERO
            };
        let count = if c == k - 1 { n - per * (k - 1) } else { per };
        let contour = panelnav::geometry::circle_polygon(pos, 0.15, count, 0.0);
        bodies.push(panel::Body {
            name: format!("c{c}"),
            interior: pos,
            contour,
        });
    }
    let system = PanelSystem::new(Method::default(), bodies)?;
    Ok(system.solve(&FlowConditions {
        freestream: DVec2::Y,
        sink: Some(Sink {
            position: DVec2::new(1.2, 3.1),
            strength: 1.0,
        }),
        circulations: vec![0.2; k],
    })?)
}

/// `panelnav bench render`: GPU field evaluation and full frames against the CPU evaluating the
/// same field on one thread and on all threads.
pub fn bench_render(width: u32, height: u32) -> Result<()> {
    use panelnav::render::headless::{HeadlessGpu, frame_view};
    use panelnav::render::scene::Frame;
    let gpu = pollster::block_on(HeadlessGpu::new())?;
    println!(
        "render benchmark at {width}x{height} on {} (best of 3)",
        gpu.adapter
    );
    println!(
        "{:>7} {:>9} {:>9} {:>11} {:>10} {:>10} {:>9} {:>11} {:>11} {:>10}",
        "panels",
        "path",
        "field ms",
        "replan fr.",
        "steady fr.",
        "particles",
        "Mevals/s",
        "CPU 1thr ms",
        "CPU all ms",
        "GPU/CPUall"
    );
    for n in [100usize, 682, 2000] {
        let flow = ring_flow(n)?;
        let frame = Frame::of_flow(&flow, (DVec2::ZERO, DVec2::new(2.4, 3.4)));
        let view = frame_view(&frame, width, height);
        // CPU: every 10th pixel in x and y, scaled by 100 (the full grid takes minutes on one core).
        let pts: Vec<DVec2> = (0..height)
            .step_by(10)
            .flat_map(|y| (0..width).step_by(10).map(move |x| (x, y)))
            .map(|(x, y)| view.world_from_pixel(DVec2::new(x as f64 + 0.5, y as f64 + 0.5)))
            .collect();
        let scale = (width as f64 * height as f64) / pts.len() as f64;
        let (_, cpu1) = time_ms(|| pts.iter().map(|&p| frame.flow.eval(p).0.x).sum::<f64>());
        let (_, cpun) = time_ms(|| pts.par_iter().map(|&p| frame.flow.eval(p).0.x).sum::<f64>());
        let (cpu1, cpun) = (cpu1 * scale, cpun * scale);
        let paths: Vec<FieldPath> = if gpu.best_path == FieldPath::Compute {
            vec![FieldPath::Compute, FieldPath::Fragment]
        } else {
            vec![FieldPath::Fragment]
        };
        for path in paths {
            let particles =
                panelnav::render::particle_pass::particles_supported(&gpu.wgpu_adapter, path);
            let mut renderer = panelnav::render::Renderer::new(
                &gpu.device,
                panelnav::render::headless::TARGET_FORMAT,
                (width, height),
                1,
                path,
                particles,
            );
            let target = panelnav::render::headless::target_texture(&gpu.device, width, height);
            let target_view = target.create_view(&Default::default());
            let layers = Layers::default();
            #[derive(Clone, Copy, PartialEq)]
            enum Work {
                Field,
                ReplanFrame,
                SteadyFrame,
                ParticleStep,
            }
            let mut run = |work: Work| -> Result<f64> {
                let replan = matches!(work, Work::Field | Work::ReplanFrame);
                renderer.update(&gpu.device, &gpu.queue, &frame, &view, &layers, replan);
                let t0 = wall_ms();
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                match work {
                    Work::Field => renderer.render_field(&mut encoder),
                    Work::ReplanFrame | Work::SteadyFrame => {
                        renderer.render(&mut encoder, &target_view)
                    }
                    Work::ParticleStep => renderer.step_particles(&mut encoder, 1),
                }
                gpu.queue.submit([encoder.finish()]);
                gpu.device
                    .poll(wgpu::PollType::Wait {
                        submission_index: None,
                        timeout: None,
                    })
                    .map_err(|e| anyhow::anyhow!("waiting for the GPU: {e}"))?;
                Ok(wall_ms() - t0)
            };
            let mut best = |work: Work| -> Result<f64> {
                let mut ms = f64::INFINITY;
                for _ in 0..3 {
                    ms = ms.min(run(work)?);
                }
                Ok(ms)
            };
            let field_ms = best(Work::Field)?;
            let replan_ms = best(Work::ReplanFrame)?;
            let steady_ms = best(Work::SteadyFrame)?;
            let particle_ms = best(Work::ParticleStep)?;
            let particle_col = if particles {
                format!("{particle_ms:.2}")
            } else {
                "n/a".to_string()
            };
            let mevals = (width as f64 * height as f64 * n as f64) / (field_ms * 1e-3) / 1e6;
            println!(
                "{n:>7} {:>9} {field_ms:>9.1} {replan_ms:>11.1} {steady_ms:>10.1} {particle_col:>10} {mevals:>9.0} {cpu1:>11.0} {cpun:>11.0} {:>9.1}x",
                path.name(),
                cpun / field_ms
            );
        }
    }
    println!(
        "field: the panel sum per pixel alone; replan fr.: a frame that re-evaluates the field; \
         steady fr.: a frame that reuses it (composite, particle step, trails, overlay); \
         particles: one step of the particles in use ({} here, of {}) with its trail pass",
        panelnav::render::particle_pass::particles_in_use(
            (DVec2::ZERO, DVec2::new(2.4, 3.4)),
            &panelnav::render::headless::arena_view(
                (DVec2::ZERO, DVec2::new(2.4, 3.4)),
                width,
                height
            )
        ),
        panelnav::render::particle_pass::PARTICLE_COUNT
    );
    println!(
        "CPU columns: f64 evaluation of every 10th pixel in x and y, scaled to the full frame; {} threads",
        rayon::current_num_threads()
    );
    Ok(())
}
