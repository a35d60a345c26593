//! Standard output of the CLI: everything a command prints goes through
//! [`print`] (the [`out!`] and [`outln!`] macros), never `println!`.
//!
//! `println!` panics when stdout is a closed pipe (`fullcar model --json |
//! head -1`, exit 101). Here a closed pipe (`BrokenPipe`) is not an error:
//! further output is dropped quietly and the command finishes its work
//! (files it writes, its exit status) as it would have. Any other write
//! error (a full disk behind `> file`) is kept and reported by [`finish`]
//! once the command is done (`error: writing to standard output: ...`,
//! exit 1).

use std::io::{ErrorKind, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Set once a write failed: nothing more is written.
static CLOSED: AtomicBool = AtomicBool::new(false);
/// The first write error other than a closed pipe.
static FAILED: Mutex<Option<String>> = Mutex::new(None);

/// Writes `text` to stdout and flushes it (see the module docs for errors).
pub fn print(text: &str) {
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != ErrorKind::BrokenPipe {
            if let Ok(mut f) = FAILED.lock() {
                f.get_or_insert_with(|| e.to_string());
            }
        }
    }
}

/// The first write error other than a closed pipe, if any.
pub fn finish() -> Option<String> {
    FAILED.lock().ok().and_then(|f| f.clone())
}

/// Writes a line to stderr, ignoring a closed stderr (`eprintln!` would panic).
pub fn eprint_line(text: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// [`print`] as a [`Write`]: never fails (a closed pipe drops the text).
pub struct Stdout;

impl Write for Stdout {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        print(&String::from_utf8_lossy(bytes));
        Ok(bytes.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Standard error as a [`Write`] that ignores a closed stderr.
pub struct Stderr;

impl Write for Stderr {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let _ = std::io::stderr().lock().write_all(bytes);
        Ok(bytes.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// `print!` through [`print`].
macro_rules! out {
    ($($arg:tt)*) => { $crate::out::print(&format!($($arg)*)) };
}

/// `println!` through [`print`].
macro_rules! outln {
    ($($arg:tt)*) => { $crate::out::print(&format!("{}\n", format_args!($($arg)*))) };
}
