//! The few operating-system calls the file rules need: who we are (to read
//! permission bits ourselves, since root passes every permission check),
//! whether a process is alive (to tell a stale temporary file from one in
//! use), and non-blocking opens (so that a FIFO never blocks an open).

use std::fs::{File, Metadata, OpenOptions};

/// `true` when the permission bits of `meta` let this process write the
/// file in place, judged as for an ordinary user even when we are root: a
/// file without a write bit for its owner is never writable; the owner uses
/// the owner bit, a member of the file's group the group bit, anyone else
/// the other bit.
#[cfg(unix)]
pub fn writable_by_bits(meta: &Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    let mode = meta.mode();
    if mode & 0o200 == 0 {
        return false;
    }
    // SAFETY: geteuid and getegid cannot fail and touch no memory.
    let (uid, gid) = unsafe { (libc::geteuid(), libc::getegid()) };
    if meta.uid() == uid {
        return true;
    }
    if meta.gid() == gid || supplementary_groups().contains(&meta.gid()) {
        return mode & 0o020 != 0;
    }
    mode & 0o002 != 0
}

/// Without Unix permission bits: the read-only flag.
#[cfg(not(unix))]
pub fn writable_by_bits(meta: &Metadata) -> bool {
    !meta.permissions().readonly()
}

#[cfg(unix)]
fn supplementary_groups() -> Vec<libc::gid_t> {
    // SAFETY: a count query (size 0, no buffer), then a buffer of that size.
    unsafe {
        let n = libc::getgroups(0, std::ptr::null_mut());
        if n <= 0 {
            return Vec::new();
        }
        let mut groups = vec![0 as libc::gid_t; n as usize];
        let m = libc::getgroups(n, groups.as_mut_ptr());
        groups.truncate(m.max(0) as usize);
        groups
    }
}

/// Whether the process `pid` exists (also when it belongs to another user).
/// Pids that are not a single positive process id count as alive, so that
/// nothing is removed on their account.
#[cfg(unix)]
pub fn process_alive(pid: u32) -> bool {
    let Ok(p) = libc::pid_t::try_from(pid) else { return true };
    if p <= 0 {
        return true;
    }
    // SAFETY: signal 0 only checks that the process exists.
    let r = unsafe { libc::kill(p, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// Without a way to ask: every process counts as alive.
#[cfg(not(unix))]
pub fn process_alive(_pid: u32) -> bool {
    true
}

/// Adds `O_NONBLOCK` to `options`: opening a FIFO then never waits for the
/// other end (a read-only open returns at once, a write-only one fails
/// with `ENXIO` when nobody reads).
#[cfg(unix)]
pub fn nonblocking(options: &mut OpenOptions) -> &mut OpenOptions {
    use std::os::unix::fs::OpenOptionsExt;
    options.custom_flags(libc::O_NONBLOCK)
}

/// No FIFOs to worry about.
#[cfg(not(unix))]
pub fn nonblocking(options: &mut OpenOptions) -> &mut OpenOptions {
    options
}

/// Clears `O_NONBLOCK` on an open file, for ordinary blocking reads and
/// writes after a [`nonblocking`] open.
#[cfg(unix)]
pub fn set_blocking(file: &File) -> std::io::Result<()> {
    use std::os::unix::io::AsRawFd;
    let fd = file.as_raw_fd();
    // SAFETY: fcntl on a descriptor this `File` owns, with integer arguments.
    unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFL);
        if flags < 0 || libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) < 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// Nothing to clear.
#[cfg(not(unix))]
pub fn set_blocking(_file: &File) -> std::io::Result<()> {
    Ok(())
}

/// Whether this OS error means "no process has the FIFO open for reading".
#[cfg(unix)]
pub fn is_no_reader(e: &std::io::Error) -> bool {
    e.raw_os_error() == Some(libc::ENXIO)
}

/// No FIFOs.
#[cfg(not(unix))]
pub fn is_no_reader(_e: &std::io::Error) -> bool {
    false
}

/// What kind of file `meta` describes, in words, for error messages.
pub fn kind_name(meta: &Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    if t.is_file() {
        return "a regular file";
    }
    if t.is_symlink() {
        return "a symbolic link";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Whether `meta` is a FIFO or a character device: written as a stream.
pub fn is_stream(meta: &Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        t.is_fifo() || t.is_char_device()
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        false
    }
}

/// The identity of an existing file (device and inode), to tell whether two
/// paths name one file.
#[cfg(unix)]
pub fn file_id(meta: &Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((meta.dev(), meta.ino()))
}

/// Without inodes: none (canonical paths are compared instead).
#[cfg(not(unix))]
pub fn file_id(_meta: &Metadata) -> Option<(u64, u64)> {
    None
}
