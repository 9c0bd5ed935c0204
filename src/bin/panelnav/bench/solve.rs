//! `panelnav bench solve`: full re-plans, right-hand-side solves and drag re-plans of the panel
//! system, against nalgebra's LU and (where python3 with numpy is installed) numpy's
//! `linalg.solve` of the same size, timed in the same run.
//!
//! Scenes: a ring of circles (circle 0, the one dragged, holds about a tenth of the panels) at
//! sizes up to 6000 unknowns, the `forest` preset's pillars (a pillar near the middle is
//! dragged), and `paper-fig4` at the panels of the page's drag measurement
//! (`tests/e2e/drag_replan.mjs`: 4.3 mm, its obstacle 1 dragged, which holds over a third of
//! the panels). Every re-plan goes through the [`Planner`], so the figures are what the simulation
//! and the page pay: the path it took is printed beside each.

use crate::wall_ms;
use anyhow::{Context, Result};
use glam::DVec2;
use panelnav::panel::planner::{INCREMENTAL_MAX_SIZE, MIXED_MIN_SIZE};
use panelnav::panel::{self, Body, FlowConditions, Method, Planner, Sink, SolvePath};
use std::process::Command;

/// Sizes of the ring rows.
const SIZES: [usize; 8] = [56, 120, 256, 682, 1000, 2000, 4000, 6000];
/// Largest size for the separate dense `f64` factorisation and nalgebra's LU (both are
/// minutes at the top sizes and are not what the planner does there).
const DENSE_MAX: usize = 2000;
/// Panel length of the page's drag measurement in paper-fig4 (m; `tests/e2e/drag_replan.mjs`).
const PAGE_DRAG_PANEL_LENGTH_M: f64 = 0.0043;
/// Steps of a drag (1 cm each, one direction, as a pointer drag).
const DRAG_STEPS: usize = 12;

/// Which family of paths a planner path belongs to (`path` in `--json`).
fn family(p: SolvePath) -> &'static str {
    match p {
        SolvePath::Factorised | SolvePath::Reused | SolvePath::None => "dense",
        SolvePath::Incremental => "incremental",
        SolvePath::Schur | SolvePath::FarDrag => "schur",
        SolvePath::Hierarchical => "hierarchical",
    }
}

/// The paths of a row's full re-plan and drag.
#[derive(Debug, serde::Serialize)]
struct Paths {
    full: &'static str,
    drag: &'static str,
}

/// One row of the benchmark.
#[derive(Debug, serde::Serialize)]
struct Row {
    scene: &'static str,
    n: usize,
    method: &'static str,
    /// Assembly of the whole matrix (`null` above [`DENSE_MAX`]).
    assemble_ms: Option<f64>,
    /// `f64` LU of the assembled matrix (`null` above [`DENSE_MAX`]).
    factor_ms: Option<f64>,
    /// A new right-hand side on the geometry's settled factorisation.
    rhs_ms: f64,
    /// The same on the fresh full re-plan's factorisation (refined when it is mixed-precision).
    rhs_refined_ms: f64,
    /// A full re-plan by a fresh planner: assembly, factorisation, solve, flow.
    full_ms: f64,
    /// Median drag step.
    drag_ms: f64,
    /// Slowest drag step (a re-centred expansion frame).
    drag_worst_ms: f64,
    /// Announcing the drag (the static block's factorisation).
    drag_start_ms: f64,
    drag_path: &'static str,
    drag_products: usize,
    drag_residual: f64,
    path: Paths,
    /// Why the full re-plan did not take its fastest path, if it did not.
    fallback: Option<&'static str>,
    nalgebra_lu_ms: Option<f64>,
    numpy_solve_ms: Option<f64>,
}

fn time_ms<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = wall_ms();
    let v = f();
    (v, wall_ms() - t0)
}

fn best(repeats: usize, f: &mut dyn FnMut() -> f64) -> f64 {
    (0..repeats).map(|_| f()).fold(f64::INFINITY, f64::min)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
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

/// The `forest` preset's bodies (known map: inflated obstacles) and the pillar dragged, the
/// one nearest the middle.
fn forest() -> Result<(Vec<Body>, usize)> {
    let sc = panelnav::sim::presets::preset("forest")?;
    let bodies = panel::build_bodies(&sc.shapes(), sc.inflation(), sc.flow.panel_length)
        .context("building the forest's bodies")?;
    let middle = (sc.arena.min.0 + sc.arena.max.0) * 0.5;
    let dragged = (0..bodies.len())
        .min_by(|&a, &b| {
            let (da, db) = (
                bodies[a].interior.distance(middle),
                bodies[b].interior.distance(middle),
            );
            da.total_cmp(&db)
        })
        .unwrap_or(0);
    Ok((bodies, dragged))
}

/// `paper-fig4`'s bodies at the page's drag panel length (known map: inflated obstacles) and
/// the obstacle the page's drag measurement moves.
fn paper_fig4() -> Result<(Vec<Body>, usize)> {
    let sc = panelnav::sim::presets::preset("paper-fig4")?;
    let bodies = panel::build_bodies(&sc.shapes(), sc.inflation(), PAGE_DRAG_PANEL_LENGTH_M)
        .context("building paper-fig4's bodies")?;
    Ok((bodies, 1))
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

fn unknowns(method: Method, bodies: &[Body]) -> usize {
    panel::solver::unknowns(method, bodies)
}

fn measure(
    scene: &'static str,
    bodies: &[Body],
    dragged: usize,
    method: Method,
    numpy_ms: Option<f64>,
) -> Result<Row> {
    let cond = conditions(bodies.len());
    let n = unknowns(method, bodies);
    let repeats = if n > INCREMENTAL_MAX_SIZE { 2 } else { 3 };
    let (assemble_ms, factor_ms, nalgebra_lu_ms) = if n <= DENSE_MAX {
        // The row-major assembly the planner makes (no copy into another layout).
        let assemble_ms = best(3, &mut || {
            time_ms(|| panel::solver::assemble_row_major(method, bodies)).1
        });
        let rows = panel::solver::assemble_row_major(method, bodies);
        let size = n;
        let factor_ms = best(3, &mut || {
            let copy = rows.clone();
            time_ms(|| panel::dense::DenseLu::factor_rows(copy, size)).1
        });
        let nalgebra_lu_ms = best(3, &mut || {
            let m = nalgebra::DMatrix::from_row_slice(size, size, &rows);
            time_ms(move || m.lu()).1
        });
        (Some(assemble_ms), Some(factor_ms), Some(nalgebra_lu_ms))
    } else {
        (None, None, None)
    };
    // Full re-plans by fresh planners; the last one is kept for the right-hand sides.
    let mut planner = Planner::new();
    let mut full_ms = f64::INFINITY;
    for _ in 0..repeats {
        let mut fresh = Planner::new();
        let (result, ms) = time_ms(|| fresh.plan(method, bodies, &cond));
        result?;
        full_ms = full_ms.min(ms);
        planner = fresh;
    }
    let full = planner.last;
    let rhs_refined_ms = best(3, &mut || time_ms(|| planner.solve_rhs(bodies, &cond)).1);
    // Settle: right-hand sides until the planner keeps its factorisation for good (an f64 LU
    // once refined solves have paid for it).
    for _ in 0..(n / 50 + 2) {
        planner.plan(method, bodies, &cond)?;
    }
    let rhs_ms = best(3, &mut || time_ms(|| planner.solve_rhs(bodies, &cond)).1);
    // Drag: the body announced, then moved 1 cm a step in one direction.
    let (_, drag_start_ms) = time_ms(|| planner.prepare_motion(&[dragged]));
    let mut moved = bodies.to_vec();
    let mut steps = Vec::with_capacity(DRAG_STEPS);
    let mut last = planner.last;
    let mut drag_path = SolvePath::None;
    for _ in 0..DRAG_STEPS {
        let delta = DVec2::new(0.01, 0.004);
        moved[dragged].contour.iter_mut().for_each(|p| *p += delta);
        moved[dragged].interior += delta;
        let (result, ms) = time_ms(|| planner.plan(method, &moved, &cond));
        result?;
        last = planner.last;
        // The path the drag runs on: the one most steps took.
        if drag_path == SolvePath::None
            || matches!(last.path, SolvePath::Schur | SolvePath::FarDrag)
        {
            drag_path = last.path;
        }
        steps.push(ms);
    }
    let drag_worst_ms = steps.iter().copied().fold(0.0, f64::max);
    Ok(Row {
        scene,
        n,
        method: method.name(),
        assemble_ms,
        factor_ms,
        rhs_ms,
        rhs_refined_ms,
        full_ms,
        drag_ms: median(steps),
        drag_worst_ms,
        drag_start_ms,
        drag_path: drag_path.name(),
        drag_products: last.products,
        drag_residual: last.relative_residual,
        path: Paths {
            full: family(full.path),
            drag: family(drag_path),
        },
        fallback: full.fallback,
        nalgebra_lu_ms,
        numpy_solve_ms: numpy_ms,
    })
}

fn cell(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |t| format!("{t:.3}"))
}

/// Run the benchmark: a table, or one JSON object per line with `json`.
pub fn run(json: bool) -> Result<()> {
    let (forest_bodies, forest_dragged) = forest()?;
    let forest_n = unknowns(Method::LinearVortex, &forest_bodies);
    let (page_bodies, page_dragged) = paper_fig4()?;
    let page_n = unknowns(Method::LinearVortex, &page_bodies);
    let mut sizes: Vec<usize> = SIZES.to_vec();
    sizes.push(forest_n);
    sizes.push(page_n);
    let numpy = numpy_times(&sizes);
    if !json {
        out!(
            "panel solve benchmark (ring: circles, circle 0 dragged holds ~10 % of the panels; forest: the preset's pillars, the middle one dragged; paper-fig4: the page's drag scene at 4.3 mm panels, obstacle 1 dragged holds ~37 %; best of 3, 2 above {INCREMENTAL_MAX_SIZE} unknowns; 2 threads)"
        );
        match &numpy {
            Some(_) => {
                out!("numpy: linalg.solve of the same size (dense LU), timed in this run")
            }
            None => out!(
                "numpy: not available (python3 with numpy not found; PANELNAV_PYTHON names another interpreter)"
            ),
        }
        out!(
            "{:>10} {:>5} {:>13} {:>9} {:>9} {:>9} {:>12} {:>9} {:>9} {:>9} {:>9} {:>13} {:>10} {:>9} {:>8} {:>8} {:>8}",
            "scene",
            "N",
            "method",
            "assemble",
            "factor",
            "full",
            "full path",
            "rhs-only",
            "drag",
            "worst",
            "start",
            "drag path",
            "nalgebra",
            "numpy",
            "full/np",
            "rhs/np",
            "drag/np"
        );
    }
    let mut scenes: Vec<(&'static str, Vec<Body>, usize, Option<f64>)> = SIZES
        .iter()
        .enumerate()
        .map(|(i, &n)| ("ring", ring(n), 0, numpy.as_ref().map(|t| t[i])))
        .collect();
    scenes.push((
        "forest",
        forest_bodies,
        forest_dragged,
        numpy.as_ref().map(|t| t[SIZES.len()]),
    ));
    scenes.push((
        "paper-fig4",
        page_bodies,
        page_dragged,
        numpy.as_ref().map(|t| t[SIZES.len() + 1]),
    ));
    for (scene, bodies, dragged, numpy_ms) in &scenes {
        let methods: &[Method] = if *scene != "ring" {
            &[Method::LinearVortex]
        } else {
            &[Method::LinearVortex, Method::SourceVortex]
        };
        for &method in methods {
            let row = measure(scene, bodies, *dragged, method, *numpy_ms)?;
            if json {
                out!("{}", serde_json::to_string(&row)?);
                continue;
            }
            let ratio = |x: f64| numpy_ms.map_or("-".to_string(), |np| format!("{:.2}x", x / np));
            out!(
                "{:>10} {:>5} {:>13} {:>9} {:>9} {:>9.3} {:>12} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>13} {:>10} {:>9} {:>8} {:>8} {:>8}",
                row.scene,
                row.n,
                row.method,
                cell(row.assemble_ms),
                cell(row.factor_ms),
                row.full_ms,
                row.path.full,
                row.rhs_ms,
                row.drag_ms,
                row.drag_worst_ms,
                row.drag_start_ms,
                format!("{} {}", row.drag_path, row.drag_products),
                cell(row.nalgebra_lu_ms),
                cell(*numpy_ms),
                ratio(row.full_ms),
                ratio(row.rhs_ms),
                ratio(row.drag_ms),
            );
            if let Some(why) = row.fallback {
                out!("       ({}: {why})", row.n);
            }
        }
    }
    if !json {
        out!(
            "times in ms; full = a fresh planner's re-plan (assembly, factorisation: f32 + f64 refinement from {} unknowns where the condition allows, hierarchical above {INCREMENTAL_MAX_SIZE}; solve; flow);",
            MIXED_MIN_SIZE
        );
        out!(
            "rhs-only = a new right-hand side on the settled factorisation; factor = f64 LU alone; assemble, factor and nalgebra up to {DENSE_MAX} unknowns;"
        );
        out!(
            "drag = the dragged body announced (start), then {DRAG_STEPS} re-plans moving it 1 cm each: median and worst step, path and static solves (sweeps) of the last"
        );
    }
    Ok(())
}
