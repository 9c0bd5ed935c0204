//! `panelnav bench solve`: full re-plans, right-hand-side solves and drag re-plans of the panel
//! system, against nalgebra's LU and (where python3 with numpy is installed) numpy's
//! `linalg.solve` of the same size, timed in the same run.

use crate::wall_ms;
use anyhow::Result;
use glam::DVec2;
use panelnav::panel::{self, Body, FlowConditions, Method, PanelSystem, Planner, Sink};
use std::process::Command;

/// One row of the benchmark.
#[derive(Debug, serde::Serialize)]
struct Row {
    n: usize,
    method: &'static str,
    assemble_ms: f64,
    factor_ms: f64,
    rhs_ms: f64,
    full_ms: f64,
    drag_ms: f64,
    drag_path: &'static str,
    drag_products: usize,
    drag_residual: f64,
    nalgebra_lu_ms: f64,
    numpy_solve_ms: Option<f64>,
}

fn time_ms<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = wall_ms();
    let v = f();
    (v, wall_ms() - t0)
}

fn best(f: &mut dyn FnMut() -> f64) -> f64 {
    (0..3).map(|_| f()).fold(f64::INFINITY, f64::min)
}

/// `n` panels on a ring of circles; circle 0 (the one dragged) holds about a tenth of them.
fn ring(n: usize) -> Vec<Body> {
    let k = (n / 56).clamp(1, 12);
    let first = if k > 1 { (n / 10).max(3) } else { n };
    let per = if k > 1 { (n - first) / (k - 1) } else { 0 };
    (0..k)
        .map(|c| {
            let a = std::f64::consts::TAU * c as f64 / k as f64;
            let center = DVec2::new(3.0 * a.cos(), 3.0 * a.sin());
            let count = match c {
                0 => first,
                c if c == k - 1 => n - first - per * (k - 2),
                _ => per,
            };
            Body {
                name: format!("c{c}"),
                sources: Vec::new(),
                interior: center,
                contour: panelnav::geometry::circle_polygon(center, 0.5, count, 0.0),
            }
        })
        .collect()
}

/// numpy's `linalg.solve` time (best of 3, ms) per size, or `None` where python3 or numpy is
/// missing. `PANELNAV_PYTHON` names another interpreter.
fn numpy_times(sizes: &[usize]) -> Option<Vec<f64>> {
    let python = std::env::var("PANELNAV_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = format!(
        "import time, numpy as np\nrng = np.random.default_rng(1)\nfor n in {sizes:?}:\n    a = rng.standard_normal((n, n)) + n * np.eye(n)\n    b = rng.standard_normal(n)\n    best = 1e9\n    for _ in range(3):\n        t = time.perf_counter(); np.linalg.solve(a, b); best = min(best, time.perf_counter() - t)\n    print(best * 1e3)\n"
    );
    let out = Command::new(python).arg("-c").arg(script).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let times: Vec<f64> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.trim().parse().ok())
        .collect();
    (times.len() == sizes.len()).then_some(times)
}

fn conditions(k: usize) -> FlowConditions {
    FlowConditions {
        freestream: DVec2::X,
        sink: Some(Sink {
            position: DVec2::new(5.0, 0.0),
            strength: 1.0,
        }),
        circulations: vec![0.3; k],
        wall_motions: Vec::new(),
    }
}

fn measure(n: usize, method: Method, numpy_ms: Option<f64>) -> Result<Row> {
    let bodies = ring(n);
    let cond = conditions(bodies.len());
    let assemble_ms = best(&mut || time_ms(|| panel::solver::assemble(method, &bodies)).1);
    let matrix = panel::solver::assemble(method, &bodies);
    let size = matrix.nrows();
    let rows: Vec<f64> = (0..size * size)
        .map(|k| matrix[(k / size, k % size)])
        .collect();
    let factor_ms = best(&mut || {
        let copy = rows.clone();
        time_ms(|| panel::dense::DenseLu::factor_rows(copy, size)).1
    });
    let nalgebra_lu_ms = best(&mut || {
        let m = nalgebra::DMatrix::from_fn(size, size, |i, j| matrix[(i, j)]);
        time_ms(move || m.lu()).1
    });
    let full_ms = best(&mut || time_ms(|| PanelSystem::new(method, bodies.clone())).1);
    let system = PanelSystem::new(method, bodies.clone())?;
    let rhs_ms = best(&mut || time_ms(|| system.solve(&cond)).1);
    // Drag: body 0 moved rigidly by 1 cm and re-planned, starting from a planned geometry.
    let mut planner = Planner::new();
    planner.plan(method, &bodies, &cond)?;
    let mut moved = bodies.clone();
    let mut step = 0;
    let mut last = planner.last;
    let drag_ms = best(&mut || {
        step += 1;
        let delta = DVec2::new(0.01, 0.0) * if step % 2 == 0 { -1.0 } else { 1.0 };
        moved[0].contour.iter_mut().for_each(|p| *p += delta);
        moved[0].interior += delta;
        let (result, ms) = time_ms(|| planner.plan(method, &moved, &cond));
        last = planner.last;
        if result.is_err() { f64::NAN } else { ms }
    });
    Ok(Row {
        n,
        method: method.name(),
        assemble_ms,
        factor_ms,
        rhs_ms,
        full_ms,
        drag_ms,
        drag_path: last.path.name(),
        drag_products: last.products,
        drag_residual: last.relative_residual,
        nalgebra_lu_ms,
        numpy_solve_ms: numpy_ms,
    })
}

/// Run the benchmark: a table, or one JSON object per line with `json`.
pub fn run(json: bool) -> Result<()> {
    let sizes = [56usize, 120, 256, 682, 1000, 2000];
    let numpy = numpy_times(&sizes);
    if !json {
        println!(
            "panel solve benchmark (a ring of circles, circle 0 holds ~10 % of the panels; best of 3; factorisations from {} unknowns on 2 threads)",
            400
        );
        match &numpy {
            Some(_) => println!("numpy: linalg.solve of the same size, timed in this run"),
            None => println!(
                "numpy: not available (python3 with numpy not found; PANELNAV_PYTHON names another interpreter)"
            ),
        }
        println!(
            "{:>5} {:>14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>14} {:>10} {:>9} {:>11} {:>11}",
            "N",
            "method",
            "assemble",
            "factor",
            "rhs-only",
            "full",
            "drag",
            "drag path",
            "nalgebra",
            "numpy",
            "full/numpy",
            "drag/numpy"
        );
    }
    for (i, &n) in sizes.iter().enumerate() {
        let numpy_ms = numpy.as_ref().map(|t| t[i]);
        for method in [Method::LinearVortex, Method::SourceVortex] {
            let row = measure(n, method, numpy_ms)?;
            if json {
                println!("{}", serde_json::to_string(&row)?);
                continue;
            }
            let ratio = |x: f64| numpy_ms.map_or("-".to_string(), |np| format!("{:.2}x", x / np));
            println!(
                "{:>5} {:>14} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>14} {:>10.3} {:>9} {:>11} {:>11}",
                row.n,
                row.method,
                row.assemble_ms,
                row.factor_ms,
                row.rhs_ms,
                row.full_ms,
                row.drag_ms,
                format!("{} {}", row.drag_path, row.drag_products),
                row.nalgebra_lu_ms,
                numpy_ms.map_or("-".to_string(), |t| format!("{t:.3}")),
                ratio(row.full_ms),
                ratio(row.drag_ms),
            );
        }
    }
    if !json {
        println!(
            "times in ms; full = assemble + factor + condition estimate; rhs-only = a new right-hand side on the factorisation;"
        );
        println!(
            "drag = circle 0 moved 1 cm and re-planned by the incremental planner (path and matrix-vector products shown)"
        );
    }
    Ok(())
}
