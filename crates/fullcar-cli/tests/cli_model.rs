//! `fullcar model`: output shape and bad-input handling.

use std::process::Command;

fn fullcar(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fullcar")).args(args).output().expect("run fullcar")
}

fn tmp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fullcar-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn json_has_consistent_matrices_and_poles() {
    let out = fullcar(&["model", "--json", "--actuator", "first_order"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let nx = v["state_names"].as_array().unwrap().len();
    let nu = v["input_names"].as_array().unwrap().len();
    let ny = v["output_names"].as_array().unwrap().len();
    assert_eq!((nx, nu), (18, 8));
    assert_eq!(v["a"].as_array().unwrap().len(), nx);
    assert_eq!(v["a"][0].as_array().unwrap().len(), nx);
    assert_eq!(v["b"][0].as_array().unwrap().len(), nu);
    assert_eq!(v["c"].as_array().unwrap().len(), ny);
    assert_eq!(v["d"][0].as_array().unwrap().len(), nu);
    let poles = v["poles"].as_array().unwrap();
    assert_eq!(poles.len(), nx);
    assert!(poles.iter().all(|p| p[0].as_f64().unwrap() < 0.0));
    assert!(v["output_names"].as_array().unwrap().iter().any(|n| n == "tyre_force_rr"));
}

#[test]
fn human_summary_lists_states_and_modes() {
    let out = fullcar(&["model", "--kind", "quarter"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("states:  heave, wheel_z_fl, heave_rate, wheel_vel_fl"), "{s}");
    assert!(s.contains("f_n [Hz]") && s.contains("asymptotically stable"), "{s}");
}

fn assert_input_error(args: &[&str], needle: &str) {
    let out = fullcar(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "args {args:?}: stderr {err}");
    assert!(err.contains(needle), "args {args:?}: expected '{needle}' in '{err}'");
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_input_is_one_clear_line_and_exit_2() {
    assert_input_error(&["model", "--vehicle", "/nonexistent/car.toml"], "/nonexistent/car.toml");
    let p = tmp("malformed.toml", "sprung_mass_kg = = 3\n");
    assert_input_error(&["model", "--vehicle", p.to_str().unwrap()], "malformed.toml");
    let p = tmp("invalid.toml", "sprung_mass_kg = -5\n");
    assert_input_error(&["model", "--vehicle", p.to_str().unwrap()], "vehicle.sprung_mass_kg must be > 0, got -5");
    let p = tmp("unknown.toml", "sprung_mass = 900\n");
    assert_input_error(&["model", "--vehicle", p.to_str().unwrap()], "unknown field `sprung_mass`");
    assert_input_error(&["model", "--vehicle", "sportscar"], "unknown vehicle preset 'sportscar'");
    assert_input_error(&["model", "--actuator", "magnetic"], "unknown actuator model 'magnetic'");
    assert_input_error(&["model", "--kind", "tricycle"], "tricycle");
    // Flags naming a core enum are parsed by the core, whose error lists the names.
    assert_input_error(&["model", "--kind", "tricycle"], "unknown model kind 'tricycle' (expected one of: quarter, half, full)");
    assert_input_error(&["reduce", "--order", "4", "--method", "exact"], "unknown balred method 'exact' (expected one of: truncate, matchdc)");
    let p = tmp("act.toml", "model = \"first_order\"\nbandwidth_hz = -1\n");
    assert_input_error(&["model", "--actuator", p.to_str().unwrap()], "actuator.bandwidth_hz must be > 0, got -1");
    // Error messages are one line.
    let out = fullcar(&["model", "--vehicle", "/nonexistent/car.toml"]);
    assert_eq!(String::from_utf8_lossy(&out.stderr).trim_end().lines().count(), 1);
}
