//! The model flags shared by `model`, `design` and `reduce`.

use crate::error::CliError;
use clap::Args;
use fullcar_core::lti::StateSpace;
use fullcar_core::model::{build_model, Layout, ModelKind};
use fullcar_core::params::{read_toml_file, Actuator, ActuatorKind, ActuatorSpec, VehicleParams};
use std::path::Path;

/// Which model to build.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// Vehicle: a preset name (`thesis`, `bmw-320i`) or a vehicle TOML file (a `preset`
    /// plus any fields to override, e.g. `sprung_mass_kg = 1200.0`).
    #[arg(long, default_value = "thesis", value_name = "PRESET|FILE.toml")]
    pub vehicle: String,
    /// Model kind: `quarter` (2-DOF), `half` (pitch plane, 4-DOF) or `full` (7-DOF).
    #[arg(long, default_value = "full", value_parser = crate::choice::core_name::<ModelKind>)]
    pub kind: ModelKind,
    /// Actuator: `ideal`, `first_order` (10 Hz), `electro_hydraulic`, or an
    /// actuator TOML file (`model = "first_order"`, `bandwidth_hz = 5.0`).
    #[arg(long, default_value = "ideal", value_name = "MODEL|FILE.toml")]
    pub actuator: String,
}

impl ModelArgs {
    /// The validated vehicle.
    pub fn vehicle(&self) -> Result<VehicleParams, CliError> {
        Ok(VehicleParams::from_preset_or_file(&self.vehicle)?)
    }

    /// The validated actuator.
    pub fn actuator(&self) -> Result<Actuator, CliError> {
        if self.actuator.ends_with(".toml") || Path::new(&self.actuator).is_file() {
            let spec: ActuatorSpec = read_toml_file(Path::new(&self.actuator))?;
            return Ok(spec.resolve()?);
        }
        let kind: ActuatorKind = self.actuator.parse()?;
        Ok(Actuator::default_of(kind))
    }

    /// The model kind.
    pub fn kind(&self) -> Result<ModelKind, CliError> {
        Ok(self.kind)
    }

    /// Inertia of each generalised coordinate, to label modes.
    pub fn masses(&self) -> Result<Vec<f64>, CliError> {
        Ok(Layout::new(&self.vehicle()?, self.kind()?).masses())
    }

    /// Builds the model.
    pub fn build(&self) -> Result<StateSpace, CliError> {
        Ok(build_model(&self.vehicle()?, self.kind()?, &self.actuator()?)?)
    }
}
