//! An exclusive lock on an output directory, so that two processes never
//! write one directory's results at once (two sweeps appending to one
//! `summary.csv` would record every run twice).
//!
//! The lock is an advisory `flock` on the hidden file `.fullcar.lock` in
//! the directory, taken without waiting and held until the [`DirLock`] is
//! dropped or the process ends (a killed process releases it too). The
//! file itself stays: removing it would let a third process lock a new
//! file while the second still holds the old one.

use crate::error::{Error, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

/// The lock file's name inside a locked directory.
pub const LOCK_FILE: &str = ".fullcar.lock";

/// A held lock on a directory (released when dropped).
#[derive(Debug)]
#[must_use = "the directory is unlocked when the lock is dropped"]
pub struct DirLock {
    _file: File,
    path: PathBuf,
}

impl DirLock {
    /// Locks the existing directory `dir` for this process, or fails at
    /// once, naming `dir`, when another process holds it.
    pub fn acquire(dir: &Path) -> Result<Self> {
        let path = dir.join(LOCK_FILE);
        let err = |message: String| Error::Io { path: dir.display().to_string(), message };
        // The lock file is ours: a symlink or anything but a regular file there is refused.
        if let Ok(m) = std::fs::symlink_metadata(&path) {
            if !m.file_type().is_file() {
                return Err(err(format!("{LOCK_FILE} in it is not a regular file; remove it")));
            }
        }
        let file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&path).map_err(|e| err(format!("cannot create the lock file {LOCK_FILE}: {e}")))?;
        match file.try_lock() {
            Ok(()) => Ok(Self { _file: file, path }),
            Err(TryLockError::WouldBlock) => Err(err(format!(
                "another fullcar process is writing to this directory (it holds {LOCK_FILE}); wait for it to finish or choose another directory"
            ))),
            Err(TryLockError::Error(e)) => Err(err(format!("cannot lock {LOCK_FILE}: {e}"))),
        }
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_a_directory_is_refused_until_the_first_is_dropped() {
        let dir = std::env::temp_dir().join(format!("fullcar-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let first = DirLock::acquire(&dir).unwrap();
        // flock locks belong to the open file: a second open in the same process conflicts too.
        let e = DirLock::acquire(&dir).unwrap_err().to_string();
        assert!(e.contains("another fullcar process is writing to this directory"), "{e}");
        drop(first);
        let again = DirLock::acquire(&dir).unwrap();
        assert!(again.path().ends_with(LOCK_FILE));
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
