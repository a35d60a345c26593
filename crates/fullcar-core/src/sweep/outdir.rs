//! The output directory of a sweep: created, locked against a second
//! writer, checked writable before any simulation, and cleared of the
//! temporary files that dead processes left.

use crate::error::{Error, Result};
use crate::io::{kind_name, probe_dir, remove_stale_temp_files_once, DirLock};
use std::path::Path;

/// Creates `dir` (a directory, or a symlink to one; `-` and other kinds of
/// file are refused), takes its exclusive lock ([`DirLock`]: a second
/// sweep into it fails at once instead of recording every run twice),
/// proves it writable (writes and removes a probe file) and removes the
/// temporary files of processes that no longer run. Keep the returned lock
/// for as long as the sweep writes.
pub fn prepare_output_dir(dir: &Path) -> Result<DirLock> {
    let err = |what: &str, e: &dyn std::fmt::Display| Error::Io { path: dir.display().to_string(), message: format!("output directory is not writable ({what}: {e})") };
    if dir.as_os_str() == "-" {
        return Err(Error::Io { path: "-".into(), message: "a sweep writes a directory, not standard output".into() });
    }
    if let Ok(m) = std::fs::metadata(dir) {
        if !m.is_dir() {
            return Err(Error::Io { path: dir.display().to_string(), message: format!("output directory is {}, not a directory", kind_name(&m)) });
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| err("cannot create it", &e))?;
    let lock = DirLock::acquire(dir)?;
    probe_dir(dir).map_err(|e| err("cannot create and remove a file in it", &e))?;
    remove_stale_temp_files_once(dir);
    Ok(lock)
}
