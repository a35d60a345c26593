//! `fullcar run | compare | scenarios | design | reduce`: outputs and exit codes.

use std::process::Command;

fn fullcar(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fullcar")).args(args).output().expect("run fullcar")
}

fn tmpdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fullcar-cli-run-{}-{:?}", std::process::id(), std::thread::current().id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn run_writes_the_summary_json() {
    let p = tmpdir().join("summary.json");
    let out = fullcar(&["run", "single-bump-up", "--summary-json", p.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stdout.is_empty());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    assert_eq!(v["scenario"], "single-bump-up");
    assert_eq!(v["controller"], "lqr");
    let heave = &v["metrics"]["heave"];
    for m in ["peak_abs", "rms", "settling_time_s", "rise_time_s"] {
        assert!(heave[m].as_f64().is_some(), "heave.{m} missing: {heave}");
    }
    assert!(v["metrics"]["heave_accel"]["wk_rms"].as_f64().unwrap() > 0.0);
    assert!(v["metrics"]["pitch_accel"]["we_rms"].as_f64().unwrap() > 0.0);
    assert!(v["metrics"]["overall"]["susp_travel_peak"].as_f64().unwrap() > 0.0);
    // No temporary file is left beside it.
    let leftovers: Vec<_> = std::fs::read_dir(p.parent().unwrap()).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(".tmp")).collect();
    assert!(leftovers.is_empty());
}

#[test]
fn compare_json_has_the_baseline_and_improvements() {
    let out = fullcar(&["compare", "double-bump-up", "--controllers", "passive,lqr", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["baseline"], "passive");
    let row = v["rows"].as_array().unwrap().iter().find(|r| r["metric"] == "heave_accel.wk_rms").unwrap();
    let (p, l) = (row["values"]["passive"].as_f64().unwrap(), row["values"]["lqr"].as_f64().unwrap());
    let imp = row["improvement_pct"]["lqr"].as_f64().unwrap();
    assert!((imp - 100.0 * (p - l) / p).abs() < 1e-9);
    assert!(imp > 0.0);
}

#[test]
fn scenarios_lists_and_shows() {
    let out = fullcar(&["scenarios"]);
    let s = String::from_utf8(out.stdout).unwrap();
    for n in ["single-bump-up", "double-bump-down", "thesis-comparison", "iso8608-a", "iso8608-h"] {
        assert!(s.contains(n), "{n} missing from {s}");
    }
    let out = fullcar(&["scenarios", "--show", "single-bump-up"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("kind = \"bump\""));
    // The printed TOML runs as a file.
    let p = tmpdir().join("bump.toml");
    std::fs::write(&p, text).unwrap();
    assert!(fullcar(&["run", p.to_str().unwrap(), "-q"]).status.success());
}

#[test]
fn design_and_reduce_report_diagnostics() {
    let out = fullcar(&["design", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in ["q", "r", "n", "k", "p", "closed_loop_poles", "residual", "condition"] {
        assert!(!v[k].is_null(), "{k} missing");
    }
    assert!(v["residual"].as_f64().unwrap() < 1e-10);
    assert_eq!(v["k"].as_array().unwrap().len(), 4);
    let out = fullcar(&["design", "--reduce", "10", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["order"], 10);
    assert_eq!(v["hsv"].as_array().unwrap().len(), 14);
    assert!(v["error_bound"].as_f64().unwrap() > 0.0);
    let out = fullcar(&["reduce", "--order", "8", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["a"].as_array().unwrap().len(), 8);
    let hsv: Vec<f64> = v["hsv"].as_array().unwrap().iter().map(|h| h.as_f64().unwrap()).collect();
    let bound: f64 = 2.0 * hsv[8..].iter().sum::<f64>();
    assert!((v["error_bound"].as_f64().unwrap() - bound).abs() < 1e-12 * bound.max(1.0));
}

fn assert_exit(args: &[&str], code: i32, needle: &str) {
    let out = fullcar(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: expected '{needle}' in '{err}'");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_input_exits_2_and_failed_runs_exit_1() {
    assert_exit(&["run", "no-such-scenario"], 2, "unknown built-in scenario 'no-such-scenario'");
    assert_exit(&["run", "/nonexistent/s.toml"], 2, "/nonexistent/s.toml");
    let d = tmpdir();
    let p = d.join("neg.toml");
    std::fs::write(&p, "[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 0.2\nspeed_mps = -1\n").unwrap();
    assert_exit(&["run", p.to_str().unwrap()], 2, "road.speed_mps must be > 0, got -1");
    assert_exit(&["compare", "single-bump-up", "--controllers", "passive,warp"], 2, "unknown controller kind 'warp'");
    assert_exit(&["scenarios", "--show", "nope"], 2, "unknown built-in scenario 'nope'");
    assert_exit(&["reduce", "--order", "99"], 2, "--order must be between 1 and 14");
    assert_exit(&["design", "--weights", "fancy"], 2, "fancy");
    assert_exit(&["design", "--reduce", "20"], 2, "controller.reduced_order must be between 1 and 13");
    // A step RK4 cannot take is an input error (it names the largest stable step).
    let p = d.join("rk4.toml");
    std::fs::write(
        &p,
        "[actuator]\nmodel = \"electro_hydraulic\"\n[controller]\nkind = \"passive\"\n[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 0.2\nspeed_mps = 10\n[sim]\nintegrator = \"rk4\"\ndt_s = 0.02\nduration_s = 1\nlog_rate_hz = 10\n",
    )
    .unwrap();
    assert_exit(&["run", p.to_str().unwrap()], 2, "unstable RK4 step");
}

#[test]
fn a_scenario_recording_some_outputs_summarises_those_and_names_what_is_missing() {
    let d = tmpdir();
    let p = d.join("some.toml");
    let base = "[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 0.25\nspeed_mps = 10\n[sim]\nduration_s = 1.5\n";
    std::fs::write(&p, format!("{base}outputs = [\"heave_accel\", \"susp_defl_*\"]\n")).unwrap();
    let json = d.join("some.json");
    let mcap = d.join("some.mcap");
    let out = fullcar(&["run", p.to_str().unwrap(), "--summary-json", json.to_str().unwrap(), "-o", mcap.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("heave peak - m"), "an unrecorded figure shows as '-': {text}");
    assert!(!text.contains("NaN"), "{text}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let outputs: Vec<&String> = v["metrics"].as_object().unwrap().keys().collect();
    assert_eq!(outputs, ["heave_accel", "overall", "susp_defl_fl", "susp_defl_fr", "susp_defl_rl", "susp_defl_rr"]);
    assert!(v["metrics"]["overall"]["susp_travel_peak"].as_f64().unwrap() > 0.0);
    assert!(v["metrics"]["overall"].get("actuator_force_peak").is_none(), "{}", v["metrics"]["overall"]);
    assert!(std::fs::metadata(&mcap).unwrap().len() > 1000);
    // The default comparison needs outputs this scenario does not record: the error lists what it has.
    assert_exit(&["compare", p.to_str().unwrap()], 2, "unknown metric 'body_z_fl.rms' (expected one of: the metrics of the outputs the scenario records");
    let out = fullcar(&["compare", p.to_str().unwrap(), "--metrics", "heave_accel.wk_rms,overall.susp_travel_peak"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::write(&p, format!("{base}outputs = [\"heave_acel\"]\n")).unwrap();
    assert_exit(&["run", p.to_str().unwrap()], 2, "unknown sim.outputs entry (an output name or a prefix ending in *) 'heave_acel'");
}

#[test]
fn compare_defaults_follow_the_model_kind() {
    // The default metric set of a quarter or half car has no pitch or roll row.
    for (model, has_pitch) in [("quarter", false), ("half", true)] {
        let p = tmpdir().join(format!("{model}.toml"));
        std::fs::write(
            &p,
            format!("model = \"{model}\"\n[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 0.2\nspeed_mps = 10\n[sim]\nduration_s = 1\n"),
        )
        .unwrap();
        let out = fullcar(&["compare", p.to_str().unwrap(), "--json"]);
        assert!(out.status.success(), "{model}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let rows: Vec<&str> = v["rows"].as_array().unwrap().iter().map(|r| r["metric"].as_str().unwrap()).collect();
        assert!(rows.contains(&"heave_accel.wk_rms") && !rows.contains(&"roll.rms"), "{model}: {rows:?}");
        assert_eq!(rows.contains(&"pitch.rms"), has_pitch, "{model}: {rows:?}");
    }
}

#[test]
fn scenarios_show_names_the_default_controller() {
    let out = fullcar(&["scenarios", "--show", "iso8608-c"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("# No [controller] table: this scenario runs the default controller, kind = \"lqr\""), "{text}");
    let run = fullcar(&["run", "iso8608-c", "--quiet", "--summary-json", tmpdir().join("iso.json").to_str().unwrap()]);
    assert!(run.status.success());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmpdir().join("iso.json")).unwrap()).unwrap();
    assert_eq!(v["controller"], "lqr");
}

#[test]
fn unknown_initial_state_exits_2_naming_the_states() {
    let p = tmpdir().join("x0.toml");
    std::fs::write(&p, "model = \"quarter\"\n[road]\nkind = \"step\"\nheight_m = 0.0\nspeed_mps = 10\n[sim]\nduration_s = 1\ninitial_state = { roll = 0.1 }\n").unwrap();
    let out = fullcar(&["run", p.to_str().unwrap(), "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: ") && err.contains("'roll'") && err.contains("heave, wheel_z_fl, heave_rate, wheel_vel_fl"), "{err}");
}

/// A linear run beyond its limits (the ride LQR on `thesis-comparison`
/// leaves the rattle space): one warning line naming the metric and the
/// time; the nonlinear plant of the same scenario gives none, and a bad
/// element table is one `error:` line with exit code 2.
#[test]
fn a_linear_run_beyond_its_limits_warns_once() {
    let out = fullcar(&["run", "thesis-comparison"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].starts_with("warning: validity.travel_beyond_clearance_s = "), "{err}");
    assert!(lines[0].contains(" s from t = 1."), "{err}");
    let dir = tmpdir();
    let nl = dir.join("nl.toml");
    std::fs::write(&nl, "plant = \"nonlinear\"\n[vehicle]\nbump_stop_front = { stiffness_n_per_m = 2e5 }\nbump_stop_rear = { stiffness_n_per_m = 2e5 }\n[road]\nkind = \"bump\"\nheight_m = 0.15\nstart_s = 0.2\nwidth_s = 0.2\nspeed_mps = 10.0\n[sim]\nduration_s = 1.5\n").unwrap();
    let out = fullcar(&["run", nl.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "plant = \"nonlinear\"\n[vehicle.damper_curve_rear]\ncompression = [[0.0, 0.0], [0.2, 500.0]]\nrebound = [[0.0, 0.0], [0.2, 500.0], [0.1, 900.0]]\n[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 0.2\nspeed_mps = 10.0\n").unwrap();
    let out = fullcar(&["run", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).trim(), "error: vehicle.damper_curve_rear.rebound[2] speed_mps must increase (previous 0.2), got 0.1");
}

/// The nonlinear elements of issue #23's second round through a scenario
/// file: a bad bump-stop table, both forms of one anti-roll bar and a step
/// too large for a stiff stop are each one `error:` line with exit code 2;
/// a good table with the rear stops switched off runs.
#[test]
fn bad_bump_stop_tables_and_steps_are_one_error_line() {
    let dir = tmpdir();
    let run = |name: &str, vehicle: &str, sim: &str| {
        let path = dir.join(name);
        std::fs::write(&path, format!("plant = \"nonlinear\"\n[vehicle]\n{vehicle}[road]\nkind = \"bump\"\nheight_m = 0.12\nstart_s = 0.2\nwidth_s = 0.2\nspeed_mps = 10.0\n[sim]\nduration_s = 1.0\n{sim}")).unwrap();
        let out = fullcar(&["run", path.to_str().unwrap()]);
        (out.status.code(), String::from_utf8_lossy(&out.stderr).trim().to_string())
    };
    let (code, err) = run("table.toml", "bump_stop_front = { force_table = [[0.0, 0.0], [0.01, 1500.0], [0.02, 1400.0]] }\n", "");
    assert_eq!((code, err.as_str()), (Some(2), "error: vehicle.bump_stop_front.force_table[2] force_n must not decrease (previous 1500), got 1400"));
    let (code, err) = run("bars.toml", "anti_roll_rear_nm_per_rad = 8000.0\nanti_roll_rear_wheel_rate_n_per_m = 10000.0\n", "");
    assert_eq!((code, err.as_str()), (Some(2), "error: vehicle.anti_roll_rear_wheel_rate_n_per_m is the same bar as anti_roll_rear_nm_per_rad: give one of the two"));
    let (code, err) = run("step.toml", "bump_stop_front = { stiffness_n_per_m = 1e8 }\n", "dt_s = 0.005\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.starts_with("error: sim.dt_s is an unstable RK4 step for the nonlinear plant at vehicle.bump_stop_front") && err.lines().count() == 1, "{err}");
    let (code, err) = run("good.toml", "bump_stop_rear = false\nanti_roll_front_wheel_rate_n_per_m = 20000.0\n[vehicle.bump_stop_front]\nforce_table = [[0.0, 0.0], [0.01, 1500.0], [0.02, 9000.0]]\n", "");
    assert_eq!(code, Some(0), "{err}");
}
