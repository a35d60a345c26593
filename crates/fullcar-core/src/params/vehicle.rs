//! Vehicle parameters of the 7-DOF full car (and its quarter/half reductions).

use super::elements::{BumpStop, BumpStopSetting, DamperCurve, SpringCurve};
use super::rules::Rule;
use super::toml_io::{parse_toml, read_toml_file};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Names of the built-in vehicle presets.
pub const VEHICLE_PRESETS: &[&str] = &["thesis", "bmw-320i"];

macro_rules! vehicle_fields {
    ($( $(#[doc = $doc:literal])* $name:ident : $rule:ident = $thesis:expr ),* $(,)?) => {
        /// Physical parameters of the vehicle, SI units (names carry them).
        ///
        /// Front/rear values apply to each corner of that axle. Lengths are
        /// measured from the centre of gravity (CG): `cg_to_front_axle_m` is
        /// `a`, `cg_to_rear_axle_m` is `b`, half tracks are the lateral
        /// distances from the CG to the wheels.
        ///
        /// ```
        /// use fullcar_core::params::VehicleParams;
        /// let v = VehicleParams::thesis();
        /// assert_eq!(v.sprung_mass_kg, 1136.0);
        /// assert!(v.validate().is_ok());
        /// ```
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct VehicleParams {
            $( $(#[doc = $doc])* pub $name: f64, )*
            /// Nonlinear plant only: whether a tyre can leave the road (its
            /// total load never below zero; default true). When false the
            /// tyre is a bilateral spring, as in the linear model.
            #[serde(default = "lift_off_default")]
            pub tyre_lift_off: bool,
            /// Nonlinear plant only: the front corners' end stops (the `thesis` preset:
            /// [`VehicleParams::default_bump_stop`]).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub bump_stop_front: Option<BumpStop>,
            /// Nonlinear plant only: the rear corners' end stops (as the front's).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub bump_stop_rear: Option<BumpStop>,
            /// The front dampers' force-velocity curve (replaces
            /// `damper_front_ns_per_m`; the linear model takes its slope at 0).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub damper_curve_front: Option<DamperCurve>,
            /// The rear dampers' force-velocity curve (replaces `damper_rear_ns_per_m`).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub damper_curve_rear: Option<DamperCurve>,
            /// The front springs' force-deflection curve (replaces
            /// `spring_front_n_per_m`; the linear model takes its slope at 0).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub spring_curve_front: Option<SpringCurve>,
            /// The rear springs' force-deflection curve (replaces `spring_rear_n_per_m`).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub spring_curve_rear: Option<SpringCurve>,
        }

        /// A partial set of vehicle parameters: a preset to start from plus
        /// any fields to override. This is the shape of a vehicle TOML file
        /// and of a scenario's `[vehicle]` table.
        ///
        /// ```
        /// use fullcar_core::params::VehicleOverrides;
        /// let v = VehicleOverrides::from_toml_str("preset = \"thesis\"\nsprung_mass_kg = 1200.0", "<doc>")
        ///     .unwrap()
        ///     .resolve()
        ///     .unwrap();
        /// assert_eq!(v.sprung_mass_kg, 1200.0);
        /// assert_eq!(v.pitch_inertia_kgm2, 2400.0);
        /// ```
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct VehicleOverrides {
            /// Preset to start from (default `thesis`).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub preset: Option<String>,
            /// In a scenario's `[vehicle]` table: a vehicle TOML file to start
            /// from (relative to the scenario file); the preset and fields
            /// given beside it override the file's.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub file: Option<String>,
            $( $(#[doc = $doc])* #[serde(default, skip_serializing_if = "Option::is_none")] pub $name: Option<f64>, )*
            /// See [`VehicleParams::tyre_lift_off`].
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub tyre_lift_off: Option<bool>,
            /// See [`VehicleParams::bump_stop_front`]; `false` switches the
            /// preset's (or the vehicle file's) front stops off.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub bump_stop_front: Option<BumpStopSetting>,
            /// See [`VehicleParams::bump_stop_rear`]; `false` switches them off.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub bump_stop_rear: Option<BumpStopSetting>,
            /// The front anti-roll bar as its equivalent wheel rate, N/m
            /// (>= 0): the force per metre the bar adds at one front wheel
            /// while the other is held. Converted on resolving to
            /// [`VehicleParams::anti_roll_front_nm_per_rad`] `= k_w T^2`
            /// (`T = 2 half_track_front_m`, the track; derivation there).
            /// Excludes `anti_roll_front_nm_per_rad` in the same table; given
            /// over a file or preset, it replaces theirs.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub anti_roll_front_wheel_rate_n_per_m: Option<f64>,
            /// The rear anti-roll bar as its equivalent wheel rate, N/m (see the front's).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub anti_roll_rear_wheel_rate_n_per_m: Option<f64>,
            /// See [`VehicleParams::damper_curve_front`].
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub damper_curve_front: Option<DamperCurve>,
            /// See [`VehicleParams::damper_curve_rear`].
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub damper_curve_rear: Option<DamperCurve>,
            /// See [`VehicleParams::spring_curve_front`].
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub spring_curve_front: Option<SpringCurve>,
            /// See [`VehicleParams::spring_curve_rear`].
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub spring_curve_rear: Option<SpringCurve>,
        }

        impl VehicleParams {
            /// The thesis vehicle (Table 5.1 of Amertet 2019, read with the
            /// corrected units of the reading guide), tyre damping 0.
            ///
            /// The thesis has no end stops; for the nonlinear plant the
            /// preset gets [`VehicleParams::default_bump_stop`] front and
            /// rear (clearances `rattle_space_m` both ways) and tyre lift-off.
            /// Neither acts on the linear model, nor on the nonlinear plant
            /// while no limit is reached.
            pub fn thesis() -> Self {
                Self {
                    $( $name: $thesis, )*
                    tyre_lift_off: true,
                    bump_stop_front: Some(Self::default_bump_stop()),
                    bump_stop_rear: Some(Self::default_bump_stop()),
                    damper_curve_front: None,
                    damper_curve_rear: None,
                    spring_curve_front: None,
                    spring_curve_rear: None,
                }
            }

            /// Every field as `(name, value)`, in declaration order.
            pub fn fields(&self) -> Vec<(&'static str, f64)> {
                vec![ $( (stringify!($name), self.$name), )* ]
            }

            /// Checks every value: finite; masses, inertias, stiffnesses and
            /// lengths > 0; damping >= 0. The error names the field:
            /// `vehicle.sprung_mass_kg must be > 0, got -5`.
            pub fn validate(&self) -> Result<()> {
                $( Rule::$rule.check(concat!("vehicle.", stringify!($name)), self.$name)?; )*
                self.validate_elements()
            }
        }

        impl VehicleOverrides {
            fn apply_to(&self, base: &mut VehicleParams) {
                $( if let Some(v) = self.$name { base.$name = v; } )*
                self.apply_elements_to(base);
            }

            /// Takes every field that `other` sets (and its preset, if any).
            pub fn merge_from(&mut self, other: &VehicleOverrides) {
                if other.preset.is_some() {
                    self.preset = other.preset.clone();
                }
                $( if other.$name.is_some() { self.$name = other.$name; } )*
                self.merge_elements_from(other);
            }

            /// Sets field `name` (dotted paths in sweeps); false if no such field.
            pub fn set_field(&mut self, name: &str, value: f64) -> bool {
                match name {
                    $( stringify!($name) => { self.$name = Some(value); true } )*
                    _ => false,
                }
            }
        }
    };
}

vehicle_fields! {
    /// Sprung (body) mass, kg.
    sprung_mass_kg: Positive = 1136.0,
    /// Unsprung mass of each front wheel, kg.
    unsprung_mass_front_kg: Positive = 63.0,
    /// Unsprung mass of each rear wheel, kg.
    unsprung_mass_rear_kg: Positive = 60.0,
    /// Body pitch inertia about the lateral (y) axis through the CG, kg m^2.
    pitch_inertia_kgm2: Positive = 2400.0,
    /// Body roll inertia about the longitudinal (x) axis through the CG, kg m^2.
    roll_inertia_kgm2: Positive = 400.0,
    /// Suspension spring stiffness of each front corner, N/m. Two-way, also
    /// on the nonlinear plant: extended past its free length a spring keeps
    /// pulling (see [`SpringCurve`]).
    spring_front_n_per_m: Positive = 36297.0,
    /// Suspension spring stiffness of each rear corner, N/m.
    spring_rear_n_per_m: Positive = 19620.0,
    /// Suspension damping of each front corner, N s/m.
    damper_front_ns_per_m: NonNegative = 3924.0,
    /// Suspension damping of each rear corner, N s/m.
    damper_rear_ns_per_m: NonNegative = 2943.0,
    /// Tyre vertical stiffness of each front wheel, N/m.
    tyre_stiffness_front_n_per_m: Positive = 182470.0,
    /// Tyre vertical stiffness of each rear wheel, N/m.
    tyre_stiffness_rear_n_per_m: Positive = 182470.0,
    /// Tyre vertical damping of each front wheel, N s/m (default 0: neglected).
    tyre_damping_front_ns_per_m: NonNegative = 0.0,
    /// Tyre vertical damping of each rear wheel, N s/m (default 0: neglected).
    tyre_damping_rear_ns_per_m: NonNegative = 0.0,
    /// Longitudinal distance from the CG to the front axle (`a`), m.
    cg_to_front_axle_m: Positive = 1.15,
    /// Longitudinal distance from the CG to the rear axle (`b`), m.
    cg_to_rear_axle_m: Positive = 1.65,
    /// Lateral distance from the CG to each front wheel (half track), m.
    half_track_front_m: Positive = 0.505,
    /// Lateral distance from the CG to each rear wheel (half track), m.
    half_track_rear_m: Positive = 0.55,
    /// Suspension travel available each way from static (rattle space), m.
    /// Not in the thesis; 0.08 m is a typical passenger-car value.
    rattle_space_m: Positive = 0.08,
    /// Front anti-roll bar's roll stiffness `K`, N m/rad: the moment it
    /// returns per radian of suspension roll `(d_fl - d_fr) / (2 t)`
    /// (`t = half_track_front_m`). Linear, so in the linear model too;
    /// default 0 (none).
    ///
    /// The bar acts on the suspension deflections `d` (body minus wheel)
    /// with the force `F = k_w (d_l - d_r)` on the left corner (pulling the
    /// body down, the wheel up) and `-F` on the right, `k_w` its equivalent
    /// wheel rate: with the right wheel held (`d_r = 0`) it adds `k_w` to
    /// the left wheel's rate (and in pure roll, `d_r = -d_l`, `2 k_w`). In
    /// pure roll `phi` of the body over fixed wheels, `d_l = t phi` and
    /// `d_r = -t phi`, so `F = 2 k_w t phi`, and the two forces, `t` either
    /// side of the centre line, return the moment `M = 2 t F = 4 k_w t^2 phi`:
    /// `K = 4 k_w t^2 = k_w T^2` with the track `T = 2 t`, and
    /// `k_w = K / (4 t^2)`. (The textbook `K = k T^2 / 2` takes `k` as the
    /// rate at each wheel in pure roll, `2 k_w`: the same bar.) An override
    /// may give the bar as `k_w`
    /// ([`VehicleOverrides::anti_roll_front_wheel_rate_n_per_m`]).
    anti_roll_front_nm_per_rad: NonNegative = 0.0,
    /// Rear anti-roll bar's roll stiffness, N m/rad (see the front's); default 0.
    anti_roll_rear_nm_per_rad: NonNegative = 0.0,
}

fn lift_off_default() -> bool {
    true
}

impl VehicleParams {
    /// The `thesis` preset's bump stops (not from the thesis: assumed values
    /// of a progressive elastomer stop, 1.5 kN at 1 cm and 9 kN at 2 cm
    /// of penetration): `k = 5e4 N/m`, `k3 = 1e9 N/m^3`, 500 N s/m of
    /// contact damping, clearances `rattle_space_m`.
    pub fn default_bump_stop() -> BumpStop {
        BumpStop { compression_clearance_m: None, rebound_clearance_m: None, stiffness_n_per_m: 5e4, cubic_n_per_m3: 1e9, damping_ns_per_m: 500.0, force_table: None }
    }

    /// Checks the nonlinear elements (each with the path of its table).
    fn validate_elements(&self) -> Result<()> {
        if let Some(b) = &self.bump_stop_front {
            b.validate("vehicle.bump_stop_front")?;
        }
        if let Some(b) = &self.bump_stop_rear {
            b.validate("vehicle.bump_stop_rear")?;
        }
        if let Some(d) = &self.damper_curve_front {
            d.validate("vehicle.damper_curve_front")?;
        }
        if let Some(d) = &self.damper_curve_rear {
            d.validate("vehicle.damper_curve_rear")?;
        }
        if let Some(s) = &self.spring_curve_front {
            s.validate("vehicle.spring_curve_front")?;
        }
        if let Some(s) = &self.spring_curve_rear {
            s.validate("vehicle.spring_curve_rear")?;
        }
        Ok(())
    }

    /// The front (`front = true`) or rear springs' rate in the linear
    /// model, N/m: the curve's slope at static if a curve is given.
    pub fn spring_rate_n_per_m(&self, front: bool) -> f64 {
        let (k, curve) = if front { (self.spring_front_n_per_m, &self.spring_curve_front) } else { (self.spring_rear_n_per_m, &self.spring_curve_rear) };
        curve.as_ref().map_or(k, SpringCurve::linear_n_per_m)
    }

    /// The front or rear dampers' coefficient in the linear model, N s/m:
    /// the curve's slope at 0 if a curve is given.
    pub fn damper_rate_ns_per_m(&self, front: bool) -> f64 {
        let (c, curve) = if front { (self.damper_front_ns_per_m, &self.damper_curve_front) } else { (self.damper_rear_ns_per_m, &self.damper_curve_rear) };
        curve.as_ref().map_or(c, DamperCurve::linear_ns_per_m)
    }

    /// A preset by name (see [`VEHICLE_PRESETS`]).
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "thesis" => Ok(Self::thesis()),
            "bmw-320i" => Ok(Self::bmw_320i()),
            _ => Err(Error::UnknownName {
                what: "vehicle preset".into(),
                name: name.into(),
                expected: VEHICLE_PRESETS.join(", "),
            }),
        }
    }

    /// A preset name or the path of a vehicle TOML file, as the CLI takes it.
    pub fn from_preset_or_file(name_or_path: &str) -> Result<Self> {
        if VEHICLE_PRESETS.contains(&name_or_path) {
            return Self::preset(name_or_path);
        }
        let path = Path::new(name_or_path);
        if path.extension().is_none() && !path.exists() {
            // Looks like a preset name, not a file.
            return Self::preset(name_or_path);
        }
        VehicleOverrides::from_file(path)?.resolve()
    }

    /// Wheelbase `a + b`, m.
    pub fn wheelbase_m(&self) -> f64 {
        self.cg_to_front_axle_m + self.cg_to_rear_axle_m
    }
}

impl VehicleOverrides {
    fn apply_elements_to(&self, base: &mut VehicleParams) {
        if let Some(v) = self.tyre_lift_off {
            base.tyre_lift_off = v;
        }
        macro_rules! take {
            ($($f:ident),*) => { $( if self.$f.is_some() { base.$f.clone_from(&self.$f); } )* };
        }
        take!(damper_curve_front, damper_curve_rear, spring_curve_front, spring_curve_rear);
        if let Some(b) = &self.bump_stop_front {
            base.bump_stop_front = b.stop().cloned();
        }
        if let Some(b) = &self.bump_stop_rear {
            base.bump_stop_rear = b.stop().cloned();
        }
        // After the geometry fields: the conversion takes the track given here.
        if let Some(k) = self.anti_roll_front_wheel_rate_n_per_m {
            base.anti_roll_front_nm_per_rad = k * (2.0 * base.half_track_front_m).powi(2);
        }
        if let Some(k) = self.anti_roll_rear_wheel_rate_n_per_m {
            base.anti_roll_rear_nm_per_rad = k * (2.0 * base.half_track_rear_m).powi(2);
        }
    }

    fn merge_elements_from(&mut self, other: &VehicleOverrides) {
        if other.tyre_lift_off.is_some() {
            self.tyre_lift_off = other.tyre_lift_off;
        }
        macro_rules! take {
            ($($f:ident),*) => { $( if other.$f.is_some() { self.$f.clone_from(&other.$f); } )* };
        }
        take!(bump_stop_front, bump_stop_rear, damper_curve_front, damper_curve_rear, spring_curve_front, spring_curve_rear);
        // One anti-roll form replaces the other given below it (a file's).
        if other.anti_roll_front_wheel_rate_n_per_m.is_some() {
            self.anti_roll_front_nm_per_rad = other.anti_roll_front_nm_per_rad;
            self.anti_roll_front_wheel_rate_n_per_m = other.anti_roll_front_wheel_rate_n_per_m;
        } else if other.anti_roll_front_nm_per_rad.is_some() {
            self.anti_roll_front_wheel_rate_n_per_m = None;
        }
        if other.anti_roll_rear_wheel_rate_n_per_m.is_some() {
            self.anti_roll_rear_nm_per_rad = other.anti_roll_rear_nm_per_rad;
            self.anti_roll_rear_wheel_rate_n_per_m = other.anti_roll_rear_wheel_rate_n_per_m;
        } else if other.anti_roll_rear_nm_per_rad.is_some() {
            self.anti_roll_rear_wheel_rate_n_per_m = None;
        }
    }

    /// Checks the override-only fields: each anti-roll wheel rate finite and
    /// >= 0, and not given beside the same bar's roll stiffness.
    fn validate_overrides(&self) -> Result<()> {
        for (axle, rate, roll) in [
            ("front", self.anti_roll_front_wheel_rate_n_per_m, self.anti_roll_front_nm_per_rad),
            ("rear", self.anti_roll_rear_wheel_rate_n_per_m, self.anti_roll_rear_nm_per_rad),
        ] {
            if let Some(k) = rate {
                let field = format!("vehicle.anti_roll_{axle}_wheel_rate_n_per_m");
                Rule::NonNegative.check(&field, k)?;
                if roll.is_some() {
                    return Err(Error::InapplicableParameter {
                        field,
                        reason: format!("is the same bar as anti_roll_{axle}_nm_per_rad: give one of the two"),
                    });
                }
            }
        }
        Ok(())
    }

    /// Deserializes a scenario's `vehicle`: a `[vehicle]` table (as
    /// [`VehicleOverrides`]) or, as a shorthand, a preset name alone
    /// (`vehicle = "bmw-320i"`, the same as `[vehicle] preset = "bmw-320i"`).
    /// A table keeps the table's own error messages (unknown keys, types).
    pub fn deserialize_table_or_preset<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct TableOrPreset;
        impl<'de> serde::de::Visitor<'de> for TableOrPreset {
            type Value = VehicleOverrides;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a vehicle preset name or a [vehicle] table")
            }
            fn visit_str<E: serde::de::Error>(self, name: &str) -> std::result::Result<VehicleOverrides, E> {
                Ok(VehicleOverrides { preset: Some(name.to_string()), ..VehicleOverrides::default() })
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> std::result::Result<VehicleOverrides, A::Error> {
                VehicleOverrides::deserialize(serde::de::value::MapAccessDeserializer::new(map))
            }
        }
        d.deserialize_any(TableOrPreset)
    }

    /// Parses a vehicle TOML document (unknown keys are an error).
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self> {
        parse_toml(text, source_name)
    }

    /// Reads a vehicle TOML file (unknown keys are an error; a vehicle file
    /// cannot itself name another `file`).
    pub fn from_file(path: &Path) -> Result<Self> {
        let o: Self = read_toml_file(path)?;
        if o.file.is_some() {
            return Err(Error::InapplicableParameter {
                field: format!("{}: file", path.display()),
                reason: "is only accepted in a scenario's [vehicle] table".into(),
            });
        }
        Ok(o)
    }

    /// Resolves relative to `base_dir`: the `file` (if any) first, then the
    /// preset and fields given here.
    pub fn resolve_in(&self, base_dir: &Path) -> Result<VehicleParams> {
        match &self.file {
            None => self.resolve(),
            Some(f) => {
                let mut merged = Self::from_file(&base_dir.join(f))?;
                merged.merge_from(self);
                merged.resolve()
            }
        }
    }

    /// The preset with the overrides applied, validated.
    pub fn resolve(&self) -> Result<VehicleParams> {
        self.validate_overrides()?;
        let mut v = VehicleParams::preset(self.preset.as_deref().unwrap_or("thesis"))?;
        self.apply_to(&mut v);
        v.validate()?;
        Ok(v)
    }
}
