//! The summary JSON shared by `run --summary-json` and other commands
//! (written by the core's output rules, `fullcar_core::io::write_output`).

use crate::error::CliError;
use fullcar_core::metrics::Summary;
use serde_json::json;
use fullcar_core::io::Output;

/// `{"scenario": .., "controller": .., "metrics": {output: {metric: value}}}`.
pub fn summary_json(scenario: &str, controller: &str, s: &Summary) -> serde_json::Value {
    json!({"scenario": scenario, "controller": controller, "metrics": s.metrics})
}

/// Writes `v` (pretty, with a final newline) to a checked output, by the
/// output rules: atomically for a regular or new file (a temporary file in
/// the same directory, then a rename, so an interrupted run never leaves a
/// half-written file), as a stream for `-`, a FIFO or a character device.
pub fn write_json_file(out: &Output, v: &serde_json::Value) -> Result<(), CliError> {
    let mut text = serde_json::to_string_pretty(v)?;
    text.push('\n');
    Ok(out.write(text.as_bytes())?)
}
