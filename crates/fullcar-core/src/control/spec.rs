//! The `[controller]` table of a scenario and the controllers it builds.

use super::lqg::{Lqg, DEFAULT_SENSORS};
use super::lqr::{design_lqr, DesignModel, LqrDesign, LqrSpec};
use super::passive::Passive;
use super::weights::WeightsSpec;
use super::Controller;
use crate::error::{Error, Result};
use crate::model::ModelKind;
use crate::params::{Actuator, VehicleParams};
use crate::sim::Plant;
use serde::{Deserialize, Serialize};

/// Controller kinds accepted by `kind`.
pub const CONTROLLER_KINDS: &[&str] = &["passive", "lqr", "lqg"];

/// Default order of a reduced design model (the thesis's 14 -> 10).
pub const DEFAULT_REDUCED_ORDER: usize = 10;

/// The `[controller]` table. Every key is optional; defaults: `kind =
/// "lqr"`, `design_model = "full"`, `reduced_order = 10`,
/// `include_actuator_dynamics = true`, `weights = "ride"`, `sensors` = the
/// four suspension deflections and three body accelerations (LQG).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// `passive`, `lqr` or `lqg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// `full` or `reduced` (balanced truncation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_model: Option<String>,
    /// Order of the reduced design model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reduced_order: Option<usize>,
    /// Whether the design model includes the actuator dynamics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub include_actuator_dynamics: Option<bool>,
    /// `bryson`, `ride` or explicit `{ q, r, n }`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<WeightsSpec>,
    /// LQG sensors: plant output names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Vec<String>>,
}

/// A controller ready to run, with its design when it has one.
pub struct BuiltController {
    /// The law.
    pub controller: Box<dyn Controller>,
    /// The LQR design behind it (LQR and LQG).
    pub design: Option<LqrDesign>,
}

impl ControllerSpec {
    /// A spec of the given kind with every other key at its default.
    pub fn of_kind(kind: &str) -> Self {
        Self { kind: Some(kind.to_string()), ..Default::default() }
    }

    /// The controller kind (default `lqr`), checked.
    pub fn kind(&self) -> Result<&str> {
        let k = self.kind.as_deref().unwrap_or("lqr");
        if CONTROLLER_KINDS.contains(&k) {
            Ok(k)
        } else {
            Err(Error::UnknownName { what: "controller kind".into(), name: k.into(), expected: CONTROLLER_KINDS.join(", ") })
        }
    }

    /// The LQR design options.
    pub fn lqr_spec(&self) -> Result<LqrSpec> {
        let design_model = match self.design_model.as_deref().unwrap_or("full") {
            "full" => DesignModel::Full,
            "reduced" => DesignModel::Reduced(self.reduced_order.unwrap_or(DEFAULT_REDUCED_ORDER)),
            other => {
                return Err(Error::UnknownName {
                    what: "controller.design_model".into(),
                    name: other.into(),
                    expected: "full, reduced".into(),
                })
            }
        };
        Ok(LqrSpec {
            design_model,
            include_actuator_dynamics: self.include_actuator_dynamics.unwrap_or(true),
            weights: self.weights.clone().unwrap_or_default(),
        })
    }

    /// Builds the controller for `plant` (a `kind` car with `vehicle` and
    /// `actuator`), stepping at `dt_s`.
    pub fn build(
        &self,
        plant: &Plant,
        vehicle: &VehicleParams,
        kind: ModelKind,
        actuator: &Actuator,
        dt_s: f64,
    ) -> Result<BuiltController> {
        let k = self.kind()?;
        if k == "passive" {
            return Ok(BuiltController { controller: Box::new(Passive), design: None });
        }
        let design = design_lqr(vehicle, kind, actuator, &self.lqr_spec()?)?;
        let controller: Box<dyn Controller> = if k == "lqr" {
            Box::new(design.controller("lqr", plant)?)
        } else {
            let sensors: Vec<String> = match &self.sensors {
                Some(s) => s.clone(),
                None => DEFAULT_SENSORS
                    .iter()
                    .filter(|s| plant.sys.output_index(s).is_ok())
                    .map(|s| s.to_string())
                    .collect(),
            };
            // The filter runs on the unreduced design model; a reduced
            // design's gain acts through its projection (k_named).
            Box::new(Lqg::new("lqg", plant, &design.design_sys, &design.k_named, &sensors, dt_s)?)
        };
        Ok(BuiltController { controller, design: Some(design) })
    }
}
