//! Points in from Python: anything numpy reads as an (n, 2) float array of finite
//! coordinates (an array, a list of pairs), checked once here.

use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use panelnav::glam::DVec2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The rows of `points` as points; what is not an (n, 2) array of finite numbers is a
/// `ValueError` naming `what` and the row.
pub(crate) fn points_from(points: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<DVec2>> {
    let np = points.py().import("numpy")?;
    let array = np
        .call_method1("ascontiguousarray", (points, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    let ndim: usize = array.getattr("ndim")?.extract()?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if ndim != 2 || shape[1] != 2 {
        return Err(PyValueError::new_err(format!(
            "{what}: expected an (n, 2) array of x, y, got shape {shape:?}"
        )));
    }
    let array = array.cast_into::<PyArray2<f64>>()?;
    let readonly = array.readonly();
    debug_assert_eq!(readonly.shape()[1], 2);
    readonly
        .as_array()
        .rows()
        .into_iter()
        .enumerate()
        .map(|(k, row)| {
            let p = DVec2::new(row[0], row[1]);
            if p.is_finite() {
                Ok(p)
            } else {
                Err(PyValueError::new_err(format!(
                    "{what}[{k}]: ({}, {}) is not a finite point",
                    row[0], row[1]
                )))
            }
        })
        .collect()
}
