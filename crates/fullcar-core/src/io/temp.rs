//! Temporary files of atomic writes, named `.NAME.fullcar-tmp-PID-N` beside their
//! destination. While one exists it is registered, so that an interrupted
//! process removes its own ([`remove_temp_files`], which the CLI's Ctrl-C
//! handler calls), and those of processes that died (a kill, a power cut)
//! are removed by the next write into the same directory
//! ([`remove_stale_temp_files`]).

use super::sys;
use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// The marker in the names of temporary files: `.NAME.fullcar-tmp-PID-N`
/// (it names fullcar, so that no other program's `.x.tmp-...` file is ever
/// taken for one and removed as stale).
pub const TMP_MARKER: &str = ".fullcar-tmp-";

static COUNTER: AtomicU64 = AtomicU64::new(0);
/// The temporary files of this process that exist now.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Set by [`remove_temp_files`]: no new temporary file may be created.
static CLOSING: AtomicBool = AtomicBool::new(false);
/// Directories this process has already cleared of stale temporary files.
static CLEARED: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);

fn in_flight() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    IN_FLIGHT.lock().unwrap_or_else(|p| p.into_inner())
}

/// Whether `file_name` is a temporary file of an atomic write (e.g. one
/// left by a killed process).
pub fn is_temp_file(file_name: &str) -> bool {
    file_name.starts_with('.') && file_name.contains(TMP_MARKER)
}

/// The process id in a temporary file's name `.NAME.fullcar-tmp-PID-N`.
fn temp_file_pid(file_name: &str) -> Option<u32> {
    if !file_name.starts_with('.') {
        return None;
    }
    let (_, tail) = file_name.rsplit_once(TMP_MARKER)?;
    let (pid, n) = tail.split_once('-')?;
    n.parse::<u64>().ok()?;
    pid.parse().ok()
}

/// Removes every temporary file this process is writing, and refuses new
/// ones from then on: for a signal handler that is about to exit.
pub fn remove_temp_files() {
    let list = in_flight();
    CLOSING.store(true, Ordering::SeqCst);
    for p in list.iter() {
        let _ = std::fs::remove_file(p);
    }
}

/// Removes the temporary files in `dir` whose process is no longer alive,
/// and returns how many. Temporary files of live processes (another
/// `fullcar` writing there now) are kept.
pub fn remove_stale_temp_files(dir: &Path) -> usize {
    let own = std::process::id();
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_file_pid) else { continue };
        if pid == own || sys::process_alive(pid) {
            continue;
        }
        // Only regular files (a symlink or a directory with such a name is not ours).
        if entry.file_type().is_ok_and(|t| t.is_file()) && std::fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// [`remove_stale_temp_files`] once per directory and process (a sweep
/// writes many files into one directory; listing it before each would cost
/// quadratic time).
pub(crate) fn remove_stale_temp_files_once(dir: &Path) {
    let key = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let first = CLEARED.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert_with(HashSet::new).insert(key);
    if first {
        remove_stale_temp_files(dir);
    }
}

/// A registered temporary file: removed when dropped unless
/// [`persist`](Self::persist)ed.
pub(crate) struct TempFile {
    path: PathBuf,
    file: File,
    kept: bool,
}

impl TempFile {
    /// Creates `.NAME.fullcar-tmp-PID-N` in `dir` (never an existing file), with the
    /// permission bits `mode` when given (those of the file it replaces).
    pub(crate) fn create(dir: &Path, name: &str, mode: Option<u32>) -> std::io::Result<Self> {
        let mut list = in_flight();
        if CLOSING.load(Ordering::SeqCst) {
            return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"));
        }
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = dir.join(format!(".{name}{TMP_MARKER}{}-{n}", std::process::id()));
        let file = OpenOptions::new().write(true).create_new(true).open(&path)?;
        list.push(path.clone());
        drop(list);
        let t = Self { path, file, kept: false };
        #[cfg(unix)]
        if let Some(m) = mode {
            use std::os::unix::fs::PermissionsExt;
            t.file.set_permissions(std::fs::Permissions::from_mode(m & 0o777))?;
        }
        #[cfg(not(unix))]
        let _ = mode;
        Ok(t)
    }

    /// Writes all of `bytes` and syncs them to disk.
    pub(crate) fn write_synced(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.file.write_all(bytes)?;
        self.file.sync_all()
    }

    /// Renames the file to `to` (replacing it).
    pub(crate) fn persist(mut self, to: &Path) -> std::io::Result<()> {
        std::fs::rename(&self.path, to)?;
        self.kept = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let mut list = in_flight();
        if !self.kept {
            let _ = std::fs::remove_file(&self.path);
        }
        if let Some(i) = list.iter().position(|p| *p == self.path) {
            list.swap_remove(i);
        }
    }
}

/// Proves `dir` writable by creating, writing and removing a probe file in
/// it (removed on failure too, e.g. on a full disk).
pub(crate) fn probe_dir(dir: &Path) -> std::io::Result<()> {
    let mut probe = TempFile::create(dir, "fullcar-write-probe", None)?;
    probe.file.write_all(b"probe")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_file_names_give_their_pid() {
        assert_eq!(temp_file_pid(".x.mcap.fullcar-tmp-1234-7"), Some(1234));
        assert_eq!(temp_file_pid(".fullcar-write-probe.fullcar-tmp-99-0"), Some(99));
        assert_eq!(temp_file_pid("x.mcap.fullcar-tmp-1234-7"), None);
        assert_eq!(temp_file_pid(".x.fullcar-tmp-abc-7"), None);
        assert_eq!(temp_file_pid(".x.fullcar-tmp-12"), None);
        // A user's file that only looks like a temporary name is never ours
        // (the marker names fullcar), so a stale-file sweep keeps it.
        assert_eq!(temp_file_pid(".notes.tmp-2023-01"), None);
        assert!(!is_temp_file(".notes.tmp-2023-01"));
    }

    #[test]
    fn stale_temp_files_of_dead_processes_are_removed_and_live_ones_kept() {
        let dir = std::env::temp_dir().join(format!("fullcar-temp-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // A process that has exited: its pid is free (until reused, then the file is kept).
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let stale = dir.join(format!(".x.mcap.fullcar-tmp-{dead}-0"));
        let probe = dir.join(format!(".fullcar-write-probe.fullcar-tmp-{dead}-3"));
        let live = dir.join(format!(".x.mcap.fullcar-tmp-{}-0", std::process::id()));
        let init = dir.join(".x.mcap.fullcar-tmp-1-0");
        let user = dir.join("x.mcap.fullcar-tmp-5-0");
        for p in [&stale, &probe, &live, &init, &user] {
            std::fs::write(p, b"x").unwrap();
        }
        assert_eq!(remove_stale_temp_files(&dir), 2);
        assert!(!stale.exists() && !probe.exists());
        assert!(live.exists() && init.exists() && user.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_dropped_temp_file_is_removed_and_a_persisted_one_renamed() {
        let dir = std::env::temp_dir().join(format!("fullcar-temp-drop-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let t = TempFile::create(&dir, "a", None).unwrap();
        let p = t.path.clone();
        assert!(p.exists() && in_flight().contains(&p));
        drop(t);
        assert!(!p.exists() && !in_flight().contains(&p));
        let mut t = TempFile::create(&dir, "b", Some(0o600)).unwrap();
        t.write_synced(b"hi").unwrap();
        t.persist(&dir.join("b")).unwrap();
        assert_eq!(std::fs::read(dir.join("b")).unwrap(), b"hi");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(std::fs::metadata(dir.join("b")).unwrap().permissions().mode() & 0o777, 0o600);
        }
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
