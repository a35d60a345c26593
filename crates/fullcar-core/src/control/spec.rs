//! The `[controller]` table of a scenario and the controllers it builds.

use super::lqg::{Lqg, DEFAULT_SENSORS};
use super::lqr::{design_lqr, DesignModel, LqrDesign, LqrSpec};
use super::mpc::{Mpc, MpcOptions};
use super::passive::Passive;
use super::weights::WeightsSpec;
use super::Controller;
use crate::error::{Error, Result};
use crate::model::ModelKind;
use crate::params::{Actuator, VehicleParams};
use crate::road::Road;
use crate::sim::{ActuatorLimits, Plant};
use serde::{Deserialize, Serialize};

/// Controller kinds accepted by `kind`.
pub const CONTROLLER_KINDS: &[&str] = &["passive", "lqr", "lqg", "mpc"];

/// Default order of a reduced design model (the thesis's 14 -> 10).
pub const DEFAULT_REDUCED_ORDER: usize = 10;

/// The `[controller]` table. Every key is optional; defaults: `kind =
/// "lqr"`, `design_model = "full"`, `reduced_order = 10`,
/// `include_actuator_dynamics = true`, `weights = "ride"`, `sensors` = the
/// four suspension deflections and three body accelerations (LQG); MPC
/// keys: see [`MpcOptions`] and [`ControllerSpec::mpc_options`].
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
    /// MPC horizon, samples (default 20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
    /// MPC sample time, s, a whole multiple of `sim.dt_s` (default `sim.dt_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_time_s: Option<f64>,
    /// MPC look-ahead sensor range at the front axle, s (default 0: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preview_s: Option<f64>,
    /// MPC rear-axle preview from the front axle's past road (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_preview: Option<bool>,
    /// MPC penalty on travel-limit violations (default 1e5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel_penalty: Option<f64>,
    /// MPC soft travel limit, m (default the vehicle's `rattle_space_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel_limit_m: Option<f64>,
    /// MPC hard force bound, N (default `actuator.force_limit_n`, else 3000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mpc_force_limit_n: Option<f64>,
    /// MPC solver iteration limit (default 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<u32>,
}

/// What a controller may know of the scenario besides the plant: the
/// actuator limits and the road (MPC: the vehicle speed for rear preview,
/// and the look-ahead sensor's source).
///
/// ```
/// use fullcar_core::control::{BuildContext, ControllerSpec};
/// use fullcar_core::sim::ActuatorLimits;
/// let ctx = BuildContext { limits: ActuatorLimits { force_limit_n: Some(1000.0), ..Default::default() }, road: None };
/// assert_eq!(ControllerSpec::of_kind("mpc").mpc_options(&ctx.limits).force_limit_n, 1000.0);
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct BuildContext<'a> {
    /// The scenario's actuator limits.
    pub limits: ActuatorLimits,
    /// The scenario's road, if known.
    pub road: Option<&'a Road>,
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

    /// The MPC options, with the force bound defaulting to `limits`'s.
    pub fn mpc_options(&self, limits: &ActuatorLimits) -> MpcOptions {
        let d = MpcOptions::default();
        MpcOptions {
            horizon: self.horizon.unwrap_or(d.horizon),
            sample_time_s: self.sample_time_s,
            force_limit_n: self.mpc_force_limit_n.or(limits.force_limit_n).unwrap_or(d.force_limit_n),
            travel_limit_m: self.travel_limit_m,
            travel_penalty: self.travel_penalty.unwrap_or(d.travel_penalty),
            rear_preview: self.rear_preview.unwrap_or(d.rear_preview),
            preview_s: self.preview_s.unwrap_or(d.preview_s),
            max_iterations: self.max_iterations.unwrap_or(d.max_iterations),
        }
    }

    /// Builds the controller for `plant` (a `kind` car with `vehicle` and
    /// `actuator`), stepping at `dt_s`, without scenario context.
    pub fn build(
        &self,
        plant: &Plant,
        vehicle: &VehicleParams,
        kind: ModelKind,
        actuator: &Actuator,
        dt_s: f64,
    ) -> Result<BuiltController> {
        self.build_in(plant, vehicle, kind, actuator, dt_s, &BuildContext::default())
    }

    /// As [`build`](Self::build), knowing the scenario's limits and road.
    pub fn build_in(
        &self,
        plant: &Plant,
        vehicle: &VehicleParams,
        kind: ModelKind,
        actuator: &Actuator,
        dt_s: f64,
        ctx: &BuildContext<'_>,
    ) -> Result<BuiltController> {
        let k = self.kind()?;
        if k == "passive" {
            return Ok(BuiltController { controller: Box::new(Passive), design: None });
        }
        let design = design_lqr(vehicle, kind, actuator, &self.lqr_spec()?)?;
        let controller: Box<dyn Controller> = if k == "lqr" {
            Box::new(design.controller("lqr", plant)?)
        } else if k == "mpc" {
            let opts = self.mpc_options(&ctx.limits);
            Box::new(Mpc::new("mpc", plant, &design, &opts, vehicle.rattle_space_m, dt_s, ctx.road)?)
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
