//! Physics checks of the full-car model (issue: correct model with actuator dynamics).

mod common;

use common::{combo, dc_gain, rk4_free, transfer_at};
use fullcar::model::{build_model, modes, Layout, MechanicalMatrices, ModelKind};
use fullcar::params::{Actuator, ElectroHydraulicParams, VehicleParams};
use num_complex::Complex64;

fn thesis() -> VehicleParams {
    VehicleParams::thesis()
}

fn undamped() -> VehicleParams {
    let mut v = thesis();
    v.damper_front_ns_per_m = 0.0;
    v.damper_rear_ns_per_m = 0.0;
    v.tyre_damping_front_ns_per_m = 0.0;
    v.tyre_damping_rear_ns_per_m = 0.0;
    v
}

#[test]
fn passive_full_car_is_asymptotically_stable() {
    for kind in [ModelKind::Quarter, ModelKind::Half, ModelKind::Full] {
        let sys = build_model(&thesis(), kind, &Actuator::Ideal).unwrap();
        for p in sys.poles().unwrap() {
            assert!(p.re < -1e-3, "{kind:?}: pole {p} is not in the open left half-plane");
        }
    }
}

#[test]
fn undamped_poles_lie_on_the_imaginary_axis() {
    let sys = build_model(&undamped(), ModelKind::Full, &Actuator::Ideal).unwrap();
    let poles = sys.poles().unwrap();
    assert_eq!(poles.len(), 14);
    for p in poles {
        assert!(p.re.abs() <= 1e-9 * p.norm(), "pole {p} is off the imaginary axis");
        assert!(p.im.abs() > 1.0, "pole {p} should be oscillatory");
    }
}

#[test]
fn equal_road_height_lifts_the_car_without_rotation() {
    let sys = build_model(&thesis(), ModelKind::Full, &Actuator::Ideal).unwrap();
    let g = dc_gain(&sys);
    let h = 0.05;
    let all = ["road_fl", "road_fr", "road_rl", "road_rr"];
    let resp = |out: &str| -> f64 {
        let i = sys.output_index(out).unwrap();
        all.iter().map(|n| g[(i, sys.input_index(n).unwrap())] * h).sum()
    };
    assert!((resp("heave") - h).abs() < 1e-12);
    assert!(resp("pitch").abs() < 1e-12);
    assert!(resp("roll").abs() < 1e-12);
    for c in ["fl", "fr", "rl", "rr"] {
        assert!(resp(&format!("susp_defl_{c}")).abs() < 1e-12);
        assert!((resp(&format!("wheel_z_{c}")) - h).abs() < 1e-12);
    }
}

/// Static response to a constant force `f` at the front-left corner, derived
/// by hand. The body is rigid and nothing external acts on the car, so the
/// four suspension forces `s_i = -k_i d_i + u_i` on the body must be
/// self-equilibrated: `sum s = 0, sum x s = 0, sum y s = 0`. With the corner
/// positions `(a, +-t_f)`, `(-b, +-t_r)` that leaves the warp pattern
/// `s = alpha w`, `w = (1, -1, -t_f/t_r, t_f/t_r)`. Each tyre carries the
/// corner's reaction, so the wheel sits at `z_w = -s / k_t`, and the
/// deflections `d = (u - s)/k` must fit a rigid body, i.e. be orthogonal to
/// `w`: `alpha = (w . u/k) / (w . w (1/k + 1/k_t))`.
#[test]
fn constant_corner_force_gives_hand_derived_static_deflections() {
    let v = thesis();
    let sys = build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap();
    let g = dc_gain(&sys);
    let f = 1000.0;
    let (tf, tr) = (v.half_track_front_m, v.half_track_rear_m);
    let w = [1.0, -1.0, -tf / tr, tf / tr];
    let k = [v.spring_front_n_per_m, v.spring_front_n_per_m, v.spring_rear_n_per_m, v.spring_rear_n_per_m];
    let kt = [v.tyre_stiffness_front_n_per_m, v.tyre_stiffness_front_n_per_m, v.tyre_stiffness_rear_n_per_m, v.tyre_stiffness_rear_n_per_m];
    let u = [f, 0.0, 0.0, 0.0];
    let num: f64 = (0..4).map(|i| w[i] * u[i] / k[i]).sum();
    let den: f64 = (0..4).map(|i| w[i] * w[i] * (1.0 / k[i] + 1.0 / kt[i])).sum();
    let alpha = num / den;
    let col = sys.input_index("force_fl").unwrap();
    for (i, c) in ["fl", "fr", "rl", "rr"].iter().enumerate() {
        let s = alpha * w[i];
        let defl = (u[i] - s) / k[i];
        let wheel = -s / kt[i];
        let got_defl = g[(sys.output_index(&format!("susp_defl_{c}")).unwrap(), col)] * f;
        let got_wheel = g[(sys.output_index(&format!("wheel_z_{c}")).unwrap(), col)] * f;
        let got_tyre = g[(sys.output_index(&format!("tyre_force_{c}")).unwrap(), col)] * f;
        assert!((got_defl - defl).abs() < 1e-12, "{c}: deflection {got_defl} vs {defl}");
        assert!((got_wheel - wheel).abs() < 1e-12, "{c}: wheel {got_wheel} vs {wheel}");
        // Tyre load change: +s pushes the wheel down onto the road.
        assert!((got_tyre - s).abs() < 1e-8, "{c}: tyre force {got_tyre} vs {s}");
    }
    // Body points: deflection plus wheel height.
    let heave = g[(sys.output_index("heave").unwrap(), col)] * f;
    assert!(heave > 0.0, "pushing the body up at a corner lifts it");
}

#[test]
fn symmetric_car_on_symmetric_road_matches_half_car() {
    let full = build_model(&thesis(), ModelKind::Full, &Actuator::Ideal).unwrap();
    let half = build_model(&thesis(), ModelKind::Half, &Actuator::Ideal).unwrap();
    for f_hz in [0.1, 0.5, 1.0, 1.3, 2.0, 5.0, 9.0, 12.0, 30.0, 100.0] {
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        let gf = transfer_at(&full, s);
        let gh = transfer_at(&half, s);
        for (front, half_in) in [(("road_fl", "road_fr"), "road_fl"), (("road_rl", "road_rr"), "road_rl")] {
            let both = [(front.0, 1.0), (front.1, 1.0)];
            let roll = combo(&full, &gf, "roll", &both);
            let heave_f = combo(&full, &gf, "heave", &both);
            assert!(roll.norm() <= 1e-12 * heave_f.norm(), "roll {roll} at {f_hz} Hz");
            for out in ["heave", "pitch", "heave_accel", "pitch_accel", "susp_defl_fl", "tyre_force_rl"] {
                let a = combo(&full, &gf, out, &both);
                let b = combo(&half, &gh, out, &[(half_in, 1.0)]);
                assert!((a - b).norm() <= 1e-10 * b.norm().max(1e-300), "{out} from {half_in} at {f_hz} Hz: {a} vs {b}");
            }
        }
    }
    // Also in the time domain: an initial heave/pitch offset never excites roll.
    let mut x0 = vec![0.0; full.nx()];
    x0[0] = 0.02;
    x0[1] = 0.01;
    let roll_idx = full.state_index("roll").unwrap();
    rk4_free(&full.a, &x0, 1e-3, 3000, |_, x| assert_eq!(x[roll_idx], 0.0));
}

#[test]
fn quarter_car_frequencies_match_closed_form() {
    let v = undamped();
    let sys = build_model(&v, ModelKind::Quarter, &Actuator::Ideal).unwrap();
    let ms = v.sprung_mass_kg * v.cg_to_rear_axle_m / (2.0 * v.wheelbase_m());
    let (mu, k, kt) = (v.unsprung_mass_front_kg, v.spring_front_n_per_m, v.tyre_stiffness_front_n_per_m);
    // det(K - w^2 M) = 0: ms mu w^4 - (k mu + (k + kt) ms) w^2 + k kt = 0
    let (qa, qb, qc) = (ms * mu, -(k * mu + (k + kt) * ms), k * kt);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let w_lo = ((-qb - disc) / (2.0 * qa)).sqrt();
    let w_hi = ((-qb + disc) / (2.0 * qa)).sqrt();
    let m = modes(&sys, Some(&Layout::new(&v, ModelKind::Quarter).masses())).unwrap();
    assert_eq!(m.len(), 2);
    let tau = 2.0 * std::f64::consts::PI;
    assert!((m[0].natural_frequency_hz * tau - w_lo).abs() < 1e-9 * w_lo);
    assert!((m[1].natural_frequency_hz * tau - w_hi).abs() < 1e-9 * w_hi);
    assert_eq!(m[0].dominant_state, "heave");
    assert_eq!(m[1].dominant_state, "wheel_z_fl");
}

#[test]
fn front_bump_pitches_nose_up_and_left_bump_rolls_left_up() {
    let sys = build_model(&thesis(), ModelKind::Full, &Actuator::Ideal).unwrap();
    let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * 0.05);
    let g = transfer_at(&sys, s);
    let front = combo(&sys, &g, "pitch", &[("road_fl", 1.0), ("road_fr", 1.0)]);
    assert!(front.re < 0.0, "front bump must pitch nose up (negative), got {front}");
    let rear = combo(&sys, &g, "pitch", &[("road_rl", 1.0), ("road_rr", 1.0)]);
    assert!(rear.re > 0.0, "rear bump must pitch nose down (positive), got {rear}");
    let left = combo(&sys, &g, "roll", &[("road_fl", 1.0), ("road_rl", 1.0)]);
    assert!(left.re > 0.0, "left bump must roll left side up (positive), got {left}");
}

#[test]
fn undamped_free_response_conserves_energy() {
    let v = undamped();
    let layout = Layout::new(&v, ModelKind::Full);
    let mm = MechanicalMatrices::new(&layout);
    let sys = build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap();
    let mut x0 = vec![0.0; 14];
    x0[0] = 0.03; // heave
    x0[1] = -0.01; // pitch
    x0[2] = 0.02; // roll
    x0[3] = 0.01; // a wheel
    x0[9] = 0.1; // wheel velocity
    let e0 = mm.energy(&x0);
    let mut worst = 0.0f64;
    rk4_free(&sys.a, &x0, 2e-4, 20_000, |_, x| worst = worst.max((mm.energy(x) - e0).abs() / e0));
    assert!(worst < 1e-8, "energy drifted by {worst:e} (relative)");
    // The damped model must lose energy: the check can fail.
    let damped = build_model(&thesis(), ModelKind::Full, &Actuator::Ideal).unwrap();
    let mut last = e0;
    rk4_free(&damped.a, &x0, 2e-4, 5_000, |_, x| last = mm.energy(x));
    assert!(last < 0.5 * e0);
}

#[test]
fn tyre_damping_adds_road_rate_inputs() {
    let mut v = thesis();
    v.tyre_damping_front_ns_per_m = 100.0;
    let sys = build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap();
    assert_eq!(sys.nu(), 12);
    assert_eq!(sys.input_names[8], "road_rate_fl");
    let plain = build_model(&thesis(), ModelKind::Full, &Actuator::Ideal).unwrap();
    assert_eq!(plain.nu(), 8);
    // A road rate pushes the front wheel up through the tyre damper.
    let i = sys.state_index("wheel_vel_fl").unwrap();
    let j = sys.input_index("road_rate_fl").unwrap();
    assert!((sys.b[(i, j)] - 100.0 / v.unsprung_mass_front_kg).abs() < 1e-12);
}

#[test]
fn acceleration_outputs_have_force_feedthrough() {
    let v = thesis();
    let sys = build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap();
    let row = sys.output_index("heave_accel").unwrap();
    let col = sys.input_index("force_fl").unwrap();
    assert!((sys.d[(row, col)] - 1.0 / v.sprung_mass_kg).abs() < 1e-15);
    let row = sys.output_index("pitch_accel").unwrap();
    assert!((sys.d[(row, col)] + v.cg_to_front_axle_m / v.pitch_inertia_kgm2).abs() < 1e-15);
    let row = sys.output_index("roll_accel").unwrap();
    assert!((sys.d[(row, col)] - v.half_track_front_m / v.roll_inertia_kgm2).abs() < 1e-15);
}

#[test]
fn first_order_actuator_lags_with_its_bandwidth() {
    let bw = 7.0;
    let sys = build_model(&thesis(), ModelKind::Full, &Actuator::FirstOrder { bandwidth_hz: bw }).unwrap();
    assert_eq!(sys.nx(), 18);
    assert_eq!(sys.input_names[0], "cmd_fl");
    let g = transfer_at(&sys, Complex64::new(0.0, 2.0 * std::f64::consts::PI * bw));
    let f = g[(sys.output_index("actuator_force_fl").unwrap(), sys.input_index("cmd_fl").unwrap())];
    assert!((f.norm() - 0.5f64.sqrt()).abs() < 1e-12, "|F/cmd| at the bandwidth = {}", f.norm());
    assert!((f.arg() + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    // Accelerations no longer have feed-through from the command.
    let row = sys.output_index("heave_accel").unwrap();
    assert_eq!(sys.d[(row, 0)], 0.0);
    let dc = dc_gain(&sys);
    assert!((dc[(sys.output_index("actuator_force_rr").unwrap(), 3)] - 1.0).abs() < 1e-12);
}

#[test]
fn electro_hydraulic_actuator_couples_to_suspension_velocity() {
    let p = ElectroHydraulicParams::default();
    let sys = build_model(&thesis(), ModelKind::Full, &Actuator::ElectroHydraulic(p)).unwrap();
    assert_eq!(sys.nx(), 22);
    assert!(sys.poles().unwrap().iter().all(|z| z.re < 0.0), "EH plant must be stable");
    // dF/dt = beta (s - F) - alpha A^2 (body_vel - wheel_vel) at corner fl.
    let f = sys.state_index("actuator_force_fl").unwrap();
    let hv = sys.state_index("heave_rate").unwrap();
    let wv = sys.state_index("wheel_vel_fl").unwrap();
    let valve = sys.state_index("valve_fl").unwrap();
    let kh = 4.515e13 * 3.35e-4 * 3.35e-4;
    assert!((sys.a[(f, hv)] + kh).abs() < 1e-6 * kh);
    assert!((sys.a[(f, wv)] - kh).abs() < 1e-6 * kh);
    // beta_total = beta + alpha C_bp: the leakage across the piston and through the bypass.
    let beta_total = 1.0 + 4.515e13 * p.bypass_leakage_m3_per_s_pa;
    assert!((sys.a[(f, valve)] - beta_total).abs() < 1e-12 * beta_total);
    assert!((sys.a[(f, f)] + beta_total).abs() < 1e-12 * beta_total);
    assert!((sys.a[(valve, valve)] + 30.0).abs() < 1e-12);
    // At steady state (no motion) the force equals the command.
    let dc = dc_gain(&sys);
    let col = sys.input_index("cmd_fl").unwrap();
    assert!((dc[(sys.output_index("actuator_force_fl").unwrap(), col)] - 1.0).abs() < 1e-9);
    assert!(dc[(sys.output_index("actuator_force_fr").unwrap(), col)].abs() < 1e-9);
}

/// Damping ratios `-Re / |pole|` of the oscillatory poles (Im > 0), computed here.
fn damping_ratios(sys: &fullcar::lti::StateSpace) -> Vec<(f64, Complex64)> {
    sys.poles().unwrap().into_iter().filter(|p| p.im > 1e-9).map(|p| (-p.re / p.norm(), p)).collect()
}

#[test]
fn zero_command_electro_hydraulic_car_is_a_damped_passive_car() {
    let v = thesis();
    let p = ElectroHydraulicParams::default();
    let eh = build_model(&v, ModelKind::Full, &Actuator::ElectroHydraulic(p)).unwrap();
    // The bypass makes the zero-command actuator a damper A^2 / (C_tp + C_bp) = 2000 N s/m.
    let c_bp = 3.35e-4_f64.powi(2) / (1.0 / 4.515e13 + p.bypass_leakage_m3_per_s_pa);
    assert!((c_bp - 2000.0).abs() < 1.0, "{c_bp}");
    assert!((p.zero_command_damping_ns_per_m() - c_bp).abs() < 1e-9 * c_bp);
    // Every mode damped as a car's are (the locked cylinder had 0.0006).
    let zeta = damping_ratios(&eh);
    let lowest = zeta.iter().map(|z| z.0).fold(f64::INFINITY, f64::min);
    assert!(lowest > 0.1, "lowest damping ratio {lowest}: {zeta:?}");
    // Below the actuator's corner frequency (beta_total = 2531 rad/s) it is the
    // passive car with that damper added at each corner: the body and wheel modes match.
    let mut damped = v.clone();
    damped.damper_front_ns_per_m += c_bp;
    damped.damper_rear_ns_per_m += c_bp;
    let reference = build_model(&damped, ModelKind::Full, &Actuator::Ideal).unwrap().poles().unwrap();
    let eh_poles = eh.poles().unwrap();
    assert_eq!(reference.len(), 14);
    for r in &reference {
        let closest = eh_poles.iter().map(|q| (q - r).norm()).fold(f64::INFINITY, f64::min);
        // (Within 10 %: the overdamped wheel modes are real pairs just past
        // their split, where a small series compliance moves them most; the
        // oscillatory modes agree to 3 %.)
        let tol = if r.im.abs() > 1e-9 { 0.03 } else { 0.1 };
        assert!(closest < tol * r.norm(), "no EH pole near the damped passive car's {r}: {eh_poles:?}");
    }
    // Without the bypass the cylinder locks: the body rides on the tyres, nearly undamped.
    let locked = ElectroHydraulicParams { bypass_leakage_m3_per_s_pa: 0.0, ..p };
    let zl = damping_ratios(&build_model(&v, ModelKind::Full, &Actuator::ElectroHydraulic(locked)).unwrap());
    let lowest_locked = zl.iter().map(|z| z.0).fold(f64::INFINITY, f64::min);
    assert!(lowest_locked < 0.01, "locked cylinder: lowest damping ratio {lowest_locked}");
}
