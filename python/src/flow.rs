//! `panelnav.Flow`: a solved potential flow (freestream + sink + panels), evaluated on numpy
//! points; and the planning flow of a scenario, at the start (every obstacle known) or as the
//! leader plans it at a time of the run.

use crate::points::points_from;
use crate::scenario::PyScenario;
use crate::simulate::planner_kind;
use crate::to_py_err;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use panelnav::glam::DVec2;
use panelnav::panel::Flow;
use panelnav::{Options, Simulation, Status};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A solved potential flow: velocity and stream function anywhere.
#[pyclass(name = "Flow", module = "panelnav._core", frozen)]
pub(crate) struct PyFlow {
    pub(crate) inner: Flow,
}

impl PyFlow {
    /// (u, v, psi) at each point, computed with the interpreter released.
    fn sample(&self, py: Python<'_>, points: &[DVec2]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        py.detach(|| {
            let mut u = Vec::with_capacity(points.len());
            let mut v = Vec::with_capacity(points.len());
            let mut psi = Vec::with_capacity(points.len());
            for &p in points {
                let (vel, s) = self.inner.eval(p);
                u.push(vel.x);
                v.push(vel.y);
                psi.push(s);
            }
            (u, v, psi)
        })
    }
}

#[pymethods]
impl PyFlow {
    /// Velocity (m/s) at each row of an (n, 2) array: an (n, 2) array of u, v.
    pub(crate) fn velocity<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts = points_from(points, "points")?;
        let (u, v, _) = self.sample(py, &pts);
        let mut out = Array2::<f64>::zeros((pts.len(), 2));
        for k in 0..pts.len() {
            out[[k, 0]] = u[k];
            out[[k, 1]] = v[k];
        }
        Ok(out.into_pyarray(py))
    }

    /// Stream function (m^2/s) at each row of an (n, 2) array.
    pub(crate) fn stream_function<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let pts = points_from(points, "points")?;
        let (_, _, psi) = self.sample(py, &pts);
        Ok(Array1::from(psi).into_pyarray(py))
    }

    /// (u, v, psi) at each row of an (n, 2) array, three (n,) arrays.
    #[allow(clippy::type_complexity)]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let pts = points_from(points, "points")?;
        let (u, v, psi) = self.sample(py, &pts);
        Ok((
            Array1::from(u).into_pyarray(py),
            Array1::from(v).into_pyarray(py),
            Array1::from(psi).into_pyarray(py),
        ))
    }

    /// Whether each row of an (n, 2) array lies inside a body (the flow there means nothing).
    fn inside<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let pts = points_from(points, "points")?;
        let mask: Vec<bool> = pts
            .iter()
            .map(|&p| self.inner.body_at(p).is_some())
            .collect();
        Ok(Array1::from(mask).into_pyarray(py))
    }

    /// The freestream velocity (m/s).
    #[getter]
    fn freestream(&self) -> (f64, f64) {
        (self.inner.freestream.x, self.inner.freestream.y)
    }

    /// The sink as (x, y, strength), or None.
    #[getter]
    fn sink(&self) -> Option<(f64, f64, f64)> {
        self.inner
            .sink
            .map(|s| (s.position.x, s.position.y, s.strength))
    }

    /// The net circulation of each body (m^2/s, counter-clockwise positive).
    #[getter]
    fn circulations(&self) -> Vec<f64> {
        self.inner.circulations.clone()
    }

    /// The number of bodies.
    #[getter]
    fn bodies(&self) -> usize {
        self.inner.bodies.len()
    }

    /// The number of panels over every body.
    #[getter]
    fn panels(&self) -> usize {
        self.inner.bodies.iter().map(|b| b.panel_count()).sum()
    }

    fn __repr__(&self) -> String {
        format!(
            "Flow(bodies={}, panels={})",
            self.inner.bodies.len(),
            self.panels()
        )
    }
}

/// The planning flow of `scenario`: with `time` None the flow `panelnav field` evaluates (every
/// obstacle known, from the first leader pose); else the leader's own flow after `time`
/// seconds of the run with `planner` (what it has sensed and re-planned by then).
#[pyfunction]
#[pyo3(signature = (scenario, time = None, planner = "flow"))]
pub(crate) fn planning_flow(
    py: Python<'_>,
    scenario: &PyScenario,
    time: Option<f64>,
    planner: &str,
) -> PyResult<PyFlow> {
    let kind = planner_kind(planner)?;
    let sc = scenario.inner.clone();
    let flow = match time {
        None => py
            .detach(|| Simulation::planning_flow(&sc))
            .map_err(to_py_err)?,
        Some(t) => {
            let max_time = sc.sim.max_time;
            if !(t.is_finite() && (0.0..=max_time).contains(&t)) {
                return Err(PyValueError::new_err(format!(
                    "time {t}: must be 0 to the scenario's sim.max_time ({max_time} s)"
                )));
            }
            py.detach(|| -> panelnav::Result<Flow> {
                let mut sim = Simulation::new(sc, Options::default().with_planner(kind))?;
                // At most max_time / dt steps, which the scenario's validation bounds.
                let steps = (t / sim.scenario().sim.dt).round() as u64;
                for _ in 0..steps {
                    if sim.step()? != Status::Running {
                        break;
                    }
                }
                Ok(sim.flow().clone())
            })
            .map_err(to_py_err)?
        }
    };
    Ok(PyFlow { inner: flow })
}
