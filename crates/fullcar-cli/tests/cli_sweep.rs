//! `fullcar sweep`: a killed sweep resumes and loses nothing; failed runs;
//! unwritable output; bad sweep files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fullcar"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fullcar-cli-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 10 masses x 10 speeds x 2 controllers = 200 short runs.
const SWEEP: &str = "[base]\n[base.road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.1\nwidth_s = 0.1\nspeed_mps = 10.0\n\
[base.sim]\nduration_s = 0.5\ndt_s = 0.005\nlog_rate_hz = 20.0\n\
[grid]\n\"vehicle.sprung_mass_kg\" = [900.0, 1000.0, 1100.0, 1200.0, 1300.0, 1400.0, 1500.0, 1600.0, 1700.0, 1800.0]\n\
\"road.speed_mps\" = [4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 25.0]\n\"controller.kind\" = [\"passive\", \"lqr\"]\n";

fn rows(csv: &Path) -> usize {
    std::fs::read_to_string(csv).map(|t| t.matches('\n').count().saturating_sub(1)).unwrap_or(0)
}

/// When to kill a sweep.
#[derive(Debug, Clone, Copy)]
enum KillAt {
    /// This long after the start (start-up, directory checks, the first runs).
    After(Duration),
    /// Once summary.csv has this many more rows than when it started.
    MoreRows(usize),
}

/// Starts the sweep and SIGKILLs it at `at`.
fn run_and_kill(dir: &Path, at: KillAt) {
    let csv = dir.join("results/summary.csv");
    let mut child = bin()
        .args(["sweep", "sweep.toml", "-o", "results", "--mcap", "--jobs", "2", "--quiet"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    match at {
        KillAt::After(t) => std::thread::sleep(t),
        KillAt::MoreRows(n) => {
            let at_rows = rows(&csv) + n;
            let start = Instant::now();
            while rows(&csv) < at_rows {
                if child.try_wait().unwrap().is_some() {
                    panic!("sweep finished before {at_rows} rows: make the runs longer");
                }
                assert!(start.elapsed() < Duration::from_secs(120), "no progress");
                std::thread::sleep(Duration::from_millis(5));
            }
        }
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
}

#[test]
fn a_killed_sweep_resumes_and_ends_with_one_row_per_run() {
    let d = tmpdir("kill");
    std::fs::write(d.join("sweep.toml"), SWEEP).unwrap();
    let csv = d.join("results/summary.csv");
    // Kill points: during start-up, before the first row, right after a
    // row, and at several later points; each start resumes the last one.
    for at in [
        KillAt::After(Duration::from_millis(2)),
        KillAt::After(Duration::from_millis(40)),
        KillAt::MoreRows(1),
        KillAt::MoreRows(1),
        KillAt::MoreRows(15),
        KillAt::MoreRows(40),
    ] {
        run_and_kill(&d, at);
        assert!(rows(&csv) < 200, "{at:?}: the sweep finished before the kill");
    }
    let out = bin().args(["sweep", "sweep.toml", "-o", "results", "--mcap", "--jobs", "2", "--quiet"]).current_dir(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(d.join("results/summary.csv")).unwrap();
    assert!(text.ends_with('\n'));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[..6], ["id", "controller.kind", "road.speed_mps", "vehicle.sprung_mass_kg", "status", "error"]);
    assert!(header.contains(&"heave_accel.wk_rms") && header.contains(&"overall.susp_travel_peak"));
    let mut ids: BTreeMap<String, usize> = BTreeMap::new();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), header.len(), "row {l}");
        assert_eq!(f[4], "ok", "row {l}");
        *ids.entry(f[0].to_string()).or_default() += 1;
    }
    assert_eq!(ids.len(), 200);
    assert!(ids.values().all(|&n| n == 1), "duplicated rows: {:?}", ids.iter().filter(|(_, n)| **n > 1).collect::<Vec<_>>());
    let files: Vec<String> = std::fs::read_dir(d.join("results")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(files.iter().all(|f| !f.contains(".tmp")), "temporary files left: {files:?}");
    for id in ids.keys() {
        assert!(files.contains(&format!("run-{id}.mcap")), "run-{id}.mcap missing");
        // Complete: every message and the summary section read back.
        let bytes = std::fs::read(d.join(format!("results/run-{id}.mcap"))).unwrap();
        assert!(mcap::MessageStream::new(&bytes).unwrap().all(|m| m.is_ok()), "run-{id}.mcap is corrupt");
        assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "run-{id}.mcap has no summary");
    }
    // A rerun of the finished sweep does nothing and succeeds.
    let out = bin().args(["sweep", "sweep.toml", "-o", "results"]).current_dir(&d).output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("0 done now, 200 already recorded"));
}

#[test]
fn a_failing_run_is_recorded_and_the_exit_code_is_1() {
    let d = tmpdir("fail");
    let text = SWEEP.replace("[4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 25.0]", "[-1.0, 10.0]").replace(
        "[900.0, 1000.0, 1100.0, 1200.0, 1300.0, 1400.0, 1500.0, 1600.0, 1700.0, 1800.0]",
        "[1200.0]",
    );
    std::fs::write(d.join("sweep.toml"), text).unwrap();
    let out = bin().args(["sweep", "sweep.toml", "-o", "results", "-q"]).current_dir(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(d.join("results/summary.csv")).unwrap();
    let errors: Vec<&str> = csv.lines().skip(1).filter(|l| l.contains(",error,")).collect();
    assert_eq!(errors.len(), 2, "{csv}");
    assert!(errors.iter().all(|l| l.contains("road.speed_mps must be > 0, got -1")), "{csv}");
    assert_eq!(csv.lines().filter(|l| l.contains(",ok,")).count(), 2);
    // The LQR run's actuator rise time has a column although the passive run has none.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|c| *c == "actuator_force_fl.rise_time_s").expect("optional metric column");
    let lqr = csv.lines().find(|l| l.contains(",lqr,10.0,")).unwrap();
    assert!(lqr.split(',').nth(col).unwrap().parse::<f64>().is_ok(), "{lqr}");
}

#[test]
fn an_unwritable_output_directory_is_exit_2_before_any_run() {
    let d = tmpdir("unwritable");
    std::fs::write(d.join("sweep.toml"), SWEEP).unwrap();
    std::fs::write(d.join("a-file"), "not a directory").unwrap();
    let start = Instant::now();
    let out = bin().args(["sweep", "sweep.toml", "-o", "a-file/results"]).current_dir(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("a-file/results") && err.contains("not writable"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(start.elapsed() < Duration::from_secs(5), "ran simulations first?");
}

#[test]
fn bad_sweep_input_is_one_line_and_exit_2() {
    let d = tmpdir("bad");
    let cases = [
        ("unknown-path.toml", "base = \"single-bump-up\"\n[grid]\n\"vehicle.no_such_kg\" = [1.0]\n", "vehicle.no_such_kg"),
        ("bad-toml.toml", "base = \n", "bad-toml.toml"),
        ("no-grid.toml", "base = \"single-bump-up\"\n", "grid"),
        ("wrong-type.toml", "base = \"single-bump-up\"\n[grid]\n\"controller.kind\" = [1.0]\n", "controller.kind"),
    ];
    for (name, text, needle) in cases {
        std::fs::write(d.join(name), text).unwrap();
        let out = bin().args(["sweep", name, "-o", "results"]).current_dir(&d).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: ") && err.contains(needle), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
    }
    let out = bin().args(["sweep", "missing.toml", "-o", "results"]).current_dir(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin().args(["sweep", "no-grid.toml", "-o", "results", "--jobs", "0"]).current_dir(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // Another sweep's summary.csv in the output directory.
    std::fs::write(d.join("a.toml"), "base = \"single-bump-up\"\n[grid]\n\"road.speed_mps\" = [-1.0]\n").unwrap();
    std::fs::write(d.join("b.toml"), "base = \"single-bump-up\"\n[grid]\n\"vehicle.sprung_mass_kg\" = [-1.0]\n").unwrap();
    assert_eq!(bin().args(["sweep", "a.toml", "-o", "r2", "-q"]).current_dir(&d).output().unwrap().status.code(), Some(1));
    let out = bin().args(["sweep", "b.toml", "-o", "r2", "-q"]).current_dir(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("another sweep"));
}
