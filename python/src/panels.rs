//! `panelnav.PanelSystem`: the panel method alone, on the caller's own polygons and discs.
//! The matrix is assembled and factorised once; each `solve` takes new conditions.

use crate::flow::PyFlow;
use crate::points::points_from;
use crate::to_py_err;
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1};
use panelnav::geometry::Shape;
use panelnav::glam::DVec2;
use panelnav::panel::{Element, FlowConditions, Method, PanelSystem, Sink, build_bodies};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The conditions of a solve, from Python values.
fn conditions(
    freestream: (f64, f64),
    sink: Option<(f64, f64, f64)>,
    circulations: Option<Vec<f64>>,
    bodies: usize,
) -> PyResult<FlowConditions> {
    let freestream = DVec2::new(freestream.0, freestream.1);
    if !freestream.is_finite() {
        return Err(PyValueError::new_err("freestream: must be finite"));
    }
    let sink = match sink {
        Some((x, y, strength)) => {
            if !(x.is_finite() && y.is_finite() && strength.is_finite()) {
                return Err(PyValueError::new_err(
                    "sink: (x, y, strength) must be finite",
                ));
            }
            Some(Sink {
                position: DVec2::new(x, y),
                strength,
            })
        }
        None => None,
    };
    let circulations = circulations.unwrap_or_else(|| vec![0.0; bodies]);
    if circulations.len() != bodies {
        return Err(PyValueError::new_err(format!(
            "circulations: one per body ({bodies}), got {}",
            circulations.len()
        )));
    }
    if let Some(k) = circulations.iter().position(|g| !g.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "circulations[{k}]: must be finite"
        )));
    }
    Ok(FlowConditions {
        freestream,
        sink,
        circulations,
        wall_motions: Vec::new(),
    })
}

/// A body from Python: a dict {"center": (x, y), "radius": r} is a disc, anything else an
/// (n, 2) array of polygon vertices (either orientation).
fn shape_from(k: usize, body: &Bound<'_, PyAny>) -> PyResult<Shape> {
    if let Ok(d) = body.cast::<PyDict>() {
        let center: (f64, f64) = d
            .get_item("center")?
            .ok_or_else(|| PyValueError::new_err(format!("bodies[{k}]: a disc needs \"center\"")))?
            .extract()?;
        let radius: f64 = d
            .get_item("radius")?
            .ok_or_else(|| PyValueError::new_err(format!("bodies[{k}]: a disc needs \"radius\"")))?
            .extract()?;
        return Ok(Shape::Circle {
            center: DVec2::new(center.0, center.1),
            radius,
        });
    }
    Ok(Shape::Polygon(points_from(body, &format!("bodies[{k}]"))?))
}

/// The panel method on the caller's bodies: assembled and factorised once, solved for any
/// freestream, sink and circulations, evaluated anywhere.
#[pyclass(name = "PanelSystem", module = "panelnav._core")]
pub(crate) struct PyPanelSystem {
    system: PanelSystem,
    flow: Option<panelnav::panel::Flow>,
    freestream: (f64, f64),
    sink: Option<(f64, f64, f64)>,
    circulations: Option<Vec<f64>>,
}

impl PyPanelSystem {
    /// The last solved flow.
    fn solved(&self) -> PyResult<&panelnav::panel::Flow> {
        self.flow
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("PanelSystem: call solve() first"))
    }
}

#[pymethods]
impl PyPanelSystem {
    /// Panel `bodies` (each an (n, 2) array of vertices or {"center": (x, y), "radius": r})
    /// into panels of at most `panel_length` m with `method` ("linear-vortex",
    /// "source-vortex" or "lumped-vortex"); the conditions are those `solve()` uses by default.
    #[new]
    #[pyo3(signature = (bodies, method = "linear-vortex", freestream = (1.0, 0.0), sink = None, circulations = None, panel_length = 0.05))]
    fn new(
        py: Python<'_>,
        bodies: Vec<Bound<'_, PyAny>>,
        method: &str,
        freestream: (f64, f64),
        sink: Option<(f64, f64, f64)>,
        circulations: Option<Vec<f64>>,
        panel_length: f64,
    ) -> PyResult<Self> {
        let method: Method = serde_json::from_value(serde_json::Value::String(method.into()))
            .map_err(|_| {
                PyValueError::new_err(format!(
                    "method {method:?}: expected \"linear-vortex\", \"source-vortex\" or \"lumped-vortex\""
                ))
            })?;
        if bodies.is_empty() {
            return Err(PyValueError::new_err("bodies: give at least one body"));
        }
        let shapes = bodies
            .iter()
            .enumerate()
            .map(|(k, b)| Ok((format!("bodies[{k}]"), shape_from(k, b)?)))
            .collect::<PyResult<Vec<_>>>()?;
        let system = py
            .detach(|| {
                let built = build_bodies(&shapes, 0.0, panel_length)?;
                PanelSystem::new(method, built)
            })
            .map_err(to_py_err)?;
        // Check the default conditions now, so a bad one is refused where it was given.
        conditions(
            freestream,
            sink,
            circulations.clone(),
            system.bodies().len(),
        )?;
        Ok(PyPanelSystem {
            system,
            flow: None,
            freestream,
            sink,
            circulations,
        })
    }

    /// Solve for the given conditions (each defaults to the constructor's) and return the
    /// flow; `strengths`, `velocity` and `stream_function` then describe it.
    #[pyo3(signature = (freestream = None, sink = None, circulations = None))]
    fn solve(
        &mut self,
        py: Python<'_>,
        freestream: Option<(f64, f64)>,
        sink: Option<(f64, f64, f64)>,
        circulations: Option<Vec<f64>>,
    ) -> PyResult<PyFlow> {
        let cond = conditions(
            freestream.unwrap_or(self.freestream),
            sink.or(self.sink),
            circulations.or_else(|| self.circulations.clone()),
            self.system.bodies().len(),
        )?;
        let system = &self.system;
        let flow = py.detach(|| system.solve(&cond)).map_err(to_py_err)?;
        self.flow = Some(flow.clone());
        Ok(PyFlow { inner: flow })
    }

    /// The solved unknown of each panel, in body order: the vortex sheet's strength at the
    /// panel's first node (m/s) for "linear-vortex", the source strength per unit length
    /// (m/s) for "source-vortex", the point vortex's circulation (m^2/s) for "lumped-vortex".
    #[getter]
    fn strengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let flow = self.solved()?;
        let values: Vec<f64> = flow
            .elements
            .iter()
            .filter_map(|e| match *e {
                Element::LinearVortex { gamma_a, .. } => Some(gamma_a),
                Element::Panel { sigma, .. } => Some(sigma),
                Element::PointVortex { gamma, .. } => Some(gamma),
                _ => None,
            })
            .collect();
        Ok(Array1::from(values).into_pyarray(py))
    }

    /// Velocity (m/s) of the solved flow at each row of an (n, 2) array.
    fn velocity<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let flow = PyFlow {
            inner: self.solved()?.clone(),
        };
        flow.velocity(py, points)
    }

    /// Stream function (m^2/s) of the solved flow at each row of an (n, 2) array.
    fn stream_function<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let flow = PyFlow {
            inner: self.solved()?.clone(),
        };
        flow.stream_function(py, points)
    }

    /// The boundary-condition residual of the solved flow, relative to its right-hand side.
    fn residual(&self) -> PyResult<f64> {
        Ok(self.system.relative_residual(self.solved()?))
    }

    /// Each body's panel nodes, counter-clockwise: a list of (m, 2) arrays.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, numpy::PyArray2<f64>>> {
        self.system
            .bodies()
            .iter()
            .map(|b| {
                let mut a = numpy::ndarray::Array2::<f64>::zeros((b.contour.len(), 2));
                for (k, p) in b.contour.iter().enumerate() {
                    a[[k, 0]] = p.x;
                    a[[k, 1]] = p.y;
                }
                a.into_pyarray(py)
            })
            .collect()
    }

    /// The number of panels over every body.
    #[getter]
    fn panel_count(&self) -> usize {
        self.system.panel_count()
    }

    /// The method's name.
    #[getter]
    fn method(&self) -> &'static str {
        self.system.method().name()
    }

    fn __repr__(&self) -> String {
        format!(
            "PanelSystem(bodies={}, panels={}, method={:?}, solved={})",
            self.system.bodies().len(),
            self.system.panel_count(),
            self.system.method().name(),
            self.flow.is_some()
        )
    }
}
