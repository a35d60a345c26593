//! Baseline controllers: each law on hand-computed inputs, the spec's key
//! checks, and the laws against passive on the built-in bumps.

use fullcar::control::*;
use fullcar::scenario::{run_scenario, Scenario};

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b}");
}

#[test]
fn pid_follows_the_hand_computed_sequence() {
    // kp 1, ki 10, kd 0.1, T_f = dt = 0.01:
    // k0 e=1: D=0 (no kick), I=0.1, u=1.1
    // k1 e=1: D=0, I=0.2, u=1.2
    // k2 e=0: D=(0.01*0 + 0.1*(0-1))/0.02=-5, I=0.2, u=-4.8
    // k3 e=0: D=(0.01*-5)/0.02=-2.5, u=-2.3
    let g = PidGains { kp: 1.0, ki: 10.0, kd: 0.1, derivative_filter_s: 0.01, limit_n: None };
    let mut pid = Pid::new(g, 0.01);
    for (e, u) in [(1.0, 1.1), (1.0, 1.2), (0.0, -4.8), (0.0, -2.3)] {
        close(pid.step(e), u, 1e-12);
    }
    pid.reset();
    close(pid.step(1.0), 1.1, 1e-12);
}

#[test]
fn pid_anti_windup_holds_the_integral_when_saturated() {
    // Limit 1.15: k1's candidate u = 1 + 0.2 = 1.2 > 1.15 with e > 0, so
    // I stays 0.1 and u = 1.1; at k2 u = 0.1 - 5 = -4.9 -> clamped to -1.15
    // while e = 0 leaves I at 0.1.
    let g = PidGains { kp: 1.0, ki: 10.0, kd: 0.1, derivative_filter_s: 0.01, limit_n: Some(1.15) };
    let mut pid = Pid::new(g, 0.01);
    close(pid.step(1.0), 1.1, 1e-12);
    close(pid.step(1.0), 1.1, 1e-12);
    close(pid.integral(), 0.1, 1e-12);
    close(pid.step(0.0), -1.15, 1e-12);
    close(pid.integral(), 0.1, 1e-12);
    // e = 3: u = 3 + 0.4 + D: D = (0.01*-2.5 + 0.1*3)/0.02 = 13.75 -> 17.15, saturated, I kept.
    close(pid.step(3.0), 1.15, 1e-12);
    close(pid.integral(), 0.1, 1e-12);
    // Negative error while saturated high unwinds: integration allowed.
    let g = PidGains { kp: 0.0, ki: 100.0, kd: 0.0, derivative_filter_s: 0.0, limit_n: Some(0.5) };
    let mut pid = Pid::new(g, 0.01);
    close(pid.step(1.0), 0.0, 1e-12); // candidate I = 1 -> u = 1 > 0.5: I held at 0, u = 0
    close(pid.integral(), 0.0, 1e-12);
    close(pid.step(-0.2), -0.2, 1e-12); // unsaturated: I = -0.2
    close(pid.step(-1.0), -0.2, 1e-12); // candidate I = -1.2 -> u = -1.2 winds further: I held at -0.2
    close(pid.integral(), -0.2, 1e-12);

}

#[test]
fn pid_controller_uses_minus_body_height() {
    let g = PidGains { kp: 2000.0, ki: 0.0, kd: 0.0, derivative_filter_s: 0.0, limit_n: None };
    let mut c = PidController::new(g, 0.001).unwrap();
    c.set_corners(2);
    let s = CornerSignals { body_z_m: 0.01, ..Default::default() };
    close(c.force(1, &s), -20.0, 1e-12);
}

#[test]
fn hooks_active_forces() {
    let s = CornerSignals { body_z_m: 0.0, body_vel_mps: 0.2, wheel_vel_mps: -0.4, susp_vel_mps: 0.6 };
    // Skyhook: -2000 * 0.2 = -400. Groundhook: +1500 * -0.4 = -600.
    close(SkyhookLaw::skyhook(2000.0).force(0, &s), -400.0, 1e-12);
    close(SkyhookLaw::groundhook(1500.0).force(0, &s), -600.0, 1e-12);
    // Hybrid 0.25: 0.25 * -400 + 0.75 * -600 = -550.
    close(SkyhookLaw::hybrid(2000.0, 1500.0, 0.25).force(0, &s), -550.0, 1e-12);
}

#[test]
fn semi_active_keeps_only_dissipative_forces() {
    let mut sky = SkyhookLaw::skyhook(2000.0).semi_active(None);
    // F = -400 with susp_vel 0.6: F * v < 0, dissipative, kept.
    let s = CornerSignals { body_vel_mps: 0.2, susp_vel_mps: 0.6, ..Default::default() };
    close(sky.force(0, &s), -400.0, 1e-12);
    // Same F with the suspension compressing: would push energy in, 0.
    let s = CornerSignals { body_vel_mps: 0.2, susp_vel_mps: -0.6, ..Default::default() };
    close(sky.force(0, &s), 0.0, 0.0);
    // Bounded by c_max |v|: 500 * 0.6 = 300 < 400.
    let mut sky = SkyhookLaw::skyhook(2000.0).semi_active(Some(500.0));
    let s = CornerSignals { body_vel_mps: 0.2, susp_vel_mps: 0.6, ..Default::default() };
    close(sky.force(0, &s), -300.0, 1e-12);
    // Groundhook: F = 1500 * 0.4 = 600 with susp_vel -0.2 (wheel rising into the body): dissipative.
    let mut g = SkyhookLaw::groundhook(1500.0).semi_active(None);
    let s = CornerSignals { wheel_vel_mps: 0.4, susp_vel_mps: -0.2, ..Default::default() };
    close(g.force(0, &s), 600.0, 1e-12);
    let s = CornerSignals { wheel_vel_mps: 0.4, susp_vel_mps: 0.2, ..Default::default() };
    close(g.force(0, &s), 0.0, 0.0);
    // Zero relative velocity: nothing to dissipate.
    close(clip_dissipative(100.0, 0.0, None), 0.0, 0.0);
}

#[test]
fn fuzzy_rules_fire_with_the_hand_computed_strengths() {
    let f = FuzzyController::new(FuzzyScales::default()).unwrap();
    // body -0.6: NM 1 - 3*0.0667 = 0.8, NS 1 - 3*0.2667 = 0.2;
    // susp 0.1: ZE 0.7, PS 0.3.
    let w = f.firing(-0.6, 0.1);
    close(w[1][3], 0.7, 1e-12);
    close(w[1][4], 0.3, 1e-12);
    close(w[2][3], 0.2, 1e-12);
    close(w[2][4], 0.2, 1e-12);
    let fired: f64 = w.iter().flatten().sum();
    close(fired, 1.4, 1e-12); // and nothing else
    // Rules: (NM, ZE), (NM, PS) -> PM; (NS, ZE), (NS, PS) -> PS.
    assert_eq!((FUZZY_RULES[1][3], FUZZY_RULES[1][4], FUZZY_RULES[2][3], FUZZY_RULES[2][4]), (5, 5, 4, 4));
    let o = f.output_strengths(-0.6, 0.1);
    close(o[5], 0.7, 1e-12);
    close(o[4], 0.2, 1e-12);
    assert_eq!(o.iter().filter(|x| **x > 0.0).count(), 2);
}

#[test]
fn fuzzy_centroids_by_hand() {
    let f = FuzzyController::new(FuzzyScales::default()).unwrap();
    // One rule (NM, ZE) -> PM at full strength: symmetric triangle at 2/3.
    close(f.infer(-2.0 / 3.0, 0.0), 2.0 / 3.0, 1e-9);
    // Body -0.5: NM and NS at 0.5 -> PM and PS clipped at 0.5: symmetric about 0.5.
    close(f.infer(-0.5, 0.0), 0.5, 1e-9);
    // Body -1 (NB), susp 0 -> PB alone: the half triangle on [2/3, 1],
    // continuous centroid 1 - (1/3)/3 = 8/9. On the grid (spacing 1/300,
    // points y_k = 2/3 + k/300 with mu_k = k/100, k = 0..100) the centroid is
    // 2/3 + (sum k^2 / sum k) / 300 = 2/3 + (201/3)/300 = 0.89 exactly.
    close(f.infer(-1.0, 0.0), 0.89, 1e-9);
    assert!((f.infer(-1.0, 0.0) - 8.0 / 9.0).abs() < 2e-3);
    // Odd symmetry of the table.
    close(f.infer(0.37, -0.52), -f.infer(-0.37, 0.52), 1e-12);
    // Force = scale * centroid, inputs divided by their scales.
    let s = FuzzyScales::default();
    close(f.force_n(-2.0 / 3.0 * s.body_vel_mps, 0.0), s.force_n * 2.0 / 3.0, 1e-6);
    let (b, v, z) = f.surface(3);
    assert_eq!((b[0], b[2], v[0], v[2]), (-s.body_vel_mps, s.body_vel_mps, -s.susp_vel_mps, s.susp_vel_mps));
    close(z[1][1], 0.0, 1e-12);
    close(z[0][1], s.force_n * 0.89, 1e-6);
}

fn spec_toml(text: &str) -> ControllerSpec {
    toml::from_str(text).unwrap()
}

#[test]
fn keys_of_other_kinds_and_bad_values_are_errors() {
    // A key of another kind is refused while parsing.
    let key_cases = [
        ("kind = \"skyhook\"\nkp = 1.0", "controller.kp is not a parameter of the skyhook controller"),
        ("kind = \"pid\"\nweights = \"ride\"", "controller.weights is not a parameter of the pid controller"),
        ("kind = \"lqr\"\nc_sky_ns_per_m = 1.0", "controller.c_sky_ns_per_m is not a parameter of the lqr controller"),
        ("kind = \"lqr\"\nsensors = [\"susp_defl_fl\"]", "controller.sensors is not a parameter of the lqr controller"),
        ("kind = \"groundhook\"\nhybrid_alpha = 0.5", "controller.hybrid_alpha is not a parameter of the groundhook controller"),
    ];
    for (text, msg) in key_cases {
        let e = toml::from_str::<ControllerSpec>(text).unwrap_err();
        assert_eq!(e.message(), msg, "{text}");
    }
    let cases = [
        ("kind = \"pid\"\nkp = -1.0", "controller.kp must be >= 0, got -1"),
        ("kind = \"hybrid\"\nhybrid_alpha = 1.5", "controller.hybrid_alpha must be between 0 and 1, got 1.5"),
        ("kind = \"fuzzy\"\nfuzzy_force_scale_n = 0.0", "controller.fuzzy_force_scale_n must be > 0, got 0"),
        ("kind = \"skyhook\"\nsemi_active = true\nc_max_ns_per_m = -3.0", "controller.c_max_ns_per_m must be > 0, got -3"),
        ("kind = \"lqr\"\nweights = { ride = { accel = 0.0 } }", "controller.weights.ride.accel must be > 0, got 0"),
    ];
    for (text, msg) in cases {
        assert_eq!(spec_toml(text).validate().unwrap_err().to_string(), msg, "{text}");
    }
    assert!(toml::from_str::<ControllerSpec>("kind = \"pid\"\nkpp = 1.0").is_err());
    // LQR / LQG settings still validate.
    for ok in [
        "kind = \"lqr\"\ndesign_model = \"reduced\"\nweights = \"bryson\"",
        "kind = \"lqg\"\nsensors = [\"susp_defl_fl\"]",
        "kind = \"lqr\"\nweights = { ride = { accel = 2.0, force = 0.5 } }",
        "kind = \"hybrid\"\nc_sky_ns_per_m = 1.0\nc_ground_ns_per_m = 2.0\nhybrid_alpha = 0.3\nsemi_active = true",
    ] {
        spec_toml(ok).validate().unwrap();
    }
}

#[test]
fn ride_multipliers_of_one_are_the_ride_cost() {
    use fullcar::model::{build_model, ModelKind};
    use fullcar::params::{Actuator, VehicleParams};
    let v = VehicleParams::thesis();
    let sys = build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap();
    let a = WeightsSpec::default().weights(&sys, &v).unwrap();
    let b = WeightsSpec::Ride { ride: RideMultipliers::default() }.weights(&sys, &v).unwrap();
    assert_eq!(a, b);
    // Doubling the force multiplier doubles R's command part: R = m_f/2000^2 I + D'WD.
    let c = WeightsSpec::Ride { ride: RideMultipliers { force: 2.0, ..Default::default() } }.weights(&sys, &v).unwrap();
    close(c.r[(0, 0)] - a.r[(0, 0)], 1.0 / 2000.0f64.powi(2), 1e-15);
    assert_eq!(c.q, a.q);
}

fn wk(scenario: &Scenario, kind: &str) -> f64 {
    let out = run_scenario(scenario, Some(&ControllerSpec::of_kind(kind))).unwrap();
    out.summary.get("heave_accel", "wk_rms").unwrap()
}

#[test]
fn baselines_beat_passive_on_the_double_bump() {
    let s = Scenario::load("double-bump-up").unwrap();
    let passive = wk(&s, "passive");
    let mut line = format!("double-bump-up heave_accel.wk_rms: passive {passive:.4}");
    for kind in ["pid", "fuzzy", "skyhook", "hybrid"] {
        let v = wk(&s, kind);
        line.push_str(&format!(", {kind} {v:.4}"));
        assert!(v < 0.97 * passive, "{kind} {v} vs passive {passive}");
    }
    eprintln!("{line}");
    // The semi-active skyhook cannot add energy, but still helps here.
    let semi = ControllerSpec::Skyhook(fullcar::control::SkyhookControllerSpec { semi_active: Some(true), ..Default::default() });
    let v = run_scenario(&s, Some(&semi)).unwrap().summary.get("heave_accel", "wk_rms").unwrap();
    eprintln!("semi-active skyhook {v:.4}");
    assert!(v.is_finite() && v > 0.0);
}
