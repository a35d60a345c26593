//! Atomic file writes: a temporary file in the destination's directory,
//! synced, then renamed over the destination, so that an interrupted
//! process never leaves a half-written file under the final name.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// The marker in the names of temporary files: `.NAME.tmp-PID-N`.
pub const TMP_MARKER: &str = ".tmp-";

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically (temporary file in the same
/// directory, then a rename). On failure the temporary file is removed and
/// the error names `path`.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("fullcar-atomic-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let p = dir.join("out.txt");
/// fullcar_core::log::write_atomic(&p, b"hello").unwrap();
/// assert_eq!(std::fs::read(&p).unwrap(), b"hello");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{name}{TMP_MARKER}{}-{n}", std::process::id()));
    let io = |e: std::io::Error| Error::Io { path: path.display().to_string(), message: e.to_string() };
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Proves `dir` writable by creating and removing a probe file in it.
pub(crate) fn probe_dir(dir: &Path) -> std::io::Result<()> {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let probe = dir.join(format!(".fullcar-write-probe{TMP_MARKER}{}-{n}", std::process::id()));
    std::fs::write(&probe, b"probe")?;
    std::fs::remove_file(&probe)
}

/// Checks, before any work is done, that [`write_atomic`] can later write
/// `path`: its directory exists and accepts a new file, and `path` is not a
/// directory. The error names `path`. (A disk that fills up meanwhile still
/// fails the write itself, which then leaves nothing under `path`.)
///
/// ```
/// use fullcar_core::log::check_writable;
/// assert!(check_writable(&std::env::temp_dir().join("fullcar-check-doc.mcap")).is_ok());
/// let e = check_writable(std::path::Path::new("/etc/passwd/x.mcap")).unwrap_err();
/// assert!(e.to_string().starts_with("/etc/passwd/x.mcap: cannot write here"));
/// ```
pub fn check_writable(path: &Path) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let err = |message: String| Error::Io { path: path.display().to_string(), message: format!("cannot write here ({message})") };
    if path.is_dir() {
        return Err(err("it is a directory".into()));
    }
    if !dir.is_dir() {
        let what = if dir.exists() { "is not a directory" } else { "does not exist" };
        return Err(err(format!("{} {what}", dir.display())));
    }
    probe_dir(dir).map_err(|e| err(format!("cannot create a file in {}: {e}", dir.display())))
}

/// Whether `file_name` is a temporary file left by [`write_atomic`] (e.g.
/// by a killed process).
pub fn is_temp_file(file_name: &str) -> bool {
    file_name.starts_with('.') && file_name.contains(TMP_MARKER)
}
