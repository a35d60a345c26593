//! Typed, validated parameters: the vehicle ([`VehicleParams`]) and the
//! suspension actuator ([`Actuator`]).
//!
//! All values are SI; field names carry their units.

mod actuator;
mod elements;
mod preset_bmw_320i;
mod rules;
mod toml_io;
mod vehicle;

pub use elements::{BumpStop, BumpStopSetting, DamperCurve, SpringCurve};
pub use actuator::{Actuator, ActuatorKind, ActuatorSpec, ElectroHydraulicParams};
pub use rules::Rule;
pub use toml_io::{read_toml_file, parse_toml};
pub use vehicle::{VehicleOverrides, VehicleParams, VEHICLE_PRESETS};
