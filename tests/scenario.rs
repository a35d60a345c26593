//! Scenarios end to end: built-ins, LQR vs passive, reduced designs, bad input.

use fullcar::control::ControllerSpec;
use fullcar::scenario::{compare, run_scenario, Scenario, ScenarioSpec, BUILTIN_SCENARIOS};
use std::path::Path;

const BUMPS: [&str; 4] = ["single-bump-up", "double-bump-up", "single-bump-down", "double-bump-down"];

#[test]
fn every_builtin_scenario_resolves_and_names_itself() {
    for (name, _, _) in BUILTIN_SCENARIOS {
        let s = Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(&s.name, name);
    }
}

#[test]
fn lqr_beats_passive_on_every_bump_within_the_rattle_space() {
    for name in BUMPS {
        let s = Scenario::load(name).unwrap();
        let passive = run_scenario(&s, Some(&ControllerSpec::of_kind("passive"))).unwrap();
        let lqr = run_scenario(&s, Some(&ControllerSpec::of_kind("lqr"))).unwrap();
        let (wp, wl) = (passive.summary.get("heave_accel", "wk_rms").unwrap(), lqr.summary.get("heave_accel", "wk_rms").unwrap());
        assert!(wl < 0.9 * wp, "{name}: LQR Wk RMS {wl} vs passive {wp}");
        let travel = lqr.summary.get("overall", "susp_travel_peak").unwrap();
        assert!(travel < s.vehicle.rattle_space_m, "{name}: travel {travel} exceeds {}", s.vehicle.rattle_space_m);
    }
}

#[test]
fn reduced_model_lqr_is_stable_on_the_full_plant_and_helps() {
    let s = Scenario::load("double-bump-up").unwrap();
    let spec = ControllerSpec {
        kind: Some("lqr".into()),
        design_model: Some("reduced".into()),
        reduced_order: Some(10),
        ..Default::default()
    };
    let out = run_scenario(&s, Some(&spec)).unwrap();
    let design = out.design.as_ref().unwrap();
    assert_eq!(design.lqr_sys.nx(), 10);
    let plant = fullcar::sim::Plant::new(fullcar::model::build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let c = design.controller("lqr", &plant).unwrap();
    use fullcar::control::Controller;
    let cl = c.closed_loop_a(&plant).unwrap();
    assert!(cl.eigenvalues().unwrap().iter().all(|p| p.re < 0.0), "reduced LQR destabilises the full plant");
    let passive = run_scenario(&s, Some(&ControllerSpec::of_kind("passive"))).unwrap();
    assert!(out.summary.get("heave_accel", "wk_rms").unwrap() < passive.summary.get("heave_accel", "wk_rms").unwrap());
}

#[test]
fn comparison_uses_baseline_relative_improvement() {
    let s = Scenario::load("single-bump-up").unwrap();
    let t = compare(&s, &[ControllerSpec::of_kind("passive"), ControllerSpec::of_kind("lqr")], &["heave_accel.wk_rms".into()]).unwrap();
    assert_eq!(t.baseline, "passive");
    let r = &t.rows[0];
    let expect = 100.0 * (r.values[0] - r.values[1]) / r.values[0];
    assert!((r.improvement_pct[1].unwrap() - expect).abs() < 1e-12);
    assert_eq!(r.improvement_pct[0], Some(0.0));
    let e = compare(&s, &[ControllerSpec::of_kind("passive")], &["heave.nonsense".into()]).unwrap_err().to_string();
    assert!(e.contains("unknown metric 'heave.nonsense'"), "{e}");
}

fn resolve_err(toml: &str) -> String {
    match ScenarioSpec::from_toml_str(toml, "bad.toml").and_then(|s| s.resolve(Path::new("."))) {
        Ok(_) => panic!("accepted: {toml}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_scenarios_fail_with_clear_messages() {
    let road = "[road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.5\nwidth_s = 0.25\nspeed_mps = 10.0\n";
    let e = resolve_err("[sim]\nduration_s = 2.0\n");
    assert!(e.contains("missing field `road`"), "{e}");
    let e = resolve_err(&road.replace("speed_mps = 10.0", "speed_mps = -3.0"));
    assert_eq!(e, "road.speed_mps must be > 0, got -3");
    let e = resolve_err(&format!("{road}[sim]\ndt_s = 0\n"));
    assert_eq!(e, "sim.dt_s must be > 0, got 0");
    let e = resolve_err(&format!("{road}[controller]\nkind = \"magic\"\n"));
    assert!(e.contains("unknown controller kind 'magic'"), "{e}");
    let e = resolve_err(&format!("{road}[vehicle]\nsprung_mass_kg = -1\n"));
    assert_eq!(e, "vehicle.sprung_mass_kg must be > 0, got -1");
    let e = resolve_err(&format!("{road}[sim]\nduratoin_s = 3\n"));
    assert!(e.contains("unknown field `duratoin_s`"), "{e}");
    let e = resolve_err(&format!("model = \"bus\"\n{road}"));
    assert!(e.contains("unknown model kind 'bus'"), "{e}");
    // An unstable RK4 step is refused when the run starts.
    let s = ScenarioSpec::from_toml_str(
        &format!("{road}[actuator]\nmodel = \"electro_hydraulic\"\n[controller]\nkind = \"passive\"\n[sim]\nintegrator = \"rk4\"\ndt_s = 0.02\nduration_s = 1.0\nlog_rate_hz = 10\n"),
        "rk4.toml",
    )
    .unwrap()
    .resolve(Path::new("."))
    .unwrap();
    let e = run_scenario(&s, None).unwrap_err().to_string();
    assert!(e.contains("unstable RK4 step") && e.contains("largest stable dt_s"), "{e}");
}

#[test]
fn vehicle_file_in_a_scenario_is_relative_to_the_scenario() {
    let dir = std::env::temp_dir().join(format!("fullcar-scn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("car.toml"), "sprung_mass_kg = 1300.0\nroll_inertia_kgm2 = 500.0\n").unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "[vehicle]\nfile = \"car.toml\"\nroll_inertia_kgm2 = 550.0\n[road]\nkind = \"bump\"\nheight_m = 0.05\nwidth_s = 0.2\nspeed_mps = 10.0\n",
    )
    .unwrap();
    let s = Scenario::load(dir.join("s.toml").to_str().unwrap()).unwrap();
    assert_eq!(s.vehicle.sprung_mass_kg, 1300.0);
    assert_eq!(s.vehicle.roll_inertia_kgm2, 550.0);
    std::fs::remove_dir_all(&dir).ok();
}
