//! The nonlinear plant (issue #23): its linearisation is the linear model,
//! its elements act as their laws say, and the anti-roll bars are in both.

use fullcar::model::{build_model, Layout, MechanicalMatrices, ModelKind, NonlinearModel};
use fullcar::params::{Actuator, BumpStop, DamperCurve, ElectroHydraulicParams, SpringCurve, VehicleParams};

const KINDS: [ModelKind; 3] = [ModelKind::Quarter, ModelKind::Half, ModelKind::Full];

fn actuators() -> [Actuator; 3] {
    [Actuator::Ideal, Actuator::FirstOrder { bandwidth_hz: 8.0 }, Actuator::ElectroHydraulic(ElectroHydraulicParams::default())]
}

fn stops() -> BumpStop {
    BumpStop { compression_clearance_m: Some(0.06), rebound_clearance_m: None, stiffness_n_per_m: 2e5, cubic_n_per_m3: 5e8, damping_ns_per_m: 500.0, force_table: None }
}

/// Every element fitted: anti-roll bars, tyre damping (so road rates are
/// inputs), bump stops (not touched at equilibrium), a front spring curve
/// and a rear damper curve that are smooth through static (equal slopes
/// either side, then progressive / asymmetric further out).
fn rich() -> VehicleParams {
    let mut v = VehicleParams::thesis();
    v.anti_roll_front_nm_per_rad = 25_000.0;
    v.anti_roll_rear_nm_per_rad = 8_000.0;
    v.tyre_damping_front_ns_per_m = 150.0;
    v.tyre_damping_rear_ns_per_m = 120.0;
    v.bump_stop_front = Some(stops());
    v.bump_stop_rear = Some(BumpStop { compression_clearance_m: None, ..stops() });
    v.spring_curve_front = Some(SpringCurve { points: vec![[-0.1, -3000.0], [0.0, 0.0], [0.05, 1500.0], [0.1, 6000.0]] });
    v.damper_curve_rear = Some(DamperCurve {
        compression: vec![[0.0, 0.0], [0.2, 400.0], [1.0, 1200.0]],
        rebound: vec![[0.0, 0.0], [0.2, 400.0], [1.0, 3000.0]],
    });
    v.validate().expect("valid vehicle");
    v
}

/// Central differences of `rhs` at the equilibrium (written here: the
/// reference is the derivative's definition, not the library's matrices).
fn jacobians(nl: &NonlinearModel, h: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let (nx, nu) = (nl.nx(), nl.nu());
    let column = |perturb: &dyn Fn(&mut [f64], &mut [f64], f64)| -> Vec<f64> {
        let (mut xp, mut wp, mut xm, mut wm) = (vec![0.0; nx], vec![0.0; nu], vec![0.0; nx], vec![0.0; nu]);
        perturb(&mut xp, &mut wp, h);
        perturb(&mut xm, &mut wm, -h);
        let (mut fp, mut fm) = (vec![0.0; nx], vec![0.0; nx]);
        nl.rhs(&xp, &wp, &mut fp);
        nl.rhs(&xm, &wm, &mut fm);
        (0..nx).map(|i| (fp[i] - fm[i]) / (2.0 * h)).collect()
    };
    let a = (0..nx).map(|j| column(&|x: &mut [f64], _: &mut [f64], s| x[j] = s)).collect();
    let b = (0..nu).map(|j| column(&|_: &mut [f64], w: &mut [f64], s| w[j] = s)).collect();
    (a, b)
}

/// `|J - M| <= 1e-6 |M|` entry by entry, with a floor of 1e-12 of the largest entry.
fn assert_close(what: &str, cols: &[Vec<f64>], m: &fullcar::faer::Mat<f64>) {
    let scale = (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| (i, j))).map(|(i, j)| m[(i, j)].abs()).fold(0.0, f64::max);
    for (j, col) in cols.iter().enumerate() {
        for (i, v) in col.iter().enumerate() {
            let want = m[(i, j)];
            let tol = 1e-6 * want.abs() + 1e-12 * scale;
            assert!((v - want).abs() <= tol, "{what}[{i}, {j}]: finite differences {v}, linear model {want}");
        }
    }
}

#[test]
fn jacobian_of_the_nonlinear_rhs_is_the_linear_model() {
    for v in [VehicleParams::thesis(), rich()] {
        for kind in KINDS {
            for act in actuators() {
                let nl = NonlinearModel::new(&v, kind, &act).expect("nonlinear");
                let sys = build_model(&v, kind, &act).expect("linear");
                assert_eq!((nl.nx(), nl.nu()), (sys.nx(), sys.nu()), "{kind:?} {act:?}");
                let (ja, jb) = jacobians(&nl, 1e-6);
                assert_close(&format!("{kind:?} {act:?} A"), &ja, &sys.a);
                assert_close(&format!("{kind:?} {act:?} B"), &jb, &sys.b);
            }
        }
    }
}

#[test]
fn anti_roll_bars_add_their_roll_stiffness_and_nothing_else() {
    let plain = VehicleParams::thesis();
    let mut barred = plain.clone();
    barred.anti_roll_front_nm_per_rad = 25_000.0;
    barred.anti_roll_rear_nm_per_rad = 8_000.0;
    let k0 = MechanicalMatrices::new(&Layout::new(&plain, ModelKind::Full)).k;
    let k1 = MechanicalMatrices::new(&Layout::new(&barred, ModelKind::Full)).k;
    // The body's roll stiffness (wheels held) grows by the bars' roll
    // stiffnesses; heave and pitch do not feel a bar.
    let roll = 2;
    assert!((k1[(roll, roll)] - k0[(roll, roll)] - 33_000.0).abs() < 1e-6, "{}", k1[(roll, roll)] - k0[(roll, roll)]);
    for (i, j) in [(0, 0), (1, 1), (0, 1), (0, 2), (1, 2)] {
        assert_eq!(k1[(i, j)], k0[(i, j)], "K[{i}, {j}]");
    }
    // A wheel lifted alone (the other held) sees the bar's wheel rate k / (4 t^2).
    let t = plain.half_track_front_m;
    assert!((k1[(3, 3)] - k0[(3, 3)] - 25_000.0 / (4.0 * t * t)).abs() < 1e-6);
    assert!((k1[(3, 4)] - k0[(3, 4)] + 25_000.0 / (4.0 * t * t)).abs() < 1e-6);
    // Default: no bar, the model of old (quarter and half cars never have one).
    assert_eq!(plain.anti_roll_front_nm_per_rad, 0.0);
    for kind in [ModelKind::Quarter, ModelKind::Half] {
        assert_eq!(build_model(&plain, kind, &Actuator::Ideal).unwrap().a, build_model(&barred, kind, &Actuator::Ideal).unwrap().a);
    }
}

/// Wheel force of the quarter car at a pure suspension deflection
/// (body displaced by `z`, wheel held): `m_u z_w'' = -f`, so the spring,
/// damper and stop forces can be read from the rhs.
fn suspension_force(v: &VehicleParams, z_body_m: f64, v_body_mps: f64) -> f64 {
    let nl = NonlinearModel::new(v, ModelKind::Quarter, &Actuator::Ideal).unwrap();
    let mut x = vec![0.0; nl.nx()];
    x[0] = z_body_m;
    x[2] = v_body_mps;
    let mut dx = vec![0.0; nl.nx()];
    nl.rhs(&x, &vec![0.0; nl.nu()], &mut dx);
    -dx[3] * v.unsprung_mass_front_kg
}

#[test]
fn bump_stops_act_beyond_their_clearances_with_their_law() {
    let mut v = VehicleParams::thesis();
    v.damper_front_ns_per_m = 0.0;
    v.bump_stop_front = Some(stops());
    let (k, ks) = (2e5, v.spring_front_n_per_m);
    // Within the clearance: the spring alone (force on the body, up = -k_s d).
    assert!((suspension_force(&v, -0.05, 0.0) - ks * 0.05).abs() < 1e-9);
    // 1 cm into the compression stop (clearance 6 cm), moving further in at 0.5 m/s.
    let (delta, rate) = (0.01_f64, 0.5);
    let want = ks * 0.07 + k * delta + 5e8 * delta.powi(3) + 500.0 * rate;
    assert!((suspension_force(&v, -0.07, -rate) - want).abs() < 1e-6, "{} vs {want}", suspension_force(&v, -0.07, -rate));
    // Rebound clearance defaults to rattle_space_m (0.08): 1 cm beyond it.
    let want = -ks * 0.09 - (k * delta + 5e8 * delta.powi(3));
    assert!((suspension_force(&v, 0.09, 0.0) - want).abs() < 1e-6);
    // Leaving the stop faster than it relaxes: it lets go (never pulls).
    assert!((suspension_force(&v, -0.061, 10.0) - ks * 0.061).abs() < 1e-6);
}

#[test]
fn a_tyre_never_pulls_the_wheel_down_unless_lift_off_is_off() {
    let v = VehicleParams::thesis();
    let nl = NonlinearModel::new(&v, ModelKind::Quarter, &Actuator::Ideal).unwrap();
    let g = 9.80665;
    let static_load = g * (v.sprung_mass_kg * v.cg_to_rear_axle_m / (2.0 * v.wheelbase_m()) + v.unsprung_mass_front_kg);
    assert!((nl.static_tyre_load_n(0) - static_load).abs() < 1e-9);
    // The wheel 10 cm above the road and the body with it (the suspension
    // at static): the tyre carries nothing, so the wheel feels its weight
    // and the spring's static force, m_u z_w'' = -m_u g - F_s0 = -F_t0; the
    // body stays supported by the spring.
    let mut x = vec![0.0; nl.nx()];
    x[0] = 0.1;
    x[1] = 0.1;
    let mut dx = vec![0.0; nl.nx()];
    nl.rhs(&x, &[0.0, 0.0], &mut dx);
    assert!((dx[3] + static_load / v.unsprung_mass_front_kg).abs() < 1e-9, "{}", dx[3]);
    assert_eq!(dx[2], 0.0, "the body keeps its static support from the spring");
    let mut bilateral = v.clone();
    bilateral.tyre_lift_off = false;
    let nl = NonlinearModel::new(&bilateral, ModelKind::Quarter, &Actuator::Ideal).unwrap();
    nl.rhs(&x, &[0.0, 0.0], &mut dx);
    let kt = v.tyre_stiffness_front_n_per_m;
    assert!((dx[3] + kt * 0.1 / v.unsprung_mass_front_kg).abs() < 1e-9);
}

#[test]
fn curves_replace_the_linear_rates_and_shape_the_force() {
    let mut v = VehicleParams::thesis();
    // (Without the preset's stops: the curves alone, far out too.)
    v.bump_stop_front = None;
    v.damper_front_ns_per_m = 0.0;
    v.damper_curve_front = Some(DamperCurve { compression: vec![[0.0, 0.0], [0.1, 100.0], [0.5, 300.0]], rebound: vec![[0.0, 0.0], [0.1, 300.0], [0.5, 900.0]] });
    // The linear model's coefficient: the mean first slope (1000 and 3000).
    assert_eq!(v.damper_rate_ns_per_m(true), 2000.0);
    assert_eq!(Layout::new(&v, ModelKind::Quarter).corners[0].damper_ns_per_m, 2000.0);
    let spring_only = |z: f64| v.spring_front_n_per_m * -z;
    // Compression at 0.3 m/s (body moving down): 200 N up; beyond the table
    // (1 m/s): extrapolated with the last slope (500 N s/m): 550 N.
    assert!((suspension_force(&v, 0.0, -0.3) - 200.0).abs() < 1e-9);
    assert!((suspension_force(&v, 0.0, -1.0) - 550.0).abs() < 1e-9);
    // Rebound at 0.3 m/s: 600 N down.
    assert!((suspension_force(&v, 0.0, 0.3) + 600.0).abs() < 1e-9);
    assert!((suspension_force(&v, 0.01, 0.0) - spring_only(0.01)).abs() < 1e-9);
    // A spring curve: force change from static against compression.
    v.spring_curve_front = Some(SpringCurve { points: vec![[-0.1, -2000.0], [0.0, 0.0], [0.1, 3000.0], [0.2, 9000.0]] });
    assert_eq!(v.spring_rate_n_per_m(true), 25_000.0);
    assert!((suspension_force(&v, -0.15, 0.0) - 6000.0).abs() < 1e-9);
    assert!((suspension_force(&v, 0.05, 0.0) + 1000.0).abs() < 1e-9);
    assert!((suspension_force(&v, 0.3, 0.0) + 6000.0).abs() < 1e-9);
}

/// Every new vehicle field with a bad value: one error naming the field and the value.
#[test]
fn bad_element_values_are_one_clear_error() {
    use fullcar::params::VehicleOverrides;
    let err = |toml: &str| VehicleOverrides::from_toml_str(toml, "v.toml").and_then(|o| o.resolve()).unwrap_err().to_string();
    let stop = |field: &str, value: &str| err(&format!("[bump_stop_rear]\nstiffness_n_per_m = 1e5\n{field} = {value}\n"));
    assert_eq!(err("anti_roll_front_nm_per_rad = -1"), "vehicle.anti_roll_front_nm_per_rad must be >= 0, got -1");
    assert_eq!(err("anti_roll_rear_nm_per_rad = nan"), "vehicle.anti_roll_rear_nm_per_rad must be finite, got NaN");
    for field in ["compression_clearance_m", "rebound_clearance_m"] {
        assert_eq!(stop(field, "nan"), format!("vehicle.bump_stop_rear.{field} must be finite, got NaN"));
        assert_eq!(stop(field, "0.0"), format!("vehicle.bump_stop_rear.{field} must be > 0, got 0"));
    }
    for field in ["cubic_n_per_m3", "damping_ns_per_m"] {
        assert_eq!(stop(field, "-2"), format!("vehicle.bump_stop_rear.{field} must be >= 0, got -2"));
        assert_eq!(stop(field, "inf"), format!("vehicle.bump_stop_rear.{field} must be finite, got inf"));
    }
    assert_eq!(err("[bump_stop_front]\nstiffness_n_per_m = -5\n"), "vehicle.bump_stop_front.stiffness_n_per_m must be >= 0, got -5");
    assert!(err("[bump_stop_front]\ndamping_ns_per_m = 5\n").starts_with("vehicle.bump_stop_front.stiffness_n_per_m must be > 0 when cubic_n_per_m3 is 0"));
    assert!(err("[bump_stop_front]\nstifness_n_per_m = 5\n").contains("unknown field `stifness_n_per_m`"));
    let damper = |c: &str, r: &str| err(&format!("[damper_curve_front]\ncompression = {c}\nrebound = {r}\n"));
    let good = "[[0.0, 0.0], [0.5, 900.0]]";
    assert_eq!(damper("[[0.0, 0.0], [0.5, nan]]", good), "vehicle.damper_curve_front.compression[1] force_n must be finite, got NaN");
    assert_eq!(damper(good, "[[0.0, 0.0], [0.5, 900.0], [0.4, 1000.0]]"), "vehicle.damper_curve_front.rebound[2] speed_mps must increase (previous 0.5), got 0.4");
    assert_eq!(damper(good, "[[0.0, 0.0], [0.5, 900.0], [1.0, 800.0]]"), "vehicle.damper_curve_front.rebound[2] force_n must not decrease (previous 900), got 800");
    assert_eq!(damper("[[0.1, 0.0], [0.5, 900.0]]", good), "vehicle.damper_curve_front.compression[0] speed_mps must be 0 (the curve starts at (0, 0)), got 0.1");
    assert_eq!(damper(good, "[[0.0, 0.0]]"), "vehicle.damper_curve_front.rebound must have at least 2 points, count, got 1");
    let spring = |p: &str| err(&format!("[spring_curve_rear]\npoints = {p}\n"));
    assert_eq!(spring("[[-0.1, -1000.0], [0.0, 0.0], [0.1, -50.0]]"), "vehicle.spring_curve_rear.points[2] force_n must increase (previous 0), got -50");
    assert!(spring("[[-0.1, -1000.0], [0.1, 1000.0]]").contains("(0, 0) must be a point"));
    assert!(spring("[[0.0, 0.0], [0.1, 1000.0]]").contains("must have points on both sides of 0"));
    assert_eq!(spring("[[-0.1, -1000.0], [0.0, 10.0], [0.1, 1000.0]]"), "vehicle.spring_curve_rear.points[1] force_n must be 0 at compression_m = 0 (the curve passes through zero), got 10");
    assert!(err("tyre_lift_off = 1").contains("tyre_lift_off"));
}

/// A stop given as a force-deflection table: the force at a few
/// penetrations, by hand from the table's points (linear between them,
/// the last slope beyond), plus the contact damping.
#[test]
fn bump_stop_tables_give_their_points_forces() {
    let mut v = VehicleParams::thesis();
    v.damper_front_ns_per_m = 0.0;
    // 1 kN at 1 cm, 4 kN at 2 cm (300 kN/m after); clearance 6 cm; 400 N s/m.
    let table = vec![[0.0, 0.0], [0.01, 1000.0], [0.02, 4000.0]];
    v.bump_stop_front = Some(BumpStop { stiffness_n_per_m: 0.0, cubic_n_per_m3: 0.0, damping_ns_per_m: 400.0, force_table: Some(table), ..stops() });
    v.validate().expect("valid");
    let ks = v.spring_front_n_per_m;
    let stop_at = |delta_m: f64, rate_mps: f64| suspension_force(&v, -(0.06 + delta_m), -rate_mps) - ks * (0.06 + delta_m);
    for (delta, rate, want) in [(0.005, 0.0, 500.0), (0.015, 0.0, 2500.0), (0.03, 0.0, 7000.0), (0.01, 0.5, 1200.0), (0.02, -0.1, 3960.0)] {
        assert!((stop_at(delta, rate) - want).abs() < 1e-6, "{delta} m at {rate} m/s: {} vs {want}", stop_at(delta, rate));
    }
    // Rebound (clearance rattle_space_m = 0.08): the same law, pulling the body down.
    assert!((suspension_force(&v, 0.095, 0.0) + ks * 0.095 + 2500.0).abs() < 1e-6);
    // Separating faster than it relaxes: 500 N - 400 * 2 < 0, it lets go.
    assert!(stop_at(0.005, -2.0).abs() < 1e-6);
    // The tangent the RK4 check takes: the steepest segment.
    assert_eq!(v.bump_stop_front.as_ref().unwrap().tangent_n_per_m(0.0), 300_000.0);
}

/// Every bad table is one error naming the field, the index and the value.
#[test]
fn bad_bump_stop_tables_are_one_clear_error() {
    use fullcar::params::VehicleOverrides;
    let err = |t: &str| VehicleOverrides::from_toml_str(&format!("[bump_stop_front]\nforce_table = {t}\n"), "v.toml").and_then(|o| o.resolve()).unwrap_err().to_string();
    let f = "vehicle.bump_stop_front.force_table";
    assert_eq!(err("[[0.0, 0.0], [0.01, 1000.0], [0.02, 900.0]]"), format!("{f}[2] force_n must not decrease (previous 1000), got 900"));
    assert_eq!(err("[[0.0, 0.0], [0.01, 1000.0], [0.01, 2000.0]]"), format!("{f}[2] penetration_m must increase (previous 0.01), got 0.01"));
    assert_eq!(err("[[0.005, 0.0], [0.01, 1000.0]]"), format!("{f}[0] penetration_m must be 0 (the curve starts at (0, 0)), got 0.005"));
    assert_eq!(err("[[0.0, 50.0], [0.01, 1000.0]]"), format!("{f}[0] force_n must be 0 (the curve starts at (0, 0)), got 50"));
    assert_eq!(err("[[0.0, 0.0], [0.01, nan]]"), format!("{f}[1] force_n must be finite, got NaN"));
    assert_eq!(err("[[0.0, 0.0]]"), format!("{f} must have at least 2 points, count, got 1"));
    assert_eq!(err("[[0.0, 0.0], [0.01, 0.0]]"), format!("{f}[1] force_n must be > 0 somewhere (the branch is all zero), got 0"));
    // A segment so steep its slope overflows: an infinite stiffness.
    assert_eq!(err("[[0.0, 0.0], [1e-310, 1e10]]"), format!("{f}[1] penetration_m is too close to the previous point 0 for the force step 10000000000 (the slope overflows), got 1e-310"));
    // A table replaces the polynomial: not both.
    let both = VehicleOverrides::from_toml_str("[bump_stop_front]\nstiffness_n_per_m = 1e5\nforce_table = [[0.0, 0.0], [0.01, 1000.0]]\n", "v.toml").unwrap().resolve().unwrap_err().to_string();
    assert_eq!(both, "vehicle.bump_stop_front.stiffness_n_per_m must be 0 (left out) with force_table (the table replaces the polynomial), got 100000");
}

/// `bump_stop_front = false` switches the preset's stops off (the rear
/// keeps its own); left out, the preset's stay; `true` is refused; a
/// scenario table can switch off a vehicle file's stop.
#[test]
fn a_preset_s_bump_stops_can_be_switched_off() {
    use fullcar::params::{BumpStopSetting, VehicleOverrides};
    let resolve = |t: &str| VehicleOverrides::from_toml_str(t, "v.toml").and_then(|o| o.resolve());
    let off = resolve("bump_stop_front = false\n").unwrap();
    assert_eq!(off.bump_stop_front, None);
    assert_eq!(off.bump_stop_rear, Some(VehicleParams::default_bump_stop()));
    assert_eq!(resolve("").unwrap().bump_stop_front, Some(VehicleParams::default_bump_stop()));
    let e = resolve("bump_stop_rear = true\n").unwrap_err().to_string();
    assert!(e.contains("true names no stop"), "{e}");
    assert!(resolve("bump_stop_rear = 3\n").unwrap_err().to_string().contains("a bump-stop table, or false"));
    // A typo inside a stop's table still names the field.
    assert!(resolve("bump_stop_front = { stifness_n_per_m = 5.0 }\n").unwrap_err().to_string().contains("unknown field `stifness_n_per_m`"));
    // Over a file's stop, the later table wins (as every field does).
    let mut file = VehicleOverrides::from_toml_str("[bump_stop_front]\nstiffness_n_per_m = 1e5\n", "f.toml").unwrap();
    file.merge_from(&VehicleOverrides::from_toml_str("bump_stop_front = false\n", "s.toml").unwrap());
    assert_eq!(file.bump_stop_front, Some(BumpStopSetting::Off));
    assert_eq!(file.resolve().unwrap().bump_stop_front, None);
    // And it goes back to TOML as it came (scenario metadata, sweeps).
    let text = toml::to_string(&file).unwrap();
    assert!(text.contains("bump_stop_front = false"), "{text}");
    assert_eq!(VehicleOverrides::from_toml_str(&text, "again").unwrap(), file);
}

/// The anti-roll bar given as its wheel rate `k_w` (the force per metre at
/// one wheel while the other is held). The reference is derived here,
/// without the library's roll stiffness: on a twisted road (front left
/// `+r`, front right `-r`, rear flat) the car settles in a pure roll `phi`
/// (no heave or pitch, by symmetry). A front corner then is its spring and
/// the bar in roll (`d_r = -d_l`, so the bar adds `2 k_w`) in series with
/// its tyre, carrying `F_f = K_f (r - t_f phi)` up at `y = +t_f` (and the
/// opposite at `-t_f`), `K = (k_s + 2 k_w) k_t / (k_s + 2 k_w + k_t)`; a
/// rear corner carries `-K_r t_r phi`. The moments about the roll axis
/// balance: `2 t_f K_f (r - t_f phi) = 2 t_r^2 K_r phi`.
#[test]
fn anti_roll_wheel_rate_gives_the_hand_derived_static_roll() {
    use fullcar::faer::linalg::solvers::Solve;
    use fullcar::params::VehicleOverrides;
    let roll_on_twisted_road = |v: &VehicleParams, r: f64| {
        let sys = build_model(v, ModelKind::Full, &Actuator::Ideal).unwrap();
        let mut w = fullcar::faer::Mat::<f64>::zeros(sys.nu(), 1);
        w[(sys.input_names.iter().position(|s| s == "road_fl").unwrap(), 0)] = r;
        w[(sys.input_names.iter().position(|s| s == "road_fr").unwrap(), 0)] = -r;
        // The static response: A x + B w = 0.
        let x = sys.a.full_piv_lu().solve(&-(&sys.b * &w));
        let at = |name: &str| x[(sys.state_index(name).unwrap(), 0)];
        assert!(at("heave").abs() < 1e-12 && at("pitch").abs() < 1e-12);
        at("roll")
    };
    let r = 0.01;
    let no_bar = roll_on_twisted_road(&VehicleParams::thesis(), r);
    for (kw_f, kw_r) in [(40_000.0, 0.0), (0.0, 15_000.0), (40_000.0, 15_000.0)] {
        let v = VehicleOverrides::from_toml_str(&format!("anti_roll_front_wheel_rate_n_per_m = {kw_f}\nanti_roll_rear_wheel_rate_n_per_m = {kw_r}\n"), "v.toml").unwrap().resolve().unwrap();
        let (tf, tr) = (v.half_track_front_m, v.half_track_rear_m);
        let series = |k: f64, kt: f64| k * kt / (k + kt);
        let kf = series(v.spring_front_n_per_m + 2.0 * kw_f, v.tyre_stiffness_front_n_per_m);
        let kr = series(v.spring_rear_n_per_m + 2.0 * kw_r, v.tyre_stiffness_rear_n_per_m);
        let phi_hand = tf * kf * r / (tf * tf * kf + tr * tr * kr);
        let phi = roll_on_twisted_road(&v, r);
        assert!((phi - phi_hand).abs() < 1e-9 * phi_hand.abs(), "{kw_f} {kw_r}: roll {phi} rad, by hand {phi_hand} rad");
        // The bar shows (a wrong conversion factor would too).
        assert!((phi - no_bar).abs() > 0.01 * phi.abs(), "{kw_f} {kw_r}: {phi} vs {no_bar} without bars");
        // The two forms are one bar: K = k_w (2 t)^2 (to rounding).
        assert!((v.anti_roll_front_nm_per_rad - kw_f * 4.0 * tf * tf).abs() <= 1e-12 * v.anti_roll_front_nm_per_rad);
        assert!((v.anti_roll_rear_nm_per_rad - kw_r * 4.0 * tr * tr).abs() <= 1e-12 * v.anti_roll_rear_nm_per_rad);
    }
}

/// The two forms of one bar exclude each other in one table; over a file
/// the later form wins; a bad wheel rate names itself.
#[test]
fn anti_roll_forms_are_mutually_exclusive() {
    use fullcar::params::VehicleOverrides;
    let o = |t: &str| VehicleOverrides::from_toml_str(t, "v.toml").unwrap();
    let e = o("anti_roll_front_nm_per_rad = 2e4\nanti_roll_front_wheel_rate_n_per_m = 3e4\n").resolve().unwrap_err().to_string();
    assert_eq!(e, "vehicle.anti_roll_front_wheel_rate_n_per_m is the same bar as anti_roll_front_nm_per_rad: give one of the two");
    assert_eq!(o("anti_roll_rear_wheel_rate_n_per_m = -1\n").resolve().unwrap_err().to_string(), "vehicle.anti_roll_rear_wheel_rate_n_per_m must be >= 0, got -1");
    assert_eq!(o("anti_roll_rear_wheel_rate_n_per_m = nan\n").resolve().unwrap_err().to_string(), "vehicle.anti_roll_rear_wheel_rate_n_per_m must be finite, got NaN");
    let mut file = o("anti_roll_front_nm_per_rad = 2e4\n");
    file.merge_from(&o("anti_roll_front_wheel_rate_n_per_m = 1e4\n"));
    let t = VehicleParams::thesis().half_track_front_m;
    assert!((file.resolve().unwrap().anti_roll_front_nm_per_rad - 1e4 * 4.0 * t * t).abs() < 1e-9);
    let mut file = o("anti_roll_front_wheel_rate_n_per_m = 1e4\n");
    file.merge_from(&o("anti_roll_front_nm_per_rad = 2e4\n"));
    assert_eq!(file.resolve().unwrap().anti_roll_front_nm_per_rad, 2e4);
    // The conversion takes the track given beside it.
    let v = o("half_track_front_m = 0.8\nanti_roll_front_wheel_rate_n_per_m = 1e4\n").resolve().unwrap();
    assert!((v.anti_roll_front_nm_per_rad - 1e4 * 1.6 * 1.6).abs() < 1e-9);
}
