//! Every validation rule of the parameters has a test of its error message.

use fullcar::params::{ActuatorSpec, VehicleOverrides, VehicleParams};

fn err_of(toml: &str) -> String {
    match VehicleOverrides::from_toml_str(toml, "vehicle.toml").and_then(|o| o.resolve()) {
        Ok(v) => panic!("accepted invalid vehicle: {v:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn thesis_preset_is_table_5_1() {
    let v = VehicleParams::thesis();
    assert_eq!(v.sprung_mass_kg, 1136.0);
    assert_eq!(v.unsprung_mass_front_kg, 63.0);
    assert_eq!(v.unsprung_mass_rear_kg, 60.0);
    assert_eq!(v.pitch_inertia_kgm2, 2400.0);
    assert_eq!(v.roll_inertia_kgm2, 400.0);
    assert_eq!(v.spring_front_n_per_m, 36297.0);
    assert_eq!(v.spring_rear_n_per_m, 19620.0);
    assert_eq!(v.damper_front_ns_per_m, 3924.0);
    assert_eq!(v.damper_rear_ns_per_m, 2943.0);
    assert_eq!(v.tyre_stiffness_front_n_per_m, 182470.0);
    assert_eq!(v.tyre_stiffness_rear_n_per_m, 182470.0);
    assert_eq!(v.tyre_damping_front_ns_per_m, 0.0);
    assert_eq!(v.cg_to_front_axle_m, 1.15);
    assert_eq!(v.cg_to_rear_axle_m, 1.65);
    assert_eq!(v.half_track_front_m, 0.505);
    assert_eq!(v.half_track_rear_m, 0.55);
}

#[test]
fn positive_fields_reject_negative_and_zero() {
    assert_eq!(err_of("sprung_mass_kg = -5"), "vehicle.sprung_mass_kg must be > 0, got -5");
    assert_eq!(err_of("pitch_inertia_kgm2 = 0.0"), "vehicle.pitch_inertia_kgm2 must be > 0, got 0");
    assert_eq!(err_of("spring_rear_n_per_m = -1.5"), "vehicle.spring_rear_n_per_m must be > 0, got -1.5");
    assert_eq!(err_of("half_track_front_m = 0"), "vehicle.half_track_front_m must be > 0, got 0");
    assert_eq!(err_of("tyre_stiffness_rear_n_per_m = -2"), "vehicle.tyre_stiffness_rear_n_per_m must be > 0, got -2");
}

#[test]
fn every_positive_field_is_checked() {
    let v = VehicleParams::thesis();
    for (name, _) in v.fields() {
        // (Damping and anti-roll bars may be zero: none fitted.)
        let is_damping = name.contains("damp") || name.starts_with("anti_roll");
        let msg = err_of(&format!("{name} = -1"));
        let rule = if is_damping { ">= 0" } else { "> 0" };
        assert_eq!(msg, format!("vehicle.{name} must be {rule}, got -1"));
        if !is_damping {
            assert!(err_of(&format!("{name} = 0")).contains("must be > 0"));
        }
    }
}

#[test]
fn damping_may_be_zero_but_not_negative() {
    let v = VehicleOverrides::from_toml_str("damper_front_ns_per_m = 0.0\ntyre_damping_rear_ns_per_m = 10", "t")
        .unwrap()
        .resolve()
        .unwrap();
    assert_eq!(v.damper_front_ns_per_m, 0.0);
    assert_eq!(v.tyre_damping_rear_ns_per_m, 10.0);
    assert_eq!(err_of("damper_rear_ns_per_m = -3"), "vehicle.damper_rear_ns_per_m must be >= 0, got -3");
}

#[test]
fn non_finite_values_are_rejected() {
    assert_eq!(err_of("sprung_mass_kg = nan"), "vehicle.sprung_mass_kg must be finite, got NaN");
    assert_eq!(err_of("damper_front_ns_per_m = inf"), "vehicle.damper_front_ns_per_m must be finite, got inf");
    assert_eq!(err_of("roll_inertia_kgm2 = -inf"), "vehicle.roll_inertia_kgm2 must be finite, got -inf");
}

#[test]
fn unknown_keys_and_presets_are_errors() {
    let msg = err_of("sprung_mass = 1000");
    assert!(msg.starts_with("vehicle.toml:"), "{msg}");
    assert!(msg.contains("unknown field `sprung_mass`"), "{msg}");
    let msg = err_of("preset = \"sports\"");
    assert_eq!(msg, "unknown vehicle preset 'sports' (expected one of: thesis, bmw-320i)");
    let msg = err_of("sprung_mass_kg = \"heavy\"");
    assert!(msg.contains("sprung_mass_kg") || msg.contains("invalid type"), "{msg}");
}

#[test]
fn overrides_apply_on_top_of_the_preset() {
    let v = VehicleOverrides::from_toml_str("preset = \"thesis\"\nroll_inertia_kgm2 = 450", "t").unwrap().resolve().unwrap();
    assert_eq!(v.roll_inertia_kgm2, 450.0);
    assert_eq!(v.sprung_mass_kg, 1136.0);
}

#[test]
fn vehicle_file_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("fullcar-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("car.toml");
    std::fs::write(&p, "sprung_mass_kg = 900\n").unwrap();
    assert_eq!(VehicleParams::from_preset_or_file(p.to_str().unwrap()).unwrap().sprung_mass_kg, 900.0);
    std::fs::write(&p, "sprung_mass_kg = = 900\n").unwrap();
    let msg = VehicleParams::from_preset_or_file(p.to_str().unwrap()).unwrap_err().to_string();
    assert!(msg.contains("car.toml") && msg.contains("line 1"), "{msg}");
    let missing = dir.join("missing.toml");
    let msg = VehicleParams::from_preset_or_file(missing.to_str().unwrap()).unwrap_err().to_string();
    assert!(msg.contains("missing.toml"), "{msg}");
    std::fs::remove_dir_all(&dir).ok();
}

fn act_err(toml: &str) -> String {
    let spec: ActuatorSpec = fullcar::params::parse_toml(toml, "actuator").unwrap_or_else(|e| panic!("{e}"));
    spec.resolve().unwrap_err().to_string()
}

#[test]
fn actuator_rules() {
    assert_eq!(act_err("model = \"first_order\"\nbandwidth_hz = 0"), "actuator.bandwidth_hz must be > 0, got 0");
    assert_eq!(act_err("model = \"first_order\"\nbandwidth_hz = nan"), "actuator.bandwidth_hz must be finite, got NaN");
    assert_eq!(
        act_err("model = \"electro_hydraulic\"\npiston_area_m2 = -1e-4"),
        "actuator.piston_area_m2 must be > 0, got -0.0001"
    );
    assert_eq!(
        act_err("model = \"electro_hydraulic\"\nvalve_time_constant_s = 0"),
        "actuator.valve_time_constant_s must be > 0, got 0"
    );
    assert_eq!(
        act_err("model = \"ideal\"\nbandwidth_hz = 5"),
        "actuator.bandwidth_hz is not a parameter of the ideal actuator"
    );
    assert_eq!(
        act_err("model = \"first_order\"\ngamma = 5"),
        "actuator.gamma is not a parameter of the first_order actuator"
    );
    assert_eq!(
        act_err("model = \"hydraulic\""),
        "unknown actuator model 'hydraulic' (expected one of: ideal, first_order, electro_hydraulic)"
    );
    let bad: Result<ActuatorSpec, _> = fullcar::params::parse_toml("model = \"ideal\"\nforce = 3", "actuator");
    assert!(bad.unwrap_err().to_string().contains("unknown field `force`"));
}
