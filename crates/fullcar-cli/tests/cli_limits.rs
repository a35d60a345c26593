//! Bounded inputs: a size-like or time-like value beyond its documented
//! limit (`fullcar_core::limits`) is refused when it is read, with exit 2
//! and one short `error:` line; a sweep records such a run as failed and
//! goes on.

use fullcar_core::sweep::parse_csv_line;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fullcar"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fullcar-cli-limits-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const BUMP: &str = "[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 0.1\nspeed_mps = 10.0\n";

/// `fullcar run` of a scenario of `toml`, in its own directory.
fn run_toml(name: &str, toml: &str) -> (Output, Duration) {
    let d = tmpdir(name);
    std::fs::write(d.join("s.toml"), toml).unwrap();
    let start = Instant::now();
    let out = bin().args(["run", "s.toml", "-q"]).current_dir(&d).output().unwrap();
    (out, start.elapsed())
}

/// Asserts a bad-input exit with one short error line holding every `parts`.
fn refused(out: &Output, parts: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: ") && err.len() < 600, "{err}");
    for p in parts {
        assert!(err.contains(p), "{p:?} not in {err}");
    }
}

#[test]
fn a_huge_mpc_horizon_is_refused_when_read() {
    // Used to grow to 8 GB and abort (SIGABRT).
    let (out, took) = run_toml("horizon", &format!("{BUMP}[controller]\nkind = \"mpc\"\nhorizon = 2147483648\n"));
    refused(&out, &["controller.horizon must be between 1 and 500, got 2147483648"]);
    assert!(took < Duration::from_secs(10), "{took:?}");
    let (out, _) = run_toml("iterations", &format!("{BUMP}[controller]\nkind = \"mpc\"\nmax_iterations = 4000000000\n"));
    refused(&out, &["controller.max_iterations must be between 1 and 10000"]);
}

#[test]
fn a_run_beyond_the_memory_budget_is_refused_before_it_starts() {
    // 5e7 steps (inside the step limit) used to run 83 s at 22.6 GB and
    // then fail with an FFT-size message.
    let (out, took) = run_toml("budget", &format!("{BUMP}[controller]\nkind = \"passive\"\n[sim]\nduration_s = 50000.0\n"));
    refused(&out, &["sim.duration_s", "GiB", "at most 4 GiB", "got 50000"]);
    assert!(took < Duration::from_secs(10), "{took:?}");
    // Few series fit the memory budget, but the weighting FFT of the
    // recorded acceleration would exceed its size: the same check says so.
    let (out, _) = run_toml(
        "fft",
        &format!("model = \"quarter\"\n{BUMP}[controller]\nkind = \"passive\"\n[sim]\nduration_s = 34000.0\ndt_s = 0.001\noutputs = [\"heave_accel\"]\n"),
    );
    refused(&out, &["sim.duration_s", "FFT points", "33554432"]);
}

#[test]
fn degenerate_widths_and_speeds_are_refused() {
    // 5e-324 made the road NaN and the semi-active clip panic (exit 101).
    let toml = "[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 5e-324\nspeed_mps = 10.0\n\
                [controller]\nkind = \"skyhook\"\nsemi_active = true\nc_max_ns_per_m = 5000.0\n";
    let (out, _) = run_toml("width", toml);
    refused(&out, &["road.width_s must be >= 1e-6 s, got 5e-324"]);
    let (out, _) = run_toml("speed", "[road]\nkind = \"step\"\nheight_m = 0.01\nspeed_mps = 1e-300\n");
    refused(&out, &["road.speed_mps must be >= 0.01 m/s, got 1e-300"]);
    let (out, _) = run_toml("freq", "[road]\nkind = \"sine\"\namplitude_m = 0.01\nfrequency_hz = 1e300\nspeed_mps = 10.0\n");
    refused(&out, &["road.frequency_hz", "got 1e300"]);
}

#[test]
fn unknown_weight_keys_are_errors() {
    // `N` for `n` used to drop the cross term silently.
    let (out, _) = run_toml("weights-n", &format!("{BUMP}[controller]\nkind = \"lqr\"\nweights = {{ q = [[1.0]], r = [[1.0]], N = [[0.0]] }}\n"));
    refused(&out, &["unknown key 'N'"]);
    let (out, _) = run_toml("weights-ride", &format!("{BUMP}[controller]\nkind = \"lqr\"\nweights = {{ ride = {{ accel = 2.0 }}, colour = 1 }}\n"));
    refused(&out, &["unknown key 'colour'"]);
    let (out, _) = run_toml("weights-ride-inner", &format!("{BUMP}[controller]\nkind = \"lqr\"\nweights = {{ ride = {{ acel = 2.0 }} }}\n"));
    refused(&out, &["acel"]);
}

#[test]
fn echoed_values_are_short() {
    // A huge string value and a huge number: the line stays readable.
    let long = "x".repeat(200_000);
    let (out, _) = run_toml("long-name", &format!("{BUMP}[controller]\nkind = \"{long}\"\n"));
    refused(&out, &["unknown controller kind", "(200000 characters)"]);
    let (out, _) = run_toml("big-number", &format!("{BUMP}[vehicle]\nsprung_mass_kg = -1e300\n"));
    refused(&out, &["got -1e300"]);
}

#[test]
fn sweep_jobs_are_capped() {
    // 100000 used to start about 3000 threads and finish no run.
    let d = tmpdir("jobs");
    std::fs::write(d.join("s.toml"), format!("{BUMP}[sim]\nduration_s = 0.2\n")).unwrap();
    std::fs::write(d.join("sweep.toml"), "base = \"s.toml\"\n[grid]\nroad.speed_mps = [8.0]\n").unwrap();
    let out = bin().args(["sweep", "sweep.toml", "-o", "out", "--jobs", "100000", "-q"]).current_dir(&d).output().unwrap();
    refused(&out, &["--jobs must be between 1 and 256, got 100000"]);
    assert!(!d.join("out").exists());
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path).unwrap().lines().map(parse_csv_line).collect()
}

#[test]
fn a_sweep_records_a_refused_run_as_failed_and_goes_on() {
    let d = tmpdir("sweep-refused");
    std::fs::write(d.join("s.toml"), format!("{BUMP}[controller]\nkind = \"mpc\"\n[sim]\nduration_s = 0.2\n")).unwrap();
    std::fs::write(d.join("sweep.toml"), "base = \"s.toml\"\n[grid]\ncontroller.horizon = [5, 2147483648]\n").unwrap();
    let out = bin().args(["sweep", "sweep.toml", "-o", "out", "--jobs", "2", "-q"]).current_dir(&d).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let rows = csv_rows(&d.join("out/summary.csv"));
    assert_eq!(rows.len(), 3, "{rows:?}");
    let status = rows[0].iter().position(|c| c == "status").unwrap();
    let error = rows[0].iter().position(|c| c == "error").unwrap();
    let mut by_status: Vec<(&str, &str)> = rows[1..].iter().map(|r| (r[status].as_str(), r[error].as_str())).collect();
    by_status.sort();
    assert_eq!(by_status[1].0, "ok", "{rows:?}");
    assert_eq!(by_status[0].0, "error");
    assert!(by_status[0].1.contains("controller.horizon must be between 1 and 500"), "{rows:?}");
}
