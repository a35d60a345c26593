//! Writing a run's signals back into the engine's MCAP log format.

use crate::detached;
use crate::scenario::scenario;
use fullcar_core::metrics::summarize;
use fullcar_core::scenario::RunOutput;
use fullcar_core::sim::SimResult;
use fullcar_core::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use fullcar_core::io::{check_distinct, check_output};
use std::path::{Path, PathBuf};

const ROAD: [&str; 4] = ["road_fl", "road_fr", "road_rl", "road_rr"];

/// Rebuilds the run of `scenario_spec` from named series (`names[i]` is row
/// `i` of `series`) and the engine's outputs, commands and road names.
fn run_from_series(
    scenario_spec: &str,
    controller: &str,
    time_s: Vec<f64>,
    names: &[String],
    series: Vec<Vec<f64>>,
    log_rate_hz: Option<f64>,
) -> fullcar_core::Result<(fullcar_core::scenario::Scenario, RunOutput)> {
    let mut s = scenario(scenario_spec)?;
    let n = time_s.len();
    if n < 2 {
        return Err(Error::invalid("time", "needs at least 2 samples to log", n as f64));
    }
    let dt_s = time_s[1] - time_s[0];
    if !(dt_s > 0.0 && dt_s.is_finite()) {
        return Err(Error::invalid("time", "must increase in equal finite steps", dt_s));
    }
    if let Some(k) = time_s.windows(2).position(|w| ((w[1] - w[0]) - dt_s).abs() > 1e-9 * dt_s.max(1.0)) {
        return Err(Error::invalid("time", &format!("is not uniformly sampled at index {k}"), time_s[k + 1] - time_s[k]));
    }
    let mut by_name: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for (name, v) in names.iter().zip(series) {
        if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
            return Err(Error::invalid(&format!("signals['{name}']"), "must be finite", *bad));
        }
        by_name.insert(name, v);
    }
    let mut take = |name: &str| {
        by_name.remove(name).ok_or_else(|| Error::UnknownName {
            what: "signal (needed by the log)".into(),
            name: name.into(),
            expected: names.join(", "),
        })
    };
    let plant = s.build_plant()?;
    // The outputs the scenario records (`sim.outputs`; all by default).
    let rows = s.sim.output_rows(plant.output_names())?;
    let output_names: Vec<String> = rows.iter().map(|&i| plant.output_names()[i].clone()).collect();
    let outputs = output_names.iter().map(|o| take(o)).collect::<fullcar_core::Result<Vec<_>>>()?;
    let command_names = plant.command_names();
    let commands = command_names.iter().map(|c| take(c)).collect::<fullcar_core::Result<Vec<_>>>()?;
    let road = [take(ROAD[0])?, take(ROAD[1])?, take(ROAD[2])?, take(ROAD[3])?];
    let result = SimResult { dt_s, time_s, output_names, outputs, command_names, commands, road, clipped_commands: 0, plant: plant.model() };
    let summary = summarize(&result, &s.vehicle)?;
    // Whatever else was passed (e.g. controller series) goes to `/controller`.
    let extra_series = by_name.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    s.sim.log_rate_hz = match log_rate_hz {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => return Err(Error::invalid("log_rate_hz", "must be finite and > 0", r)),
        None => 1.0 / dt_s,
    };
    let run = RunOutput { controller: controller.to_string(), result, summary, design: None, controller_stats: None, extra_series };
    Ok((s, run))
}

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
        let (s, run) = run_from_series(&spec, &ctrl, time_s, &names, rows, log_rate_hz)?;
        out.write(&fullcar_core::log::mcap_bytes(&s, &run)?)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(write_mcap, m)?)?;
    Ok(())
}
