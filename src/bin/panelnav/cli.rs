//! Implementations of the CLI subcommands.

use crate::wall_ms;
use anyhow::{Context, Result, bail};
use glam::DVec2;
use panelnav::panel;
use panelnav::render::FieldPath;
use panelnav::render::scene::Layers;
use panelnav::{Options, PlannerKind, Scenario, Simulation, Status};
use std::io::IsTerminal;
use std::path::Path;

/// `panelnav sim`.
pub fn sim(scenario: Scenario, kind: PlannerKind, json: bool, out: Option<&Path>) -> Result<()> {
    let t0 = wall_ms();
    let options = Options::default()
        .with_planner(kind)
        .with_clock(wall_ms)
        .with_record(out.is_some());
    let mut sim = Simulation::new(scenario, options).context("setting up the simulation")?;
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
        out!("{}", serde_json::to_string(&summary)?);
    } else {
        out!("{}", serde_json::to_string_pretty(&summary)?);
        out!("timing: {}", serde_json::to_string(&timing)?);
    }
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let pairs = &sim.scenario().formation.distances;
        let mut dist = String::from("time_s");
        for (i, j, _) in pairs {
            dist += &format!(",d{i}{j}_m,desired{i}{j}_m");
        }
        dist.push_str(",clearance_m\n");
        for rec in sim.log() {
            dist += &format!("{:.3}", rec.time_s);
            for (d, (_, _, want)) in rec.distances_m.iter().zip(pairs) {
                dist += &format!(",{d:.6},{want}");
            }
            dist += &format!(",{:.6}\n", rec.clearance_m);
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
        crate::plot::paths_png(&dir.join("paths.png"), &sim, 8).context("plotting the paths")?;
        let mut written = "trajectories.csv, distances.csv, summary.json, paths.png".to_string();
        if !pairs.is_empty() {
            crate::plot::distances_png(&dir.join("distances.png"), &sim)
                .context("plotting the distances")?;
            written.push_str(", distances.png");
        }
        eprintln!("wrote {written} to {}", dir.display());
    }
    Ok(())
}

/// The flow for planning with every obstacle of `scenario` known, from its first leader pose.
pub fn planning_flow(scenario: &Scenario) -> Result<panel::Flow> {
    Simulation::planning_flow(scenario).context("solving the planning flow")
}

/// Most points `field --grid` evaluates.
pub const MAX_GRID_POINTS: usize = 4_000_000;

/// Longest side of an image from `render --size` or `bench render --size` (pixels).
pub const MAX_IMAGE_SIDE: usize = 8192;

/// Parse `AxB` (two whole numbers, `x` or `X` between) given to `flag`; errors name the flag.
fn parse_dims(flag: &str, s: &str, form: &str) -> Result<(usize, usize)> {
    let (a, b) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("{flag} '{s}': expected {form}"))?;
    let side = |t: &str| {
        t.trim()
            .parse::<usize>()
            .with_context(|| format!("{flag} '{s}': expected {form} with whole numbers"))
    };
    Ok((side(a)?, side(b)?))
}

/// `field --grid NXxNY`: 1 <= NX*NY <= [`MAX_GRID_POINTS`].
fn parse_grid(s: &str) -> Result<(usize, usize)> {
    let (nx, ny) = parse_dims("--grid", s, "NXxNY")?;
    if nx == 0 || ny == 0 || nx.checked_mul(ny).is_none_or(|n| n > MAX_GRID_POINTS) {
        bail!("--grid '{s}': need 1 <= NX*NY <= {MAX_GRID_POINTS}");
    }
    Ok((nx, ny))
}

/// `--size WxH` of an image: each side 1 to [`MAX_IMAGE_SIDE`] pixels.
pub fn parse_image_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = parse_dims("--size", s, "WxH")?;
    if !(1..=MAX_IMAGE_SIDE).contains(&w) || !(1..=MAX_IMAGE_SIDE).contains(&h) {
        bail!("--size '{s}': each side 1 to {MAX_IMAGE_SIDE} pixels");
    }
    // Both sides are at most MAX_IMAGE_SIDE, so they fit.
    Ok((w as u32, h as u32))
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
        out!("{}", serde_json::to_string(&items)?);
    } else {
        let mut s = String::from("x,y,u,v,psi\n");
        for (p, v, psi, _) in rows {
            s += &format!("{},{},{:.9e},{:.9e},{:.9e}\n", p.x, p.y, v.x, v.y, psi);
        }
        out_part!("{s}");
    }
    Ok(())
}

/// Parse `--layers` (comma-separated names; when absent every layer but `stagnation`, which
/// costs streamline traces and came later: the default picture stays what it was).
fn parse_layers(spec: Option<&str>) -> Result<Layers> {
    let Some(spec) = spec else {
        return Ok(Layers::default().without(panelnav::session::Layer::Stagnation));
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
    parts: Option<&str>,
) -> Result<()> {
    let layers = parse_layers(layers)?;
    let parts = match parts {
        None => panelnav::session::superposition::FieldParts::SUM,
        Some(spec) => {
            panelnav::session::superposition::FieldParts::parse(spec).context("--parts")?
        }
    };
    let path = match path {
        None => None,
        Some("compute") => Some(FieldPath::Compute),
        Some("fragment") => Some(FieldPath::Fragment),
        Some(other) => bail!("--path: '{other}' is neither compute nor fragment"),
    };
    let (w, h) = parse_image_size(size)?;
    let max_time = scenario.sim.max_time;
    if !(time_s.is_finite() && (0.0..=max_time).contains(&time_s)) {
        bail!("--time {time_s}: must be 0 to the scenario's sim.max_time ({max_time} s)");
    }
    let mut sim =
        Simulation::new(scenario, PlannerKind::Flow).context("setting up the simulation")?;
    // At most sim.max_time / sim.dt steps, which the scenario bounds.
    let steps = (time_s / sim.scenario().sim.dt).round() as u64;
    for _ in 0..steps {
        sim.step()?;
    }
    let image = pollster::block_on(panelnav::render::headless::render_simulation_parts(
        &sim, w, h, &layers, path, parts,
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
