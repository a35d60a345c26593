//! Writing a run's signals back into the engine's MCAP log format.

use crate::detached;
use crate::scenario::scenario;
use fullcar_core::log::run_from_series;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use fullcar_core::io::{check_distinct, check_output};
use std::path::{Path, PathBuf};

/// Writes named series of a run of `scenario_spec` as an MCAP log, by the
/// output rules of `fullcar_core::io::output` (atomic for a regular file).
#[pyfunction]
#[pyo3(signature = (path, scenario_spec, controller, time, names, series, log_rate_hz=None))]
#[allow(clippy::too_many_arguments)]
fn write_mcap(
    py: Python<'_>,
    path: PathBuf,
    scenario_spec: &str,
    controller: &str,
    time: PyReadonlyArray1<'_, f64>,
    names: Vec<String>,
    series: PyReadonlyArray2<'_, f64>,
    log_rate_hz: Option<f64>,
) -> PyResult<()> {
    let shape = series.shape().to_vec();
    let time_s = crate::convert::vec1(&time);
    if shape[0] != names.len() || shape[1] != time_s.len() {
        return Err(crate::FullcarError::new_err(format!(
            "series has shape {shape:?}, expected ({}, {}) (one row per name, one column per time)",
            names.len(),
            time_s.len()
        )));
    }
    let a = series.as_array();
    let rows: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.iter().copied().collect()).collect();
    let (spec, ctrl) = (scenario_spec.to_string(), controller.to_string());
    detached(py, move || {
        // Refused before any work: an output the rules forbid, or the scenario file itself.
        let out = check_output(&path)?;
        check_distinct(&[("path", &out)], &[("the scenario file", Path::new(&spec))])?;
        let (s, run) = run_from_series(scenario(&spec)?, &ctrl, time_s, &names, rows, log_rate_hz)?;
        out.write(&fullcar_core::log::mcap_bytes(&s, &run)?)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(write_mcap, m)?)?;
    Ok(())
}
