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
    let spec = ControllerSpec::Lqr(fullcar::control::LqrControllerSpec {
        design_model: Some("reduced".into()),
        reduced_order: Some(10),
        ..Default::default()
    });
    let out = run_scenario(&s, Some(&spec)).unwrap();
    let design = out.design.as_ref().unwrap();
    assert_eq!(design.lqr_sys.nx(), 10);
    let plant = fullcar::sim::Plant::new(fullcar::model::build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let c = design.controller("lqr", &plant).unwrap();
    let cl = c.closed_loop_a(&plant);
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

fn toml_scenario(text: &str) -> Scenario {
    ScenarioSpec::from_toml_str(text, "test.toml").unwrap().resolve(Path::new(".")).unwrap()
}

const FLAT_BUMP: &str = "[road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.2\nwidth_s = 0.25\nspeed_mps = 10.0\n[sim]\nduration_s = 2.0\n";

#[test]
fn default_comparison_metrics_follow_the_model_kind() {
    use fullcar::scenario::default_comparison_metrics;
    for (model, absent) in [("quarter", &["pitch.rms", "roll.rms"][..]), ("half", &["roll.rms"][..]), ("full", &[][..])] {
        let s = toml_scenario(&format!("model = \"{model}\"\n{FLAT_BUMP}"));
        let metrics = default_comparison_metrics(s.kind);
        let t = compare(&s, &[ControllerSpec::of_kind("passive"), ControllerSpec::of_kind("lqr")], &metrics)
            .unwrap_or_else(|e| panic!("{model}: {e}"));
        assert_eq!(t.rows.len(), metrics.len());
        for m in absent {
            assert!(!metrics.iter().any(|x| x == m), "{model} has no {m}");
        }
        for m in ["heave.rms", "heave_accel.wk_rms", "overall.susp_travel_peak", "susp_defl_fl.rms"] {
            assert!(metrics.iter().any(|x| x == m), "{model} lacks {m}");
        }
    }
    // The full car's set is the thesis's Tables 4.18/4.19 plus comfort and peaks, as before.
    assert_eq!(
        default_comparison_metrics(fullcar::model::ModelKind::Full),
        [
            "body_z_fl.rms", "susp_defl_fl.rms", "body_accel_fl.rms", "heave.rms", "heave_accel.rms", "pitch.rms", "roll.rms",
            "heave_accel.wk_rms", "overall.susp_travel_peak", "overall.actuator_force_peak",
        ]
    );
}

#[test]
fn model_kind_names_match_the_layout() {
    use fullcar::model::{Layout, ModelKind};
    let v = fullcar::params::VehicleParams::thesis();
    for k in [ModelKind::Quarter, ModelKind::Half, ModelKind::Full] {
        let l = Layout::new(&v, k);
        assert_eq!(l.body.iter().map(|(d, _)| *d).collect::<Vec<_>>(), k.body_dofs());
        assert_eq!(l.corners.iter().map(|c| c.name).collect::<Vec<_>>(), k.corner_names());
    }
}

#[test]
fn an_iso8608_run_starts_without_a_tyre_load_step() {
    // iso8608-c: the car starts in equilibrium and the road starts at 0 under every wheel.
    let s = Scenario::load("iso8608-c").unwrap();
    for kind in ["passive", "lqr"] {
        let out = run_scenario(&s, Some(&ControllerSpec::of_kind(kind))).unwrap();
        let r = &out.result;
        for c in ["fl", "fr", "rl", "rr"] {
            let f = r.output(&format!("tyre_force_{c}")).unwrap();
            assert_eq!(f[0], 0.0, "{kind}: tyre force {c} at t = 0");
            // The peak of the run is not set by its first samples: the first
            // 0.2 s (the front wheels' first 4 m) stay below the peak of the rest.
            let n = (0.2 / r.dt_s) as usize;
            let start = f[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let rest = f[n..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(start < rest, "{kind} {c}: peak {start} N in the first 0.2 s, {rest} N after");
        }
    }
}

/// The passive quarter car of the thesis vehicle written out from Newton's
/// laws here (body `m_s` over one corner, wheel `m_u`, spring `k`, damper
/// `c`, tyre `k_t`), stepped by RK4 at a step far below its periods:
/// `(z_s, z_u)` every `every` of `n` steps of `h`.
fn quarter_car_free_response(x0: [f64; 4], h: f64, n: usize, every: usize) -> Vec<(f64, f64)> {
    let v = fullcar::params::VehicleParams::thesis();
    let (a, b) = (v.cg_to_front_axle_m, v.cg_to_rear_axle_m);
    let ms = v.sprung_mass_kg * b / (2.0 * (a + b));
    let (mu, k, c, kt) = (v.unsprung_mass_front_kg, v.spring_front_n_per_m, v.damper_front_ns_per_m, v.tyre_stiffness_front_n_per_m);
    let f = |x: &[f64; 4]| {
        let (zs, zu, vs, vu) = (x[0], x[1], x[2], x[3]);
        let susp = k * (zs - zu) + c * (vs - vu);
        [vs, vu, -susp / ms, (susp - kt * zu) / mu]
    };
    let add = |x: &[f64; 4], d: &[f64; 4], s: f64| [x[0] + s * d[0], x[1] + s * d[1], x[2] + s * d[2], x[3] + s * d[3]];
    let mut x = x0;
    let mut out = vec![(x[0], x[1])];
    for i in 1..=n {
        let k1 = f(&x);
        let k2 = f(&add(&x, &k1, h / 2.0));
        let k3 = f(&add(&x, &k2, h / 2.0));
        let k4 = f(&add(&x, &k3, h));
        for j in 0..4 {
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        if i % every == 0 {
            out.push((x[0], x[1]));
        }
    }
    out
}

#[test]
fn initial_state_gives_the_free_response_of_the_passive_quarter_car() {
    // A flat road (a step of height 0) and 2 cm of initial heave.
    let s = toml_scenario(
        "model = \"quarter\"\n[controller]\nkind = \"passive\"\n[road]\nkind = \"step\"\nheight_m = 0.0\nspeed_mps = 10.0\n\
         [sim]\nduration_s = 2.0\ninitial_state = { heave = 0.02 }\n",
    );
    let out = run_scenario(&s, None).unwrap();
    let (heave, wheel) = (out.result.output("heave").unwrap(), out.result.output("wheel_z_fl").unwrap());
    assert_eq!(heave[0], 0.02);
    let reference = quarter_car_free_response([0.02, 0.0, 0.0, 0.0], 1e-5, 200_000, 100);
    assert_eq!(reference.len(), heave.len());
    let worst = reference.iter().zip(heave.iter().zip(wheel)).map(|((zs, zu), (h, w))| (zs - h).abs().max((zu - w).abs())).fold(0.0, f64::max);
    assert!(worst < 1e-9, "worst deviation from the Newton reference {worst:e} m");
    // It is a damped oscillation: the body overshoots below 0 and decays.
    let min = heave.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(min < -1e-4 && heave.last().unwrap().abs() < 1e-3 * 0.02, "min {min}, end {}", heave.last().unwrap());
    // The batch path takes it too.
    let b = fullcar::scenario::run_batch(std::slice::from_ref(&s));
    assert_eq!(b[0].as_ref().unwrap().result.output("heave").unwrap(), heave);
}

#[test]
fn unknown_initial_state_names_are_errors_listing_the_states() {
    let s = toml_scenario(&format!("model = \"quarter\"\n{FLAT_BUMP}initial_state = {{ pitch = 0.1 }}\n"));
    let e = run_scenario(&s, None).unwrap_err().to_string();
    assert!(e.contains("'pitch'") && e.contains("heave, wheel_z_fl, heave_rate, wheel_vel_fl"), "{e}");
    let e = ScenarioSpec::from_toml_str(&format!("{FLAT_BUMP}initial_state = {{ heave = nan }}\n"), "t.toml")
        .unwrap()
        .resolve(Path::new("."))
        .unwrap_err()
        .to_string();
    assert_eq!(e, "sim.initial_state.heave must be finite, got NaN");
}

#[test]
fn zero_command_electro_hydraulic_car_rides_like_the_passive_car() {
    // single-bump-up with zero command: heave Wk RMS within a factor 1.5 of
    // the ideal-actuator passive car's (the locked cylinder gave 10x).
    use fullcar::params::ActuatorSpec;
    let wk = |actuator: ActuatorSpec| {
        let (mut spec, dir) = ScenarioSpec::load("single-bump-up").unwrap();
        spec.actuator = actuator;
        let s = spec.resolve(&dir).unwrap();
        let out = run_scenario(&s, Some(&ControllerSpec::of_kind("passive"))).unwrap();
        out.summary.get("heave_accel", "wk_rms").unwrap()
    };
    let eh_spec = ActuatorSpec { model: Some("electro_hydraulic".into()), ..Default::default() };
    let (ideal, eh) = (wk(ActuatorSpec::default()), wk(eh_spec.clone()));
    assert!(eh < 1.5 * ideal && eh > ideal / 1.5, "EH {eh} vs ideal {ideal}");
    let locked = wk(ActuatorSpec { bypass_leakage_m3_per_s_pa: Some(0.0), ..eh_spec });
    assert!(locked > 5.0 * ideal, "locked cylinder {locked} vs ideal {ideal}");
}
