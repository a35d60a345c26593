//! `fullcar run` and `fullcar model` on the `bmw-320i` preset (issue #23).

use std::process::Command;

fn fullcar(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fullcar")).args(args).output().expect("run fullcar")
}

fn tmpdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fullcar-cli-preset-{}-{:?}", std::process::id(), std::thread::current().id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const ROAD: &str = "[road]\nkind = \"bump\"\nheight_m = 0.15\nstart_s = 0.2\nwidth_s = 0.2\nspeed_mps = 10.0\n[sim]\nduration_s = 1.5\n";

/// A nonlinear run of the preset, named alone (`vehicle = "bmw-320i"`) or in
/// a `[vehicle]` table: exit 0, no warning, and the same summary, which
/// reports the bump-stop contact of a 15 cm bump.
#[test]
fn run_on_the_bmw_preset_works() {
    let dir = tmpdir();
    let mut summaries = Vec::new();
    for (file, vehicle) in [("short.toml", "vehicle = \"bmw-320i\"\n"), ("table.toml", "[vehicle]\npreset = \"bmw-320i\"\n")] {
        let scenario = dir.join(file);
        std::fs::write(&scenario, format!("name = \"bmw\"\nplant = \"nonlinear\"\n{vehicle}[controller]\nkind = \"passive\"\n{ROAD}")).unwrap();
        let json = dir.join(format!("{file}.json"));
        let out = fullcar(&["run", scenario.to_str().unwrap(), "--summary-json", json.to_str().unwrap(), "--quiet"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert!(v["metrics"]["overall"]["bump_stop_contact_s"].as_f64().unwrap() > 0.0, "{}", v["metrics"]["overall"]);
        assert!(v["metrics"]["heave_accel"]["wk_rms"].as_f64().unwrap() > 0.0);
        summaries.push(v["metrics"].clone());
    }
    assert_eq!(summaries[0], summaries[1]);
}

/// `--vehicle bmw-320i` builds its model; an unknown preset is one error
/// line naming both presets, exit 2.
#[test]
fn model_takes_the_preset_and_unknown_names_list_both() {
    let out = fullcar(&["model", "--vehicle", "bmw-320i", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let thesis: serde_json::Value = serde_json::from_slice(&fullcar(&["model", "--json"]).stdout).unwrap();
    assert_ne!(v, thesis);
    let dir = tmpdir();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, format!("vehicle = \"bmw-330i\"\n{ROAD}")).unwrap();
    let out = fullcar(&["run", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).trim(), "error: unknown vehicle preset 'bmw-330i' (expected one of: thesis, bmw-320i)");
}
