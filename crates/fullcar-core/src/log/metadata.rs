//! The MCAP `Metadata` records that make a log self-describing.
//!
//! | name | keys |
//! |---|---|
//! | `scenario` | `name`, `model`, `controller`, `toml` (the scenario spec as TOML) |
//! | `vehicle` | every resolved vehicle parameter (`sprung_mass_kg` ...) |
//! | `controller_gains` | (with an LQR design) `state_names`, `command_names` (comma separated) and `K.<command>.<state>`, the gain of `u = -K x` |
//! | `summary` | every metric, `output.metric` |
//! | `log` | `dt_s`, `log_step` (samples per message), `log_rate_hz`, `samples` (messages per topic) |
//!
//! Numbers are written with Rust's shortest round-trip formatting.

use crate::error::{Error, Result};
use crate::scenario::{RunOutput, Scenario};
use std::collections::BTreeMap;

/// `(record name, string map)` for every metadata record of a log.
pub fn metadata_records(scenario: &Scenario, run: &RunOutput, log_step: usize, samples: usize) -> Result<Vec<(String, BTreeMap<String, String>)>> {
    let mut out = Vec::new();
    let toml = toml::to_string(&scenario.spec)
        .map_err(|e| Error::Numerical(format!("serialising the scenario spec to TOML: {e}")))?;
    let mut s = BTreeMap::new();
    s.insert("name".to_string(), scenario.name.clone());
    s.insert("model".to_string(), scenario.kind.name().to_string());
    s.insert("controller".to_string(), run.controller.clone());
    s.insert("toml".to_string(), toml);
    out.push(("scenario".to_string(), s));
    let vehicle = scenario.vehicle.fields().into_iter().map(|(k, v)| (k.to_string(), format!("{v}"))).collect();
    out.push(("vehicle".to_string(), vehicle));
    if let Some(d) = &run.design {
        let states = &d.design_sys.state_names;
        let commands = &run.result.command_names;
        let mut g = BTreeMap::new();
        g.insert("state_names".to_string(), states.join(","));
        g.insert("command_names".to_string(), commands.join(","));
        for (i, c) in commands.iter().enumerate().take(d.k_named.nrows()) {
            for (j, s) in states.iter().enumerate().take(d.k_named.ncols()) {
                g.insert(format!("K.{c}.{s}"), format!("{}", d.k_named[(i, j)]));
            }
        }
        out.push(("controller_gains".to_string(), g));
    }
    let summary = run.summary.flatten().into_iter().map(|(k, v)| (k, format!("{v}"))).collect();
    out.push(("summary".to_string(), summary));
    let dt = run.result.dt_s;
    let mut l = BTreeMap::new();
    l.insert("dt_s".to_string(), format!("{dt}"));
    l.insert("log_step".to_string(), log_step.to_string());
    l.insert("log_rate_hz".to_string(), format!("{}", 1.0 / (dt * log_step as f64)));
    l.insert("samples".to_string(), samples.to_string());
    out.push(("log".to_string(), l));
    Ok(out)
}
