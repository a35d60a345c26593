//! File access for the Python package, by the core's rules
//! (`fullcar_core::io`): bounded reads of regular files, and writes that
//! replace only regular files (atomically) and stream to `-`, FIFOs and
//! character devices.

use crate::detached;
use fullcar_core::io::{read_input, write_output, MAX_MCAP_BYTES};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::path::PathBuf;

/// The bytes of an MCAP log to read back: a regular file of at most
/// `fullcar_core::io::MAX_MCAP_BYTES` (a FIFO or a device is refused
/// without blocking).
#[pyfunction]
fn read_mcap_bytes<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyBytes>> {
    let bytes = detached(py, move || read_input(&path, MAX_MCAP_BYTES))?;
    Ok(PyBytes::new(py, &bytes))
}

/// Writes `data` to `path` by the output rules (the report's markdown and
/// figures).
#[pyfunction]
fn write_output_bytes(py: Python<'_>, path: PathBuf, data: Bound<'_, PyBytes>) -> PyResult<()> {
    let data = data.as_bytes();
    detached(py, move || write_output(&path, data))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_mcap_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(write_output_bytes, m)?)?;
    Ok(())
}
