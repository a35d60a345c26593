//! Faults: `fullcar run -o` killed at many moments never leaves a corrupt
//! MCAP under its final name; unwritable outputs fail before the
//! simulation; a full disk gives a clear error and loses no finished sweep
//! result; divergent, infeasible and failed-design runs of a sweep are
//! recorded per run.

use fullcar_core::sweep::parse_csv_line;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fullcar"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fullcar-cli-faults-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A run whose MCAP (every step logged) takes a while to build and write.
const LONG: &str = "name = \"long\"\n[road]\nkind = \"iso8608\"\nclass = \"C\"\nspeed_mps = 20.0\nseed = 3\n\
[controller]\nkind = \"passive\"\n[sim]\nduration_s = 6.0\ndt_s = 0.001\nlog_rate_hz = 1000.0\n";

/// A complete MCAP: the mcap crate reads every message and the summary.
fn mcap_is_complete(bytes: &[u8]) -> Result<usize, String> {
    let mut n = 0;
    for m in mcap::MessageStream::new(bytes).map_err(|e| e.to_string())? {
        m.map_err(|e| e.to_string())?;
        n += 1;
    }
    mcap::Summary::read(bytes).map_err(|e| e.to_string())?.ok_or("no summary")?;
    Ok(n)
}

fn entries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect()
}

#[test]
fn run_killed_at_many_moments_never_leaves_a_corrupt_mcap() {
    let d = tmpdir("kill-run");
    std::fs::write(d.join("long.toml"), LONG).unwrap();
    // The uninterrupted run: its wall time spreads the kill points.
    let start = Instant::now();
    let out = bin().args(["run", "long.toml", "-o", "ref.mcap", "-q"]).current_dir(&d).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let full = start.elapsed();
    let messages = mcap_is_complete(&std::fs::read(d.join("ref.mcap")).unwrap()).unwrap();
    assert!(messages > 6000 * 7);
    let mut outcomes = (0, 0);
    // 12 kill points from 2 % to 130 % of the run time (the last ones hit
    // the write or nothing).
    for k in 0..12u32 {
        let at = full.mul_f64(0.02 + 0.117 * f64::from(k));
        let name = format!("x{k}.mcap");
        let mut child = bin()
            .args(["run", "long.toml", "-o", &name, "-q"])
            .current_dir(&d)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(at);
        let _ = child.kill(); // SIGKILL (an error if it already exited)
        let status = child.wait().unwrap();
        let p = d.join(&name);
        if p.exists() {
            let n = mcap_is_complete(&std::fs::read(&p).unwrap()).unwrap_or_else(|e| panic!("kill at {at:?}: corrupt {name}: {e}"));
            assert_eq!(n, messages, "kill at {at:?}: {name} is incomplete");
            outcomes.1 += 1;
        } else {
            assert!(!status.success(), "kill at {at:?}: exited 0 without writing {name}");
            outcomes.0 += 1;
        }
    }
    // The early kills must have found no file (the file appears only at the end).
    assert!(outcomes.0 >= 1, "no kill landed before the write: {outcomes:?}");
    // Anything left besides complete files is a hidden temporary file.
    for f in entries(&d) {
        assert!(f.ends_with(".mcap") || f.ends_with(".toml") || (f.starts_with('.') && f.contains(".fullcar-tmp-")), "unexpected file {f}");
    }
}

/// A scenario that fails only when simulated: a PID with absurd gains
/// drives the sampled loop unstable until the state overflows.
const DIVERGES: &str = "[road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.1\nwidth_s = 0.1\nspeed_mps = 10.0\n\
[controller]\nkind = \"pid\"\nkp = 1e9\nkd = 1e8\n[sim]\nduration_s = 20.0\nlog_rate_hz = 10.0\n";

#[test]
fn run_with_an_unwritable_output_fails_before_simulating() {
    let d = tmpdir("unwritable-run");
    std::fs::write(d.join("diverges.toml"), DIVERGES).unwrap();
    std::fs::write(d.join("a-file"), "not a directory").unwrap();
    std::fs::create_dir_all(d.join("a-dir")).unwrap();
    // The scenario itself fails when simulated (exit 1, "diverged").
    let out = bin().args(["run", "diverges.toml", "-q"]).current_dir(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("diverged"));
    for (args, path) in [
        (vec!["-o", "a-file/x.mcap"], "a-file/x.mcap"),
        (vec!["-o", "missing-dir/x.mcap"], "missing-dir/x.mcap"),
        (vec!["-o", "a-dir"], "a-dir"),
        (vec!["--summary-json", "a-file/s.json"], "a-file/s.json"),
        (vec!["-o", "ok.mcap", "--summary-json", "missing-dir/s.json"], "missing-dir/s.json"),
    ] {
        let out = bin().args(["run", "diverges.toml", "-q"]).args(&args).current_dir(&d).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with(&format!("error: {path}: cannot write here")), "{args:?}: {err}");
        assert!(!err.contains("diverged"), "{args:?}: simulated before checking: {err}");
        assert_eq!(err.trim_end().lines().count(), 1);
    }
    assert!(!d.join("ok.mcap").exists());
}

/// Runs `script` in a private mount namespace (`unshare -rm`) where it may
/// mount a tmpfs; None when this machine does not allow that.
fn in_private_mounts(dir: &Path, script: &str) -> Option<std::process::Output> {
    let probe = Command::new("unshare").args(["-rm", "sh", "-c", "mount -t tmpfs -o size=16k tmpfs \"$0\"", dir.to_str().unwrap()]).output();
    if !probe.is_ok_and(|o| o.status.success()) {
        eprintln!("skipped: cannot mount a tmpfs in a private mount namespace (unshare -rm) on this machine");
        return None;
    }
    Some(Command::new("unshare").args(["-rm", "sh", "-c", script]).current_dir(dir).env("FULLCAR", env!("CARGO_BIN_EXE_fullcar")).output().unwrap())
}

#[test]
fn a_full_disk_is_a_clear_error_and_loses_nothing() {
    let d = tmpdir("full");
    std::fs::create_dir_all(d.join("mnt")).unwrap();
    std::fs::create_dir_all(d.join("saved")).unwrap();
    std::fs::write(d.join("long.toml"), LONG).unwrap();
    let sweep = "[base]\n[base.road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.1\nwidth_s = 0.1\nspeed_mps = 10.0\n\
[base.sim]\nduration_s = 0.5\ndt_s = 0.002\nlog_rate_hz = 500.0\n[base.controller]\nkind = \"passive\"\n\
[grid]\n\"vehicle.sprung_mass_kg\" = [900.0, 1000.0, 1100.0, 1200.0, 1300.0, 1400.0, 1500.0, 1600.0]\n\"road.speed_mps\" = [5.0, 10.0, 15.0]\n";
    std::fs::write(d.join("sweep.toml"), sweep).unwrap();
    // In the namespace: a 600 KiB tmpfs on mnt (three run MCAPs of ~170 KiB fit); `run -o` into it; a sweep
    // with --mcap until the disk is full; a copy of what is on the disk; then
    // the tmpfs is grown (space freed) and the same sweep resumed.
    let script = r#"set -u
mount -t tmpfs -o size=600k tmpfs mnt || exit 99
"$FULLCAR" run long.toml -o mnt/x.mcap -q 2> saved/run.err; echo $? > saved/run.code
ls -a mnt > saved/run.ls
"$FULLCAR" sweep sweep.toml -o mnt/res --mcap --jobs 1 -q 2> saved/sweep1.err; echo $? > saved/sweep1.code
cp -a mnt/res saved/after-full
mount -o remount,size=64m mnt
"$FULLCAR" sweep sweep.toml -o mnt/res --mcap --jobs 1 -q 2> saved/sweep2.err; echo $? > saved/sweep2.code
cp -a mnt/res saved/after-resume
"#;
    let Some(out) = in_private_mounts(&d.join("mnt"), &format!("cd {} && {script}", d.display())) else { return };
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let read = |f: &str| std::fs::read_to_string(d.join("saved").join(f)).unwrap();
    // run -o: a clear one-line error naming the file; nothing under its name.
    assert_eq!(read("run.code").trim(), "2", "{}", read("run.err"));
    let err = read("run.err");
    assert!(err.starts_with("error: mnt/x.mcap: ") && err.contains("No space left on device"), "{err}");
    assert!(read("run.ls").lines().all(|f| f == "." || f == ".."), "left behind: {}", read("run.ls"));
    // The sweep stops at the full disk (exit 1) and says what it kept.
    assert_eq!(read("sweep1.code").trim(), "1", "{}", read("sweep1.err"));
    let err = read("sweep1.err");
    assert!(err.contains("No space left on device") && err.contains("rerun the same command"), "{err}");
    let csv1 = read("after-full/summary.csv");
    assert!(csv1.is_empty() || csv1.ends_with('\n'), "partial row: {csv1:?}");
    let ids1: Vec<String> = csv1.lines().skip(1).map(|l| l.split(',').next().unwrap().to_string()).collect();
    assert!(!ids1.is_empty() && ids1.len() < 24, "{} rows before the disk filled up", ids1.len());
    for l in csv1.lines().skip(1) {
        assert!(l.contains(",ok,"), "a run was recorded as failed for lack of space: {l}");
    }
    for id in &ids1 {
        let m = std::fs::read(d.join(format!("saved/after-full/run-{id}.mcap"))).unwrap();
        mcap_is_complete(&m).unwrap();
    }
    // Resumed with space: every run exactly once, the first rows unchanged.
    assert_eq!(read("sweep2.code").trim(), "0", "{}", read("sweep2.err"));
    let csv2 = read("after-resume/summary.csv");
    assert!(csv2.starts_with(&csv1));
    let mut ids2: Vec<String> = csv2.lines().skip(1).map(|l| l.split(',').next().unwrap().to_string()).collect();
    assert_eq!(ids2.len(), 24);
    ids2.sort();
    ids2.dedup();
    assert_eq!(ids2.len(), 24, "duplicated rows");
    for id in &ids2 {
        mcap_is_complete(&std::fs::read(d.join(format!("saved/after-resume/run-{id}.mcap"))).unwrap()).unwrap();
    }
    assert!(entries(&d.join("saved/after-resume")).iter().all(|f| !f.contains(".tmp")));
}

#[test]
fn divergent_infeasible_and_failed_design_runs_are_recorded_per_run() {
    let d = tmpdir("failing-runs");
    // One swept path, whole [controller] tables, in this order: passive (ok);
    // Bryson weights on a reduced design model (the LQR design fails); an
    // MPC allowed one interior-point iteration per QP (its steps with an
    // active bound fail and fall back to the LQR law, counted; the others are
    // solved exactly without clarabel); a PID with absurd gains (the
    // simulation diverges).
    let sweep = "[base]\n[base.road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.1\nwidth_s = 0.1\nspeed_mps = 10.0\n\
[base.sim]\nduration_s = 1.0\ndt_s = 0.002\nlog_rate_hz = 10.0\n\
[grid]\n\"controller\" = [{ kind = \"passive\" }, { kind = \"lqr\", design_model = \"reduced\", weights = \"bryson\" }, \
{ kind = \"mpc\", max_iterations = 1, horizon = 5, sample_time_s = 0.002 }, { kind = \"pid\", kp = 1e9, kd = 1e8 }]\n";
    std::fs::write(d.join("sweep.toml"), sweep).unwrap();
    let out = bin().args(["sweep", "sweep.toml", "-o", "res", "-q", "--jobs", "2"]).current_dir(&d).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("2 of 4 runs failed"), "{err}");
    let csv = std::fs::read_to_string(d.join("res/summary.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<String> = parse_csv_line(lines.next().unwrap());
    let col = |name: &str| header.iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name}: {header:?}"));
    let mut rows: Vec<Vec<String>> = lines.map(parse_csv_line).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    rows.sort_by(|a, b| a[0].cmp(&b[0]));
    let (status, error) = (col("status"), col("error"));
    let (failed, solved, inaccurate) = (col("controller.mpc_failed"), col("controller.mpc_solved"), col("controller.mpc_inaccurate"));
    assert_eq!(rows[0][status], "ok", "{:?}", rows[0]);
    assert_eq!(rows[0][failed], "", "passive has no MPC counts");
    assert_eq!(rows[1][status], "error");
    assert!(rows[1][error].contains("Bryson"), "{:?}", rows[1]);
    assert_eq!(rows[2][status], "ok", "{:?}", rows[2]);
    let count = |c: usize| rows[2][c].parse::<f64>().unwrap_or_else(|_| panic!("{:?}", rows[2]));
    assert!(count(failed) + count(inaccurate) > 0.0, "{:?}", rows[2]);
    assert_eq!(count(failed) + count(solved) + count(inaccurate), 501.0, "one QP per 2 ms sample, t = 0 to 1 s");
    assert_eq!(rows[3][status], "error");
    assert!(rows[3][error].contains("simulation diverged"), "{:?}", rows[3]);
}
