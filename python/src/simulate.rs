//! Simulations from Python: one run with its arrays, and sweeps over many scenarios on a pool
//! of threads with the interpreter released (each run is a pure function of its scenario and
//! seed, so a sweep's summaries are those of the runs made one by one).

use crate::scenario::PyScenario;
use crate::to_py_err;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use panelnav::{Options, PlannerKind, Scenario, Simulation, Status, Summary};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// The planner named as on the command line (`--planner`).
pub(crate) fn planner_kind(name: &str) -> PyResult<PlannerKind> {
    match name {
        "flow" => Ok(PlannerKind::Flow),
        "apf" => Ok(PlannerKind::Apf),
        other => Err(PyValueError::new_err(format!(
            "planner {other:?}: expected \"flow\" or \"apf\""
        ))),
    }
}

/// `scenario` with its seed replaced where one is given.
fn seeded(scenario: &Scenario, seed: Option<u64>) -> Scenario {
    let mut sc = scenario.clone();
    if let Some(seed) = seed {
        sc.sim.seed = seed;
    }
    sc
}

/// Run to the end: arrived, stalled or out of time.
fn run(scenario: Scenario, kind: PlannerKind, record: bool) -> panelnav::Result<Simulation> {
    let options = Options::default().with_planner(kind).with_record(record);
    let mut sim = Simulation::new(scenario, options)?;
    while sim.step()? == Status::Running {}
    Ok(sim)
}

/// The summary as JSON text: the keys of `panelnav sim --json`.
fn summary_json(summary: &Summary) -> PyResult<String> {
    serde_json::to_string(summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The status's name in Python: "reached", "stalled", "followers-late" or "timeout".
fn status_name(status: Status) -> &'static str {
    match status {
        Status::Reached => "reached",
        Status::Stalled => "stalled",
        Status::FollowersLate => "followers-late",
        Status::Timeout => "timeout",
        _ => "running",
    }
}

/// What one run returns to Python.
type RunArrays<'py> = (
    String,
    &'static str,
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Vec<(usize, usize, f64)>,
);

/// One simulation: (summary JSON, status name, poses (steps, robots, 3), times (steps,), formation
/// distances (steps, pairs), least clearance (steps,), the pairs as (i, j, desired)).
#[pyfunction]
#[pyo3(signature = (scenario, planner = "flow", seed = None))]
pub(crate) fn simulate_arrays<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    planner: &str,
    seed: Option<u64>,
) -> PyResult<RunArrays<'py>> {
    let kind = planner_kind(planner)?;
    let sc = seeded(&scenario.inner, seed);
    let sim = py.detach(|| run(sc, kind, true)).map_err(to_py_err)?;
    let log = sim.log();
    let robots = sim.robots().len();
    let pairs = sim.scenario().formation.distances.clone();
    let mut poses = Array3::<f64>::zeros((log.len(), robots, 3));
    let mut distances = Array2::<f64>::zeros((log.len(), pairs.len()));
    let mut times = Array1::<f64>::zeros(log.len());
    let mut clearance = Array1::<f64>::zeros(log.len());
    for (k, rec) in log.iter().enumerate() {
        times[k] = rec.time_s;
        clearance[k] = rec.clearance_m;
        for (r, pose) in rec.poses.iter().enumerate().take(robots) {
            for (c, value) in pose.iter().enumerate() {
                poses[[k, r, c]] = *value;
            }
        }
        for (p, d) in rec.distances_m.iter().enumerate().take(pairs.len()) {
            distances[[k, p]] = *d;
        }
    }
    Ok((
        summary_json(&sim.summary())?,
        status_name(sim.status()),
        poses.into_pyarray(py),
        times.into_pyarray(py),
        distances.into_pyarray(py),
        clearance.into_pyarray(py),
        pairs,
    ))
}

/// Many simulations on `threads` threads (None: every core), the interpreter released while
/// they run; returns each run's summary JSON, in order. The first failing run's error is
/// raised, naming its index.
#[pyfunction]
#[pyo3(signature = (scenarios, planner = "flow", threads = None))]
pub(crate) fn sweep_summaries(
    py: Python<'_>,
    scenarios: Vec<PyScenario>,
    planner: &str,
    threads: Option<usize>,
) -> PyResult<Vec<String>> {
    use rayon::prelude::*;
    let kind = planner_kind(planner)?;
    if threads == Some(0) {
        return Err(PyValueError::new_err("processes: must be at least 1"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("starting the sweep's threads: {e}")))?;
    let scenes: Vec<Scenario> = scenarios.into_iter().map(|s| s.inner).collect();
    let results: Vec<Result<Summary, (usize, panelnav::Error)>> = py.detach(|| {
        pool.install(|| {
            scenes
                .into_par_iter()
                .enumerate()
                .map(|(k, sc)| {
                    run(sc, kind, false)
                        .map(|s| s.summary())
                        .map_err(|e| (k, e))
                })
                .collect()
        })
    });
    results
        .into_iter()
        .map(|r| match r {
            Ok(summary) => summary_json(&summary),
            Err((k, e)) => {
                let err = to_py_err(e);
                let msg = format!("scenarios[{k}]: {}", err.value(py));
                Err(if err.is_instance_of::<PyValueError>(py) {
                    PyValueError::new_err(msg)
                } else {
                    PyRuntimeError::new_err(msg)
                })
            }
        })
        .collect()
}
