//! Implementations of the CLI subcommands.

use crate::wall_ms;
use anyhow::{Context, Result, bail};
use glam::DVec2;
use panelnav::panel::{self, FlowConditions, Method, PanelSystem, Sink};
use panelnav::sim::{PlannerKind, Simulation, scenario::Scenario};
use std::fmt::Write as _;
use std::path::Path;

/// `panelnav sim`.
pub fn sim(scenario: Scenario, kind: PlannerKind, json: bool, out: Option<&Path>) -> Result<()> {
    let t0 = wall_ms();
    let mut sim = Simulation::new(scenario, kind)
        .context("setting up the simulation")?
        .with_clock(wall_ms);
    sim.record = out.is_some();
    let summary = sim.run().context("running the simulation")?;
    let timing = sim.timing(wall_ms() - t0);
    if json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        println!("timing: {}", serde_json::to_string(&timing)?);
    }
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut traj = String::from("time_s");
        for i in 0..sim.robots().len() {
            let _ = write!(traj, ",x{i},y{i},theta{i},v{i},w{i}");
        }
        traj.push('\n');
        let mut dist = String::from("time_s");
        for (i, j, d) in &sim.scenario().formation.distances {
            let _ = write!(dist, ",d{i}{j}_m,desired{i}{j}_m");
            let _ = d;
        }
        dist.push_str(",clearance_m\n");
        for rec in &sim.log {
            let _ = write!(traj, "{:.3}", rec.time_s);
            for (p, c) in rec.poses.iter().zip(&rec.commands) {
                let _ = write!(
                    traj,
                    ",{:.6},{:.6},{:.6},{:.6},{:.6}",
                    p[0], p[1], p[2], c[0], c[1]
                );
            }
            traj.push('\n');
            let _ = write!(dist, "{:.3}", rec.time_s);
            for (d, (_, _, want)) in rec
                .distances_m
                .iter()
                .zip(&sim.scenario().formation.distances)
            {
                let _ = write!(dist, ",{d:.6},{want}");
            }
            let _ = writeln!(dist, ",{:.6}", rec.clearance_m);
        }
        std::fs::write(dir.join("trajectories.csv"), traj)?;
        std::fs::write(dir.join("distances.csv"), dist)?;
        std::fs::write(
            dir.join("summary.json"),
            serde_json::to_string_pretty(&summary)?,
        )?;
        eprintln!(
            "wrote trajectories.csv, distances.csv, summary.json to {}",
            dir.display()
        );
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

/// `panelnav render`.
pub fn render(scenario: Scenario, out: &Path, size: &str, time_s: f64) -> Result<()> {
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
        &sim, w as u32, h as u32,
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
    Ok(())
}

fn time_ms<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = wall_ms();
    let v = f();
    (v, wall_ms() - t0)
}

/// `panelnav bench solve`: assembly, factorisation and re-solve times against plain nalgebra LU.
pub fn bench_solve() -> Result<()> {
    println!("panel solve benchmark (one thread; a ring of circles; best of 3)");
    println!(
        "{:>6} {:>12} {:>12} {:>12} {:>12} {:>10} {:>14} {:>10}",
        "N",
        "assemble ms",
        "factor ms",
        "rhs-only ms",
        "full ms",
        "GFLOP/s",
        "nalgebra LU ms",
        "speed-up"
    );
    for n in [56usize, 120, 256, 682, 1000, 2000] {
        // k circles sharing n panels.
        let k = (n / 56).clamp(1, 12);
        let per = n / k;
        let mut bodies = Vec::new();
        for c in 0..k {
            let a = std::f64::consts::TAU * c as f64 / k as f64;
            let center = DVec2::new(3.0 * a.cos(), 3.0 * a.sin());
            let count = if c == k - 1 { n - per * (k - 1) } else { per };
            let contour = panelnav::geometry::circle_polygon(center, 0.5, count, 0.0);
            bodies.push(panel::Body {
                name: format!("c{c}"),
                interior: center,
                contour,
            });
        }
        let best = |f: &dyn Fn() -> f64| (0..3).map(|_| f()).fold(f64::INFINITY, f64::min);
        let assemble_ms =
            best(&|| time_ms(|| panel::solver::assemble(Method::SourceVortex, &bodies)).1);
        let matrix = panel::solver::assemble(Method::SourceVortex, &bodies);
        let factor_ms = best(&|| time_ms(|| matrix.partial_piv_lu()).1);
        let nalgebra_ms = best(&|| {
            let m = nalgebra::DMatrix::from_fn(n, n, |i, j| matrix[(i, j)]);
            time_ms(move || m.lu()).1
        });
        let full_ms =
            best(&|| time_ms(|| PanelSystem::new(Method::SourceVortex, bodies.clone())).1);
        let system = PanelSystem::new(Method::SourceVortex, bodies.clone())?;
        let cond = FlowConditions {
            freestream: DVec2::X,
            sink: Some(Sink {
                position: DVec2::new(5.0, 0.0),
                strength: 1.0,
            }),
            circulations: vec![0.3; k],
        };
        let rhs_ms = best(&|| time_ms(|| system.solve(&cond)).1);
        let gflops = (2.0 / 3.0) * (n as f64).powi(3) / (factor_ms * 1e-3) / 1e9;
        println!(
            "{n:>6} {assemble_ms:>12.3} {factor_ms:>12.3} {rhs_ms:>12.3} {full_ms:>12.3} {gflops:>10.2} {nalgebra_ms:>14.3} {:>9.1}x",
            nalgebra_ms / factor_ms
        );
    }
    println!(
        "full = assemble + factor + condition estimate + source-vortex columns; rhs-only = solve with the cached factorisation"
    );
    Ok(())
}
