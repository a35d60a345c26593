//! A run rebuilt from named time series (signals computed or edited
//! outside the engine), so that it can be summarised and logged as the
//! engine logs its own runs.

use crate::error::{Error, Result};
use crate::metrics::summarize;
use crate::scenario::{RunOutput, Scenario};
use crate::sim::SimResult;
use std::collections::BTreeMap;

/// The road series a run needs, one per wheel.
pub const ROAD_SERIES: [&str; 4] = ["road_fl", "road_fr", "road_rl", "road_rr"];

/// Rebuilds a run of `scenario` from named series (`names[i]` is row `i`
/// of `series`, sampled at `time_s`): the outputs the scenario records, the
/// plant's commands and the four road heights are taken by name, the
/// summary is computed again from them, and any other series goes to
/// `/controller`. `log_rate_hz` (default: every sample) becomes the
/// scenario's log rate. Returns the scenario and the run, ready for
/// [`mcap_bytes`](super::mcap_bytes).
pub fn run_from_series(
    mut s: Scenario,
    controller: &str,
    time_s: Vec<f64>,
    names: &[String],
    series: Vec<Vec<f64>>,
    log_rate_hz: Option<f64>,
) -> Result<(Scenario, RunOutput)> {
    let n = time_s.len();
    if n < 2 {
        return Err(Error::invalid("time", "needs at least 2 samples to log", n as f64));
    }
    let dt_s = time_s[1] - time_s[0];
    if !(dt_s > 0.0 && dt_s.is_finite()) {
        return Err(Error::invalid("time", "must increase in equal finite steps", dt_s));
    }
    if let Some(k) = time_s.windows(2).position(|w| ((w[1] - w[0]) - dt_s).abs() > 1e-9 * dt_s.max(1.0)) {
        return Err(Error::invalid("time", format!("is not uniformly sampled at index {k}"), time_s[k + 1] - time_s[k]));
    }
    if names.len() != series.len() {
        return Err(Error::Dimension(format!("{} signal names for {} series", names.len(), series.len())));
    }
    let mut by_name: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for (name, v) in names.iter().zip(series) {
        if v.len() != n {
            return Err(Error::Dimension(format!("signals['{name}'] has {} samples, time has {n}", v.len())));
        }
        if by_name.contains_key(name.as_str()) {
            return Err(Error::invalid(format!("signals['{name}']"), "is given twice", f64::NAN));
        }
        if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
            return Err(Error::invalid(format!("signals['{name}']"), "must be finite", *bad));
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
    let outputs = output_names.iter().map(|o| take(o)).collect::<Result<Vec<_>>>()?;
    let command_names = plant.command_names();
    let commands = command_names.iter().map(|c| take(c)).collect::<Result<Vec<_>>>()?;
    let road = [take(ROAD_SERIES[0])?, take(ROAD_SERIES[1])?, take(ROAD_SERIES[2])?, take(ROAD_SERIES[3])?];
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

