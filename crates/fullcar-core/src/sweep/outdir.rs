//! The output directory of a sweep: created, checked writable before any
//! simulation, and cleared of temporary files a killed process left.

use crate::error::{Error, Result};
use crate::log::{is_temp_file, probe_dir};
use std::path::Path;

/// Creates `dir`, proves it writable (writes and removes a probe file) and
/// removes stale temporary files of [`crate::log::write_atomic`].
pub fn prepare_output_dir(dir: &Path) -> Result<()> {
    let err = |what: &str, e: std::io::Error| Error::Io { path: dir.display().to_string(), message: format!("output directory is not writable ({what}: {e})") };
    std::fs::create_dir_all(dir).map_err(|e| err("cannot create it", e))?;
    probe_dir(dir).map_err(|e| err("cannot create and remove a file in it", e))?;
    for entry in std::fs::read_dir(dir).map_err(|e| err("cannot list it", e))?.flatten() {
        if entry.file_name().to_str().is_some_and(is_temp_file) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    Ok(())
}
