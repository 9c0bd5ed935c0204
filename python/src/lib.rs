//! `panelnav._core`: the Rust side of the Python package. Thin wrappers over the library's
//! front door ([`panelnav::Scenario`], [`panelnav::Simulation`], [`panelnav::panel`]); the
//! Python package (`python/panelnav/`) adds the idioms (dicts, dataclasses, progress bars).
//! Every library error becomes a Python exception here, once: refusals of the caller's input
//! (a scenario's JSON path, an edit, a geometry, an argument) are `ValueError`, a file that
//! cannot be read `OSError`, the rest (an ill-conditioned system, an internal invariant)
//! `RuntimeError`.

mod flow;
mod panels;
mod points;
mod scenario;
mod simulate;

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// The Python exception for a library error.
pub(crate) fn to_py_err(e: panelnav::Error) -> PyErr {
    match e {
        panelnav::Error::Scenario { .. }
        | panelnav::Error::Edit { .. }
        | panelnav::Error::InvalidArgument(_)
        | panelnav::Error::Geometry { .. } => PyValueError::new_err(e.to_string()),
        panelnav::Error::Io { .. } => PyOSError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<flow::PyFlow>()?;
    m.add_class::<panels::PyPanelSystem>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::sweep_summaries, m)?)?;
    m.add_function(wrap_pyfunction!(flow::planning_flow, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
