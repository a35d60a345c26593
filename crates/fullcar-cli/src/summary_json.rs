//! The summary JSON shared by `run --summary-json` and other commands, and
//! atomic file writes.

use crate::error::CliError;
use fullcar_core::metrics::Summary;
use serde_json::json;
use std::io::Write;
use std::path::Path;

/// `{"scenario": .., "controller": .., "metrics": {output: {metric: value}}}`.
pub fn summary_json(scenario: &str, controller: &str, s: &Summary) -> serde_json::Value {
    json!({"scenario": scenario, "controller": controller, "metrics": s.metrics})
}

/// Writes `v` to `path` atomically: a temporary file in the same directory,
/// then a rename, so an interrupted run never leaves a half-written file.
pub fn write_json_file(path: &Path, v: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(v)?;
    write_atomic(path, text.as_bytes())
}

/// Atomic write of `bytes` to `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let io = |e: std::io::Error| CliError::Input(format!("{}: {e}", path.display()));
    let mut f = std::fs::File::create(&tmp).map_err(io)?;
    f.write_all(bytes).and_then(|_| f.sync_all()).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}
