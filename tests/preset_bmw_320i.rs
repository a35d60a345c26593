//! The `bmw-320i` preset (issue #23): the CommonRoad BMW 320i (vehicle 2,
//! Althoff & Würsching 2020, Table 6, after DOT HS 807 956 Table E-5).
//!
//! The references here are the source's own figures, written out in this
//! file: its US-unit values (the VDANL names of `parameters_vehicle2.m`)
//! converted with factors derived here from the definitions of the foot and
//! the pound, its SI Table 6 as printed (four digits), and closed-form
//! mechanics from them. None is taken from the code under test.

use fullcar::model::{build_model, modes, static_wheel_load_n, Layout, ModelKind};
use fullcar::params::{Actuator, VehicleOverrides, VehicleParams, VEHICLE_PRESETS};
use fullcar::scenario::{run_scenario, ScenarioSpec};
use std::path::Path;

/// 1 ft in m and 1 lbf in N, from their definitions (international foot;
/// avoirdupois pound 0.45359237 kg under standard gravity 9.80665 m/s^2).
const FT: f64 = 0.3048;
const LBF: f64 = 0.45359237 * 9.80665;
const G: f64 = 9.80665;

/// The source's US-unit figures for vehicle 2 (parameters_vehicle2.m).
struct Source;
impl Source {
    const MASS_SLUG: f64 = 74.91452;
    const SMASS_SLUG: f64 = 66.17221;
    const UMASSF_SLUG: f64 = 4.371153;
    const UMASSR_SLUG: f64 = 4.371153;
    const LENA_FT: f64 = 3.793293;
    const LENB_FT: f64 = 4.667707;
    const IXS_SLUG_FT2: f64 = 152.871;
    const IYS_SLUG_FT2: f64 = 1154.888;
    const KSF_LBF_PER_FT: f64 = 1675.0;
    const KSR_LBF_PER_FT: f64 = 1345.0;
    const KSDF_LBF_S_PER_FT: f64 = 122.3966;
    const KSDR_LBF_S_PER_FT: f64 = 112.9981;
    const TRWF_FT: f64 = 4.55;
    const TRWB_FT: f64 = 4.475;
    const KTSF_LBF_FT_PER_RAD: f64 = -5100.155;
    const KTSR_LBF_FT_PER_RAD: f64 = -1949.82;
    const TSPRINGR_LBF_PER_FT: f64 = 10842.89;
}

fn slug(x: f64) -> f64 {
    x * LBF / FT
}
fn per_ft(x: f64) -> f64 {
    x * LBF / FT
}
fn slug_ft2(x: f64) -> f64 {
    x * LBF * FT
}

fn close(got: f64, want: f64, rel: f64) -> bool {
    (got - want).abs() <= rel * want.abs()
}

fn preset() -> VehicleParams {
    VehicleParams::preset("bmw-320i").expect("bmw-320i preset")
}

#[test]
fn the_preset_loads_by_name_from_toml_and_validates() {
    assert!(VEHICLE_PRESETS.contains(&"bmw-320i"));
    let v = preset();
    v.validate().unwrap();
    assert_eq!(v, VehicleParams::bmw_320i());
    assert_eq!(VehicleParams::from_preset_or_file("bmw-320i").unwrap(), v);
    let o = VehicleOverrides::from_toml_str("preset = \"bmw-320i\"", "t").unwrap().resolve().unwrap();
    assert_eq!(o, v);
    // Overrides apply on top of it, as on the thesis car.
    let o = VehicleOverrides::from_toml_str("preset = \"bmw-320i\"\nroll_inertia_kgm2 = 250", "t").unwrap().resolve().unwrap();
    assert_eq!(o.roll_inertia_kgm2, 250.0);
    assert_eq!(o.sprung_mass_kg, v.sprung_mass_kg);
    // It is not the thesis car.
    assert_ne!(v.sprung_mass_kg, VehicleParams::thesis().sprung_mass_kg);
}

/// Every sourced value against the source's US-unit figure converted here
/// (1e-12) and against Table 6's SI print (within one unit of its last digit).
#[test]
fn every_sourced_value_is_the_source_figure_in_si() {
    let v = preset();
    // (ours, from the US figure, Table 6 printed value, its last digit's unit)
    let rows = [
        ("sprung_mass_kg", v.sprung_mass_kg, slug(Source::SMASS_SLUG), 0.965e3, 1.0),
        ("unsprung_mass_front_kg x 2", 2.0 * v.unsprung_mass_front_kg, slug(Source::UMASSF_SLUG), 63.79, 0.01),
        ("unsprung_mass_rear_kg x 2", 2.0 * v.unsprung_mass_rear_kg, slug(Source::UMASSR_SLUG), 63.79, 0.01),
        ("cg_to_front_axle_m", v.cg_to_front_axle_m, Source::LENA_FT * FT, 1.156, 0.001),
        ("cg_to_rear_axle_m", v.cg_to_rear_axle_m, Source::LENB_FT * FT, 1.422, 0.001),
        ("roll_inertia_kgm2", v.roll_inertia_kgm2, slug_ft2(Source::IXS_SLUG_FT2), 207.2, 0.1),
        ("pitch_inertia_kgm2", v.pitch_inertia_kgm2, slug_ft2(Source::IYS_SLUG_FT2), 1.565e3, 1.0),
        ("spring_front_n_per_m", v.spring_front_n_per_m, per_ft(Source::KSF_LBF_PER_FT), 2.445e4, 10.0),
        ("spring_rear_n_per_m", v.spring_rear_n_per_m, per_ft(Source::KSR_LBF_PER_FT), 1.963e4, 10.0),
        ("damper_front_ns_per_m", v.damper_front_ns_per_m, per_ft(Source::KSDF_LBF_S_PER_FT), 1.786e3, 1.0),
        ("damper_rear_ns_per_m", v.damper_rear_ns_per_m, per_ft(Source::KSDR_LBF_S_PER_FT), 1.649e3, 1.0),
        ("half_track_front_m x 2", 2.0 * v.half_track_front_m, Source::TRWF_FT * FT, 1.386, 0.001),
        ("half_track_rear_m x 2", 2.0 * v.half_track_rear_m, Source::TRWB_FT * FT, 1.364, 0.001),
        ("anti_roll_front_nm_per_rad", v.anti_roll_front_nm_per_rad, -slug_ft2(Source::KTSF_LBF_FT_PER_RAD), 0.69e4, 100.0),
        ("anti_roll_rear_nm_per_rad", v.anti_roll_rear_nm_per_rad, -slug_ft2(Source::KTSR_LBF_FT_PER_RAD), 2.643e3, 1.0),
        ("tyre_stiffness_front_n_per_m", v.tyre_stiffness_front_n_per_m, per_ft(Source::TSPRINGR_LBF_PER_FT), 1.582e5, 100.0),
        ("tyre_stiffness_rear_n_per_m", v.tyre_stiffness_rear_n_per_m, per_ft(Source::TSPRINGR_LBF_PER_FT), 1.582e5, 100.0),
    ];
    for (name, ours, from_us, table, unit) in rows {
        assert!(close(ours, from_us, 1e-12), "{name}: {ours} vs {from_us} from the US figure");
        assert!((ours - table).abs() <= unit, "{name}: {ours} vs Table 6 {table} (+-{unit})");
    }
    // The source's tyre has no damping; its dampers are linear (no curves).
    assert_eq!((v.tyre_damping_front_ns_per_m, v.tyre_damping_rear_ns_per_m), (0.0, 0.0));
    assert!(v.damper_curve_front.is_none() && v.damper_curve_rear.is_none());
    assert!(v.spring_curve_front.is_none() && v.spring_curve_rear.is_none());
}

/// The source's total mass (`MASS`, 1093 kg in Table 6) is the sprung mass
/// plus both axles' unsprung masses: our four wheels carry them in halves.
#[test]
fn total_mass_is_the_sources() {
    let v = preset();
    let total = v.sprung_mass_kg + 2.0 * (v.unsprung_mass_front_kg + v.unsprung_mass_rear_kg);
    assert!(close(total, slug(Source::MASS_SLUG), 1e-6), "{total} vs {}", slug(Source::MASS_SLUG));
    assert!((total - 1.093e3).abs() <= 1.0, "{total} vs Table 6 1093");
}

/// Static wheel loads from the mass distribution: the sprung weight split
/// by the lever rule (the source's static spring force `m_s g b / (2 (a +
/// b))` front, `m_s g a / (2 (a + b))` rear) plus each wheel's unsprung
/// weight; the four add up to the source's total weight.
#[test]
fn static_wheel_loads_and_weight_distribution() {
    let v = preset();
    let (ms, a, b) = (slug(Source::SMASS_SLUG), Source::LENA_FT * FT, Source::LENB_FT * FT);
    let front = ms * G * b / (2.0 * (a + b)) + slug(Source::UMASSF_SLUG) / 2.0 * G;
    let rear = ms * G * a / (2.0 * (a + b)) + slug(Source::UMASSR_SLUG) / 2.0 * G;
    assert!(close(static_wheel_load_n(&v, true), front, 1e-12), "{} vs {front}", static_wheel_load_n(&v, true));
    assert!(close(static_wheel_load_n(&v, false), rear, 1e-12), "{} vs {rear}", static_wheel_load_n(&v, false));
    let total = 2.0 * (static_wheel_load_n(&v, true) + static_wheel_load_n(&v, false));
    assert!(close(total, slug(Source::MASS_SLUG) * G, 1e-6));
    // Front share of the weight: 54.6 % (the sprung CG is ahead of mid-wheelbase).
    let front_share = 2.0 * static_wheel_load_n(&v, true) / total;
    let want = (ms * b / (a + b) + slug(Source::UMASSF_SLUG)) / slug(Source::MASS_SLUG);
    assert!(close(front_share, want, 1e-6) && (front_share - 0.5456).abs() < 1e-4, "{front_share} vs {want}");
}

/// The linear model carries the source's rates: heave and roll stiffness of
/// the body on fixed wheels (the roll one including both anti-roll bars:
/// `2 k_f t_f^2 + 2 k_r t_r^2 + K_arb_f + K_arb_r`), heave damping.
#[test]
fn the_linear_model_has_the_sources_heave_and_roll_rates() {
    let v = preset();
    let sys = build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap();
    let (z, zr) = (sys.state_index("heave").unwrap(), sys.state_index("heave_rate").unwrap());
    let (p, pr) = (sys.state_index("roll").unwrap(), sys.state_index("roll_rate").unwrap());
    let ms = slug(Source::SMASS_SLUG);
    let (kf, kr) = (per_ft(Source::KSF_LBF_PER_FT), per_ft(Source::KSR_LBF_PER_FT));
    let (cf, cr) = (per_ft(Source::KSDF_LBF_S_PER_FT), per_ft(Source::KSDR_LBF_S_PER_FT));
    let (tf, tr) = (Source::TRWF_FT * FT / 2.0, Source::TRWB_FT * FT / 2.0);
    let k_roll = 2.0 * kf * tf * tf + 2.0 * kr * tr * tr - slug_ft2(Source::KTSF_LBF_FT_PER_RAD) - slug_ft2(Source::KTSR_LBF_FT_PER_RAD);
    let ixs = slug_ft2(Source::IXS_SLUG_FT2);
    assert!(close(-sys.a[(zr, z)], 2.0 * (kf + kr) / ms, 1e-12), "{}", sys.a[(zr, z)]);
    assert!(close(-sys.a[(zr, zr)], 2.0 * (cf + cr) / ms, 1e-12), "{}", sys.a[(zr, zr)]);
    assert!(close(-sys.a[(pr, p)], k_roll / ixs, 1e-12), "{} vs {}", -sys.a[(pr, p)], k_roll / ixs);
    // The bars add 23 % to the springs' roll stiffness.
    let springs_only = 2.0 * kf * tf * tf + 2.0 * kr * tr * tr;
    assert!((k_roll / springs_only - 1.2289).abs() < 1e-3, "{}", k_roll / springs_only);
}

/// Ride and wheel-hop frequencies of the front corner (the quarter-car
/// model), undamped, against the closed-form two-mass result from the
/// source's figures: `m_s' m_u w^4 - (k m_u + (k + k_t) m_s') w^2 + k k_t = 0`
/// with `m_s' = m_s b / (2 (a + b))`.
#[test]
fn front_ride_and_wheel_hop_frequencies_are_the_closed_form() {
    let mut v = preset();
    v.damper_front_ns_per_m = 0.0;
    v.damper_rear_ns_per_m = 0.0;
    let sys = build_model(&v, ModelKind::Quarter, &Actuator::Ideal).unwrap();
    let m = modes(&sys, Some(&Layout::new(&v, ModelKind::Quarter).masses())).unwrap();
    let (a, b) = (Source::LENA_FT * FT, Source::LENB_FT * FT);
    let ms = slug(Source::SMASS_SLUG) * b / (2.0 * (a + b));
    let mu = slug(Source::UMASSF_SLUG) / 2.0;
    let (k, kt) = (per_ft(Source::KSF_LBF_PER_FT), per_ft(Source::TSPRINGR_LBF_PER_FT));
    let (qa, qb, qc) = (ms * mu, -(k * mu + (k + kt) * ms), k * kt);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let hz = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    let (ride, hop) = (hz((-qb - disc) / (2.0 * qa)), hz((-qb + disc) / (2.0 * qa)));
    assert_eq!(m.len(), 2);
    assert!(close(m[0].natural_frequency_hz, ride, 1e-9), "{} vs {ride}", m[0].natural_frequency_hz);
    assert!(close(m[1].natural_frequency_hz, hop, 1e-9), "{} vs {hop}", m[1].natural_frequency_hz);
    // A passenger car: 1.42 Hz ride, 12.06 Hz wheel hop at the front.
    assert!((ride - 1.4174).abs() < 1e-3 && (hop - 12.058).abs() < 1e-3, "{ride} {hop}");
}

fn bump_scenario(plant: &str, controller: &str, height_m: f64) -> fullcar::scenario::Scenario {
    let text = format!(
        "name = \"bmw\"\nplant = \"{plant}\"\n[vehicle]\npreset = \"bmw-320i\"\n[controller]\nkind = \"{controller}\"\n\
         [road]\nkind = \"bump\"\nheight_m = {height_m}\nstart_s = 0.2\nwidth_s = 0.2\nspeed_mps = 10.0\n[sim]\nduration_s = 1.5\n"
    );
    ScenarioSpec::from_toml_str(&text, "t").expect("toml").resolve(Path::new(".")).expect("scenario")
}

/// The nonlinear plant runs on the preset: a 15 cm bump drives it onto
/// its (assumed) bump stops, passive and with the LQR, and every metric is
/// finite; a small bump reaches no limit.
#[test]
fn a_nonlinear_run_on_the_preset_works() {
    for controller in ["passive", "lqr"] {
        let s = bump_scenario("nonlinear", controller, 0.15);
        assert_eq!(s.vehicle, VehicleParams::bmw_320i());
        let out = run_scenario(&s, None).unwrap();
        let m = &out.summary.metrics;
        for (group, values) in m {
            for (k, x) in values {
                assert!(x.is_finite(), "{controller}: {group}.{k} = {x}");
            }
        }
        assert!(m["overall"]["bump_stop_contact_s"] > 0.0, "{controller}: {:?}", m["overall"]);
        assert!(!m.contains_key("validity"));
    }
    let out = run_scenario(&bump_scenario("nonlinear", "passive", 0.01), None).unwrap();
    assert_eq!(out.summary.metrics["overall"]["bump_stop_contact_s"], 0.0);
    assert_eq!(out.summary.metrics["overall"]["airborne_s"], 0.0);
}

/// A scenario names a preset alone with `vehicle = "bmw-320i"` (shorthand
/// of `[vehicle] preset = "bmw-320i"`); a table keeps its own errors.
#[test]
fn a_scenario_names_the_preset_alone() {
    let resolve = |text: &str| ScenarioSpec::from_toml_str(text, "s.toml").and_then(|s| s.resolve(Path::new(".")));
    let road = "[road]\nkind = \"bump\"\nheight_m = 0.01\nwidth_s = 0.2\nspeed_mps = 10.0\n";
    let s = resolve(&format!("vehicle = \"bmw-320i\"\n{road}")).unwrap();
    assert_eq!(s.vehicle, VehicleParams::bmw_320i());
    let t = resolve(&format!("[vehicle]\npreset = \"bmw-320i\"\n{road}")).unwrap();
    assert_eq!(t.vehicle, s.vehicle);
    let e = resolve(&format!("vehicle = \"sports\"\n{road}")).unwrap_err().to_string();
    assert_eq!(e, "unknown vehicle preset 'sports' (expected one of: thesis, bmw-320i)");
    let e = resolve(&format!("vehicle = 3\n{road}")).unwrap_err().to_string();
    assert!(e.starts_with("s.toml:") && e.contains("expected a vehicle preset name or a [vehicle] table"), "{e}");
    let e = resolve(&format!("[vehicle]\npreset = \"bmw-320i\"\nsprung_mass = 900.0\n{road}")).unwrap_err().to_string();
    assert!(e.starts_with("s.toml:") && e.contains("unknown field `sprung_mass`"), "{e}");
}
