//! Output and input files of the CLI: what `-o` and `--summary-json` do to
//! each kind of path (regular file, symlink, FIFO, character device, `-`,
//! directory, read-only or foreign file, the input itself), temporary files
//! after Ctrl-C and kills, the sweep directory lock and a corrupt
//! `summary.csv`, and inputs that are not regular files or too large.
//!
//! Devices are private `mknod` copies in a temporary directory, never the
//! real `/dev` entries.

use std::fs::OpenOptions;
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fullcar"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fullcar-cli-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `fullcar args` in `dir`, failing the test if it takes over 120 s
/// (a blocked open must fail the test, not hang it).
fn run_in(dir: &Path, args: &[&str]) -> Output {
    let mut child = bin().args(args).current_dir(dir).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    // Drain both pipes while waiting: a child writing more than a pipe
    // buffer (an MCAP on `-o -`) would otherwise block on its write.
    let drain = |r: Option<Box<dyn std::io::Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut r) = r {
                let _ = r.read_to_end(&mut bytes);
            }
            bytes
        })
    };
    let stdout = drain(child.stdout.take().map(|r| Box::new(r) as Box<dyn std::io::Read + Send>));
    let stderr = drain(child.stderr.take().map(|r| Box::new(r) as Box<dyn std::io::Read + Send>));
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return Output { status, stdout: stdout.join().unwrap(), stderr: stderr.join().unwrap() };
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("fullcar {args:?} did not finish in 120 s (blocked?)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A one-line `error: ...` with exit code 2.
fn assert_refused(o: &Output, contains: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: ") && err.contains(contains), "expected '{contains}' in: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

/// A short scenario (fast to run, a small MCAP).
const SHORT: &str = "name = \"short\"\n[road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.1\nwidth_s = 0.1\nspeed_mps = 10.0\n\
[controller]\nkind = \"passive\"\n[sim]\nduration_s = 0.5\nlog_rate_hz = 50.0\n";

/// A private copy of a character device (`major`, `minor`: 1 3 is the null
/// device, 1 7 the full one) at `path`; None, with a message, where mknod
/// or opening the node is not permitted.
fn private_device(path: &Path, major: &str, minor: &str) -> Option<()> {
    let made = Command::new("mknod").arg(path).args(["c", major, minor]).output();
    if !made.as_ref().is_ok_and(|o| o.status.success()) {
        eprintln!("skipped: mknod is not permitted here ({made:?})");
        return None;
    }
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o666)).unwrap();
    if let Err(e) = OpenOptions::new().write(true).open(path) {
        eprintln!("skipped: a mknod device cannot be opened here ({e})");
        return None;
    }
    Some(())
}

fn is_char_device(p: &Path) -> bool {
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_char_device())
}

fn temp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| n.contains(".fullcar-tmp-")).collect()
}

#[test]
fn a_private_null_device_is_written_through_and_stays_a_device() {
    let d = tmpdir("null");
    let null = d.join("null");
    let Some(()) = private_device(&null, "1", "3") else { return };
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    // Both outputs on the one device: a character device may take several.
    let o = run_in(&d, &["run", "s.toml", "-o", "null", "--summary-json", "null", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(is_char_device(&null), "the device was replaced by a regular file");
    assert!(temp_files(&d).is_empty(), "{:?}", temp_files(&d));
}

#[test]
fn a_private_full_device_is_a_clear_error_and_stays_a_device() {
    let d = tmpdir("full");
    let full = d.join("full");
    let Some(()) = private_device(&full, "1", "7") else { return };
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    for flag in ["-o", "--summary-json"] {
        let o = run_in(&d, &["run", "s.toml", flag, "full", "-q"]);
        assert_refused(&o, "full: No space left on device");
        assert!(is_char_device(&full), "{flag}: the device was replaced by a regular file");
    }
    assert!(temp_files(&d).is_empty(), "{:?}", temp_files(&d));
}

#[test]
fn a_symlink_is_followed_and_stays_a_link() {
    let d = tmpdir("symlink");
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    std::fs::create_dir_all(d.join("real")).unwrap();
    std::fs::write(d.join("real/s.json"), "old").unwrap();
    std::fs::set_permissions(d.join("real/s.json"), std::fs::Permissions::from_mode(0o640)).unwrap();
    std::os::unix::fs::symlink("real/s.json", d.join("link.json")).unwrap();
    // A dangling link: writing through it creates its target.
    std::os::unix::fs::symlink("real/new.mcap", d.join("dangling.mcap")).unwrap();
    let o = run_in(&d, &["run", "s.toml", "--summary-json", "link.json", "-o", "dangling.mcap", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for link in ["link.json", "dangling.mcap"] {
        assert!(std::fs::symlink_metadata(d.join(link)).unwrap().file_type().is_symlink(), "{link} is no longer a symlink");
    }
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("real/s.json")).unwrap()).unwrap();
    assert_eq!(v["scenario"], "short");
    // The replaced file keeps its permission bits.
    assert_eq!(std::fs::metadata(d.join("real/s.json")).unwrap().mode() & 0o777, 0o640);
    assert_eq!(&std::fs::read(d.join("real/new.mcap")).unwrap()[1..5], b"MCAP");
    assert!(temp_files(&d).is_empty() && temp_files(&d.join("real")).is_empty());
}

#[test]
fn a_fifo_is_streamed_to_its_reader_and_one_nobody_reads_is_refused() {
    let d = tmpdir("fifo");
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    let fifo = d.join("pipe");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    // Nobody reads: refused at once, before the run.
    let o = run_in(&d, &["run", "s.toml", "--summary-json", "pipe", "-q"]);
    assert_refused(&o, "pipe: cannot write here (it is a FIFO that no process reads)");
    // A reader: `hold` (read-write, so opening never blocks) keeps a writer
    // until fullcar has finished, so that `reader` sees its end of file only then.
    let hold = OpenOptions::new().read(true).write(true).open(&fifo).unwrap();
    let mut reader = OpenOptions::new().read(true).open(&fifo).unwrap();
    let got = std::thread::spawn(move || {
        let mut v = Vec::new();
        reader.read_to_end(&mut v).map(|_| v)
    });
    let o = run_in(&d, &["run", "s.toml", "--summary-json", "pipe", "-q"]);
    drop(hold);
    let bytes = got.join().unwrap().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    assert_eq!(v["scenario"], "short");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");
    assert!(temp_files(&d).is_empty());
}

#[test]
fn dash_is_standard_output_and_the_summary_goes_to_stderr() {
    let d = tmpdir("dash");
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    let o = run_in(&d, &["run", "s.toml", "--summary-json", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["scenario"], "short");
    assert!(stderr(&o).contains("scenario 'short' with controller 'passive'"), "{}", stderr(&o));
    let o = run_in(&d, &["run", "s.toml", "-o", "-", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(&o.stdout[1..5], b"MCAP");
    assert!(mcap::Summary::read(&o.stdout).unwrap().is_some(), "incomplete MCAP on stdout");
    assert!(!d.join("-").exists());
    // Both on standard output would mix them.
    let o = run_in(&d, &["run", "s.toml", "-o", "-", "--summary-json", "-", "-q"]);
    assert_refused(&o, "-: cannot write here (-o writes the same file");
}

#[test]
fn a_file_this_user_may_not_write_in_place_is_refused_not_replaced() {
    let d = tmpdir("readonly");
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    std::fs::write(d.join("ro.mcap"), "keep me").unwrap();
    std::fs::set_permissions(d.join("ro.mcap"), std::fs::Permissions::from_mode(0o444)).unwrap();
    // (As root, as CI runs, the permission bits alone would not stop a write.)
    let o = run_in(&d, &["run", "s.toml", "-o", "ro.mcap", "-q"]);
    assert_refused(&o, "ro.mcap: cannot write here (this user may not write it in place: mode 444");
    assert_eq!(std::fs::read_to_string(d.join("ro.mcap")).unwrap(), "keep me");
    // Another user's file, not writable by us (only root can make one).
    std::fs::write(d.join("theirs.json"), "theirs").unwrap();
    let chowned = Command::new("chown").args(["65534", d.join("theirs.json").to_str().unwrap()]).output().unwrap();
    if chowned.status.success() {
        std::fs::set_permissions(d.join("theirs.json"), std::fs::Permissions::from_mode(0o644)).unwrap();
        let o = run_in(&d, &["run", "s.toml", "--summary-json", "theirs.json", "-q"]);
        assert_refused(&o, "theirs.json: cannot write here (this user may not write it in place: mode 644, owner uid 65534");
        assert_eq!(std::fs::read_to_string(d.join("theirs.json")).unwrap(), "theirs");
    } else {
        eprintln!("skipped the other-user case: chown is not permitted (not root)");
    }
    // A directory.
    std::fs::create_dir_all(d.join("a-dir")).unwrap();
    let o = run_in(&d, &["run", "s.toml", "--summary-json", "a-dir", "-q"]);
    assert_refused(&o, "a-dir: cannot write here (it is a directory)");
}

#[test]
fn an_output_that_is_the_input_or_another_output_is_refused() {
    let d = tmpdir("same");
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    std::fs::hard_link(d.join("s.toml"), d.join("hard.toml")).unwrap();
    std::os::unix::fs::symlink("s.toml", d.join("soft.toml")).unwrap();
    for out in ["s.toml", "./s.toml", "hard.toml", "soft.toml"] {
        for flag in ["-o", "--summary-json"] {
            let o = run_in(&d, &["run", "s.toml", flag, out, "-q"]);
            assert_refused(&o, &format!("{out}: cannot write here (it is the scenario file s.toml, which would be overwritten)"));
        }
    }
    assert_eq!(std::fs::read_to_string(d.join("s.toml")).unwrap(), SHORT);
    // Two outputs on one file, existing or new, by any path.
    std::fs::write(d.join("x"), "old").unwrap();
    for (a, b) in [("x", "x"), ("x", "./x"), ("new.out", "./new.out")] {
        let o = run_in(&d, &["run", "s.toml", "-o", a, "--summary-json", b, "-q"]);
        assert_refused(&o, &format!("{b}: cannot write here (-o writes the same file; give each output its own)"));
    }
    assert_eq!(std::fs::read_to_string(d.join("x")).unwrap(), "old");
    assert!(!d.join("new.out").exists());
}

/// A run whose MCAP (every step logged, tens of MB) takes a while to write.
const LONG: &str = "name = \"long\"\n[road]\nkind = \"iso8608\"\nclass = \"C\"\nspeed_mps = 20.0\nseed = 3\n\
[controller]\nkind = \"passive\"\n[sim]\nduration_s = 6.0\ndt_s = 0.001\nlog_rate_hz = 1000.0\n";

#[test]
fn ctrl_c_during_the_write_removes_the_temporary_file() {
    let d = tmpdir("sigint");
    std::fs::write(d.join("long.toml"), LONG).unwrap();
    let mut caught = 0;
    for attempt in 0..5 {
        let name = format!("x{attempt}.mcap");
        let mut child = bin().args(["run", "long.toml", "-o", &name, "-q"]).current_dir(&d).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        // Wait for the temporary file, then interrupt.
        let start = Instant::now();
        let mut seen = false;
        while child.try_wait().unwrap().is_none() && start.elapsed() < Duration::from_secs(120) {
            if !temp_files(&d).is_empty() {
                seen = true;
                Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        let out = child.wait_with_output().unwrap();
        assert!(temp_files(&d).is_empty(), "attempt {attempt}: left {:?} (exit {:?})", temp_files(&d), out.status);
        if seen && out.status.code() == Some(130) {
            assert_eq!(stderr(&out).trim_end(), "error: interrupted");
            // The signal may land between the rename and the exit (more
            // likely on a loaded machine): then the output is the whole
            // file, and the interrupt did not land during the write. What
            // must never exist is a partial one.
            match std::fs::read(d.join(&name)) {
                Ok(bytes) => assert!(bytes.ends_with(b"\x89MCAP0\r\n"), "an interrupted write left a partial {name} ({} bytes)", bytes.len()),
                Err(_) => caught += 1,
            }
            if caught >= 2 {
                break;
            }
        }
    }
    assert!(caught >= 1, "no interrupt landed during the write");
}

#[test]
fn stale_temporary_files_of_dead_processes_are_removed_by_the_next_write() {
    let d = tmpdir("stale");
    std::fs::write(d.join("s.toml"), SHORT).unwrap();
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = [format!(".x.mcap.fullcar-tmp-{dead}-0"), format!(".fullcar-write-probe.fullcar-tmp-{dead}-1"), format!(".other.json.fullcar-tmp-{dead}-2")];
    // A temporary file of a live process (this test) is another write under way: kept.
    let live = format!(".x.mcap.fullcar-tmp-{}-0", std::process::id());
    for n in stale.iter().chain([&live]) {
        std::fs::write(d.join(n), vec![0u8; 4096]).unwrap();
    }
    let o = run_in(&d, &["run", "s.toml", "-o", "x.mcap", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(temp_files(&d), [live]);
    // The same in a sweep's output directory.
    std::fs::create_dir_all(d.join("res")).unwrap();
    for n in &stale {
        std::fs::write(d.join("res").join(n), b"x").unwrap();
    }
    std::fs::write(d.join("sweep.toml"), "base = \"s.toml\"\n[grid]\n\"road.speed_mps\" = [5.0, 10.0]\n").unwrap();
    let o = run_in(&d, &["sweep", "sweep.toml", "-o", "res", "-q", "--mcap"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(temp_files(&d.join("res")).is_empty(), "{:?}", temp_files(&d.join("res")));
}

const SWEEP: &str = "[base]\n[base.road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.1\nwidth_s = 0.1\nspeed_mps = 10.0\n\
[base.sim]\nduration_s = 0.5\ndt_s = 0.002\nlog_rate_hz = 50.0\n[base.controller]\nkind = \"passive\"\n\
[grid]\n\"vehicle.sprung_mass_kg\" = [900.0, 1000.0, 1100.0, 1200.0, 1300.0, 1400.0, 1500.0, 1600.0]\n\"road.speed_mps\" = [5.0, 10.0, 15.0]\n";

fn ids(csv: &str) -> Vec<String> {
    csv.lines().skip(1).map(|l| l.split(',').next().unwrap().to_string()).collect()
}

#[test]
fn a_second_sweep_into_a_locked_directory_is_refused() {
    let d = tmpdir("lock");
    std::fs::write(d.join("sweep.toml"), SWEEP).unwrap();
    std::fs::create_dir_all(d.join("res")).unwrap();
    // This test holds the lock, as a running sweep would.
    let lock = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(d.join("res/.fullcar.lock")).unwrap();
    lock.try_lock().unwrap();
    let o = run_in(&d, &["sweep", "sweep.toml", "-o", "res", "-q"]);
    assert_refused(&o, "res: another fullcar process is writing to this directory");
    assert!(!d.join("res/summary.csv").exists());
    drop(lock);
    // Two sweeps started together (runs long enough to overlap): one runs,
    // the other is refused; every run once.
    std::fs::write(d.join("slow.toml"), SWEEP.replace("duration_s = 0.5\ndt_s = 0.002", "duration_s = 4.0\ndt_s = 0.001")).unwrap();
    let start = || bin().args(["sweep", "slow.toml", "-o", "res", "-q", "--jobs", "1"]).current_dir(&d).stderr(Stdio::piped()).spawn().unwrap();
    let (a, b) = (start(), start());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let mut codes = [a.status.code(), b.status.code()];
    codes.sort();
    assert_eq!(codes, [Some(0), Some(2)], "{} / {}", stderr(&a), stderr(&b));
    let csv = std::fs::read_to_string(d.join("res/summary.csv")).unwrap();
    assert_eq!(csv.lines().filter(|l| l.starts_with("id,")).count(), 1, "{csv}");
    let mut got = ids(&csv);
    got.sort();
    got.dedup();
    assert_eq!(got.len(), 24);
    assert_eq!(csv.lines().count(), 25);
}

#[test]
fn a_corrupt_summary_csv_is_refused_on_resume_with_its_line() {
    let d = tmpdir("corrupt");
    std::fs::write(d.join("sweep.toml"), SWEEP).unwrap();
    let o = run_in(&d, &["sweep", "sweep.toml", "-o", "res", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = d.join("res/summary.csv");
    let good = std::fs::read(&p).unwrap();
    let text = String::from_utf8(good.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut invalid = good[..good.len() / 2].to_vec();
    invalid.extend_from_slice(b"\xff\xfe");
    invalid.extend_from_slice(&good[good.len() / 2..]);
    let invalid_line = 1 + good[..good.len() / 2].iter().filter(|&&b| b == b'\n').count();
    let cases: Vec<(Vec<u8>, String)> = vec![
        (format!("{}{}garbage\n", lines[..4].join("\n"), "\n").into_bytes(), "line 5: has 1 fields".into()),
        (format!("{}\n{}\n", text.trim_end(), lines[0]).into_bytes(), "line 26: repeats the header".into()),
        (format!("{}{}\n", text, lines[3]).into_bytes(), format!("line 26: records run {} again (first on line 4)", ids(&text)[2])),
        (invalid, format!("line {invalid_line}: is not valid UTF-8 text")),
    ];
    for (bytes, want) in cases {
        std::fs::write(&p, &bytes).unwrap();
        let o = run_in(&d, &["sweep", "sweep.toml", "-o", "res", "-q"]);
        assert_refused(&o, &format!("res/summary.csv {want}"));
        assert_eq!(std::fs::read(&p).unwrap(), bytes, "a refused file was changed");
    }
}

#[test]
fn inputs_that_are_not_regular_files_or_too_large_are_refused_at_once() {
    let d = tmpdir("inputs");
    for f in ["s.fifo.toml", "road.csv", "sweep.toml", "car.toml"] {
        assert!(Command::new("mkfifo").arg(d.join(f)).status().unwrap().success());
    }
    std::fs::write(d.join("csv-road.toml"), "[road]\nkind = \"csv\"\npath = \"road.csv\"\nspeed_mps = 10.0\n").unwrap();
    std::fs::write(d.join("base-fifo.toml"), "base = \"s.fifo.toml\"\n[grid]\n\"road.speed_mps\" = [5.0]\n").unwrap();
    let dev_null = d.join("null");
    let have_dev = private_device(&dev_null, "1", "3").is_some();
    let mut cases = vec![
        (vec!["run", "s.fifo.toml"], "s.fifo.toml: is a FIFO, not a regular file"),
        (vec!["run", "csv-road.toml"], "road.csv: is a FIFO, not a regular file"),
        (vec!["sweep", "sweep.toml", "-o", "res"], "sweep.toml: is a FIFO, not a regular file"),
        (vec!["sweep", "base-fifo.toml", "-o", "res"], "s.fifo.toml: is a FIFO, not a regular file"),
        (vec!["model", "--vehicle", "car.toml"], "car.toml: is a FIFO, not a regular file"),
    ];
    if have_dev {
        cases.push((vec!["run", "null"], "null: is a character device, not a regular file"));
    }
    // Over the 4 MiB TOML limit (sparse: nothing is stored, nothing must be read).
    let big = OpenOptions::new().write(true).create(true).truncate(true).open(d.join("big.toml")).unwrap();
    big.set_len(4 * 1024 * 1024 + 1).unwrap();
    cases.push((vec!["run", "big.toml"], "big.toml: is 4194305 bytes, more than the 4 MiB an input of this kind may have"));
    for (args, want) in cases {
        let start = Instant::now();
        let o = run_in(&d, &args);
        assert_refused(&o, want);
        assert!(start.elapsed() < Duration::from_secs(30), "{args:?} took {:?}", start.elapsed());
    }
}
