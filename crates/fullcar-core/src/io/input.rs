//! Bounded reads of input files: every file the engine reads (scenario,
//! vehicle, actuator and sweep TOML, road CSV, a sweep's `summary.csv`, MCAP
//! logs read back from Python) goes through [`read_input`], which accepts
//! only regular files (symlinks to them included) of at most a limit.
//!
//! A FIFO, a device (`/dev/zero`, `/dev/urandom`), a socket or a directory
//! is refused before anything is read: its type is checked on the path, and
//! again on the opened file, which is opened non-blocking so that a FIFO
//! nobody writes cannot block. The size is checked on the metadata and the
//! read is capped at `limit + 1` bytes, so a file that grows meanwhile
//! cannot exhaust memory either.

use super::sys;
use crate::error::{Error, Result};
use std::fs::OpenOptions;
use std::io::Read;
use std::path::Path;

const MIB: u64 = 1 << 20;

/// Largest TOML input (scenario, vehicle, actuator, sweep file): 4 MiB.
pub const MAX_TOML_BYTES: u64 = 4 * MIB;
/// Largest road CSV (a measured profile): 64 MiB.
pub const MAX_ROAD_CSV_BYTES: u64 = 64 * MIB;
/// Largest `summary.csv` a sweep resumes from: 1 GiB.
pub const MAX_SUMMARY_CSV_BYTES: u64 = 1024 * MIB;
/// Largest MCAP log read back (`fullcar.read_mcap`): 4 GiB.
pub const MAX_MCAP_BYTES: u64 = 4096 * MIB;

/// Formats a byte count for messages: `4 MiB`, `1.5 GiB`, `12 bytes`.
pub fn format_bytes(n: u64) -> String {
    const UNITS: [(&str, u64); 3] = [("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (unit, size) in UNITS {
        if n >= size {
            let x = n as f64 / size as f64;
            return if n % size == 0 { format!("{} {unit}", n / size) } else { format!("{x:.1} {unit}") };
        }
    }
    format!("{n} bytes")
}

fn io_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Io { path: path.display().to_string(), message: message.into() }
}

fn not_regular(path: &Path, meta: &std::fs::Metadata) -> Error {
    io_err(path, format!("is {}, not a regular file (inputs must be regular files)", sys::kind_name(meta)))
}

fn too_large(path: &Path, size: String, limit: u64) -> Error {
    io_err(path, format!("is {size}, more than the {} an input of this kind may have", format_bytes(limit)))
}

/// Reads all of the regular file `path`, refusing anything else and files
/// larger than `limit` bytes. Errors name the path.
///
/// ```
/// use fullcar_core::io::read_input;
/// let p = std::env::temp_dir().join(format!("fullcar-input-doc-{}", std::process::id()));
/// std::fs::write(&p, b"hello").unwrap();
/// assert_eq!(read_input(&p, 5).unwrap(), b"hello");
/// assert!(read_input(&p, 4).unwrap_err().to_string().contains("more than the 4 bytes"));
/// # std::fs::remove_file(&p).unwrap();
/// ```
pub fn read_input(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let err = |e: std::io::Error| io_err(path, e.to_string());
    // Checked on the path first, so that nothing but a regular file is ever opened.
    let meta = std::fs::metadata(path).map_err(err)?;
    if !meta.is_file() {
        return Err(not_regular(path, &meta));
    }
    if meta.len() > limit {
        return Err(too_large(path, format!("{} bytes", meta.len()), limit));
    }
    let file = sys::nonblocking(OpenOptions::new().read(true)).open(path).map_err(err)?;
    // ...and on the open file: the path may have been replaced meanwhile.
    let meta = file.metadata().map_err(err)?;
    if !meta.is_file() {
        return Err(not_regular(path, &meta));
    }
    sys::set_blocking(&file).map_err(err)?;
    let mut bytes = Vec::with_capacity(meta.len().min(limit) as usize);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes).map_err(err)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, format!("more than {}", format_bytes(limit)), limit));
    }
    Ok(bytes)
}

/// [`read_input`] as UTF-8 text; invalid UTF-8 is an error naming the line.
pub fn read_input_text(path: &Path, limit: u64) -> Result<String> {
    let bytes = read_input(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = 1 + e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count();
        Error::DataLine { source_name: path.display().to_string(), line, message: "is not valid UTF-8 text".into() }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    fn dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("fullcar-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_fifo_nobody_writes_is_refused_without_blocking() {
        let d = dir("fifo");
        let fifo = d.join("road.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(made.success());
        // In a thread, so that a blocking open fails the test instead of hanging it.
        let (tx, rx) = std::sync::mpsc::channel();
        let p = fifo.clone();
        std::thread::spawn(move || tx.send(read_input(&p, MAX_ROAD_CSV_BYTES).map_err(|e| e.to_string())));
        let got = rx.recv_timeout(Duration::from_secs(10)).expect("read_input blocked on a FIFO");
        let e = got.unwrap_err();
        assert!(e.contains("road.csv: is a FIFO, not a regular file"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn devices_and_directories_are_refused_before_reading() {
        let start = Instant::now();
        for dev in ["/dev/zero", "/dev/urandom", "/dev/null"] {
            let e = read_input(Path::new(dev), MAX_TOML_BYTES).unwrap_err().to_string();
            assert!(e.contains("is a character device, not a regular file"), "{e}");
        }
        let d = dir("dir");
        let e = read_input(&d, MAX_TOML_BYTES).unwrap_err().to_string();
        assert!(e.contains("is a directory, not a regular file"), "{e}");
        assert!(start.elapsed() < Duration::from_secs(5));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_oversize_file_is_refused_and_one_at_the_limit_read() {
        let d = dir("size");
        let p = d.join("s.toml");
        std::fs::write(&p, vec![b'#'; 1000]).unwrap();
        assert_eq!(read_input(&p, 1000).unwrap().len(), 1000);
        let e = read_input(&p, 999).unwrap_err().to_string();
        assert!(e.contains("s.toml: is 1000 bytes, more than the 999 bytes"), "{e}");
        // A sparse file far over the TOML limit: refused from its metadata.
        let big = d.join("big.toml");
        std::fs::File::create(&big).unwrap().set_len(MAX_TOML_BYTES + 1).unwrap();
        let e = read_input(&big, MAX_TOML_BYTES).unwrap_err().to_string();
        assert!(e.contains("more than the 4 MiB"), "{e}");
        // Through a symlink: the target is read.
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&p, d.join("link.toml")).unwrap();
            assert_eq!(read_input(&d.join("link.toml"), 1000).unwrap().len(), 1000);
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn invalid_utf8_names_its_line() {
        let d = dir("utf8");
        let p = d.join("s.toml");
        std::fs::write(&p, b"a = 1\nb = 2\nc = \"\xff\"\n").unwrap();
        let e = read_input_text(&p, MAX_TOML_BYTES).unwrap_err().to_string();
        assert!(e.ends_with("s.toml line 3: is not valid UTF-8 text"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn byte_counts_read_as_people_write_them() {
        assert_eq!(format_bytes(12), "12 bytes");
        assert_eq!(format_bytes(4 << 20), "4 MiB");
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
    }
}
