//! `panelnav.Scenario`: a validated scenario (the format of `src/sim/scenario.md`).

use crate::to_py_err;
use panelnav::Scenario;
use panelnav::sim::{presets, random};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A validated scenario: arena, robots, target, obstacles, flow, control and time stepping.
/// Make one with `Scenario.preset(name)`, `Scenario.load(path)`, `Scenario.from_dict(d)`,
/// `Scenario.from_json(text)` or `Scenario.random(seed)`; it is immutable (`with_seed` and
/// `from_dict(s.to_dict() | {...})` make changed copies).
#[pyclass(name = "Scenario", module = "panelnav._core", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct PyScenario {
    pub(crate) inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// A built-in preset by name (`Scenario.presets()` lists them).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let inner = presets::preset(name).map_err(to_py_err)?;
        Ok(PyScenario { inner })
    }

    /// The names of the built-in presets.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        presets::names()
    }

    /// A preset name or a scenario JSON file, as the command line takes them.
    #[staticmethod]
    fn load(name_or_path: std::path::PathBuf) -> PyResult<Self> {
        let inner = Scenario::load(&name_or_path).map_err(to_py_err)?;
        Ok(PyScenario { inner })
    }

    /// Parse and validate scenario JSON text; errors name the JSON path.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let inner = Scenario::from_json(text).map_err(to_py_err)?;
        Ok(PyScenario { inner })
    }

    /// A scenario from a dict shaped as the JSON format; errors name the JSON path.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (d,))
            .map_err(|e| PyValueError::new_err(format!("scenario: not JSON-serialisable: {e}")))?
            .extract()?;
        Self::from_json(&text)
    }

    /// A random scene of a benchmark family, a pure function of `seed`: `"plain"` (the
    /// `bench nav` scenes), `"hard"` (traps, thin walls, spurs) or `"dynamic"` (movers).
    #[staticmethod]
    #[pyo3(signature = (seed, kind = "plain"))]
    fn random(seed: u64, kind: &str) -> PyResult<Self> {
        let inner = match kind {
            "plain" => random::random_scenario(seed),
            "hard" => random::random_hard_scenario(seed),
            "dynamic" => random::random_dynamic_scenario(seed),
            other => {
                return Err(PyValueError::new_err(format!(
                    "kind {other:?}: expected \"plain\", \"hard\" or \"dynamic\""
                )));
            }
        };
        Ok(PyScenario { inner })
    }

    /// The scenario as a dict shaped as its JSON.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(py
            .import("json")?
            .call_method1("loads", (self.to_json(),))?
            .unbind())
    }

    /// The scenario as pretty JSON text.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// A copy with another sensor-noise seed (`sim.seed`).
    fn with_seed(&self, seed: u64) -> Self {
        let mut inner = self.inner.clone();
        inner.sim.seed = seed;
        PyScenario { inner }
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The number of robots (the leader first).
    #[getter]
    fn robots(&self) -> usize {
        self.inner.robots.len()
    }

    /// The sensor-noise seed (`sim.seed`).
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.sim.seed
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, robots={}, obstacles={}, seed={})",
            self.inner.name,
            self.inner.robots.len(),
            self.inner.obstacles.len(),
            self.inner.sim.seed
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}
