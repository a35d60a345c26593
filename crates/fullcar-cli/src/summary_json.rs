//! The summary JSON shared by `run --summary-json` and other commands
//! (written atomically by the core's `write_atomic`).

use crate::error::CliError;
use fullcar_core::metrics::Summary;
use serde_json::json;
use fullcar_core::log::write_atomic;
use std::path::Path;

/// `{"scenario": .., "controller": .., "metrics": {output: {metric: value}}}`.
pub fn summary_json(scenario: &str, controller: &str, s: &Summary) -> serde_json::Value {
    json!({"scenario": scenario, "controller": controller, "metrics": s.metrics})
}

/// Writes `v` to `path` atomically: a temporary file in the same directory,
/// then a rename, so an interrupted run never leaves a half-written file.
pub fn write_json_file(path: &Path, v: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(v)?;
    Ok(write_atomic(path, text.as_bytes())?)
}
