//! The `[controller]` table of a scenario and the controllers it builds.

use super::corner::CornerController;
use super::fuzzy::{FuzzyController, FuzzyScales};
use super::lqg::{Lqg, DEFAULT_SENSORS};
use super::lqr::{design_lqr, DesignModel, LqrDesign, LqrSpec};
use super::mpc::{Mpc, MpcOptions};
use super::pid::{PidController, PidGains};
use super::skyhook::{SkyhookLaw, DEFAULT_C_GROUND_NS_PER_M, DEFAULT_C_SKY_NS_PER_M, DEFAULT_HYBRID_ALPHA};
use super::weights::WeightsSpec;
use super::{Controller, Law};
use crate::error::{Error, Result};
use crate::limits::{check_count, MAX_MPC_HORIZON, MAX_MPC_ITERATIONS};
use crate::model::ModelKind;
use crate::params::{Actuator, VehicleParams};
use crate::road::Road;
use crate::sim::{ActuatorLimits, Plant};
use serde::{Deserialize, Serialize};

/// The controller kind of a `[controller]` table without `kind`, and of a
/// scenario without a `[controller]` table: an LQR with the ride weights on
/// the full model (not the passive car).
pub const DEFAULT_CONTROLLER_KIND: &str = "lqr";

/// Controller kinds accepted by `kind`.
pub const CONTROLLER_KINDS: &[&str] = &["passive", "lqr", "lqg", "pid", "fuzzy", "skyhook", "groundhook", "hybrid", "mpc"];

/// Default order of a reduced design model (the thesis's 14 -> 10).
pub const DEFAULT_REDUCED_ORDER: usize = 10;

/// The `[controller]` table. Every key is optional; a key that does not
/// apply to the chosen `kind` is an error (`controller.kp is not a
/// parameter of the skyhook controller`).
///
/// | key | kinds | default |
/// |---|---|---|
/// | `kind` | all | `lqr` |
/// | `design_model` (`full`, `reduced`) | lqr, lqg | `full` |
/// | `reduced_order` | lqr, lqg | 10 |
/// | `include_actuator_dynamics` | lqr, lqg | true |
/// | `weights` (`ride`, `bryson`, `{ q, r, n }`, `{ ride = { accel, susp_defl, tyre_defl, force } }`) | lqr, lqg | `ride` |
/// | `sensors` | lqg | four suspension deflections, three body accelerations |
/// | `kp` N/m, `ki` N/(m s), `kd` N s/m | pid | 0, 2000, 6000 |
/// | `derivative_filter_s` | pid | 0.005 |
/// | `pid_limit_n` (anti-windup clamp) | pid | none |
/// | `fuzzy_body_vel_scale_mps`, `fuzzy_susp_vel_scale_mps` | fuzzy | 0.3, 1.0 |
/// | `fuzzy_force_scale_n` | fuzzy | 3000 |
/// | `c_sky_ns_per_m` | skyhook, hybrid | 6000 |
/// | `c_ground_ns_per_m` | groundhook, hybrid | 1000 |
/// | `hybrid_alpha` (1 sky ... 0 ground) | hybrid | 0.8 |
/// | `semi_active` | skyhook, groundhook, hybrid | false |
/// | `c_max_ns_per_m` (semi-active bound) | skyhook, groundhook, hybrid (semi-active) | none |
/// | `horizon` (samples), `sample_time_s` | mpc | 20, 0.01 s (nearest multiple of `sim.dt_s`) |
/// | `preview_s` (look-ahead sensor), `rear_preview` | mpc | 0, false |
/// | `travel_penalty`, `travel_limit_m` | mpc | 1e5, the vehicle's `rattle_space_m` |
/// | `mpc_force_limit_n`, `max_iterations` | mpc | `actuator.force_limit_n` else 3000, 100 |
///
/// `design_model`, `reduced_order`, `include_actuator_dynamics` and `weights` apply to mpc too (see [`MpcOptions`]).
///
/// ```
/// use fullcar_core::control::ControllerSpec;
/// let s: ControllerSpec = toml::from_str("kind = \"skyhook\"\nkp = 1.0").unwrap();
/// assert_eq!(s.validate().unwrap_err().to_string(), "controller.kp is not a parameter of the skyhook controller");
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// One of [`CONTROLLER_KINDS`].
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
    /// PID proportional gain, N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<f64>,
    /// PID integral gain, N/(m s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ki: Option<f64>,
    /// PID derivative gain, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<f64>,
    /// PID derivative filter time constant, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derivative_filter_s: Option<f64>,
    /// PID anti-windup force limit, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid_limit_n: Option<f64>,
    /// Fuzzy body velocity scale, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fuzzy_body_vel_scale_mps: Option<f64>,
    /// Fuzzy suspension rate scale, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fuzzy_susp_vel_scale_mps: Option<f64>,
    /// Fuzzy output force scale, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fuzzy_force_scale_n: Option<f64>,
    /// Skyhook coefficient, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_sky_ns_per_m: Option<f64>,
    /// Groundhook coefficient, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_ground_ns_per_m: Option<f64>,
    /// Hybrid blend, in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hybrid_alpha: Option<f64>,
    /// Semi-active (dissipative only) sky/ground/hybrid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semi_active: Option<bool>,
    /// Semi-active bound `|F| <= c_max |susp_vel|`, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_max_ns_per_m: Option<f64>,
    /// MPC horizon, samples (default 20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
    /// MPC sample time, s, a whole multiple of `sim.dt_s` (default 0.01 s, as the nearest multiple).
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

const LQ: &[&str] = &["lqr", "lqg", "mpc"];
const MPC: &[&str] = &["mpc"];
const HOOKS: &[&str] = &["skyhook", "groundhook", "hybrid"];

/// Which kinds each optional key applies to.
const KEY_KINDS: &[(&str, &[&str])] = &[
    ("design_model", LQ),
    ("reduced_order", LQ),
    ("include_actuator_dynamics", LQ),
    ("weights", LQ),
    ("sensors", &["lqg"]),
    ("kp", &["pid"]),
    ("ki", &["pid"]),
    ("kd", &["pid"]),
    ("derivative_filter_s", &["pid"]),
    ("pid_limit_n", &["pid"]),
    ("fuzzy_body_vel_scale_mps", &["fuzzy"]),
    ("fuzzy_susp_vel_scale_mps", &["fuzzy"]),
    ("fuzzy_force_scale_n", &["fuzzy"]),
    ("c_sky_ns_per_m", &["skyhook", "hybrid"]),
    ("c_ground_ns_per_m", &["groundhook", "hybrid"]),
    ("hybrid_alpha", &["hybrid"]),
    ("semi_active", HOOKS),
    ("c_max_ns_per_m", HOOKS),
    ("horizon", MPC),
    ("sample_time_s", MPC),
    ("preview_s", MPC),
    ("rear_preview", MPC),
    ("travel_penalty", MPC),
    ("travel_limit_m", MPC),
    ("mpc_force_limit_n", MPC),
    ("max_iterations", MPC),
];

/// A controller ready to run, with its design when it has one.
pub struct BuiltController {
    /// The law: a static gain (passive, LQR) or a dynamic law.
    pub controller: Law,
    /// The LQR design behind it (LQR and LQG).
    pub design: Option<LqrDesign>,
}

impl ControllerSpec {
    /// A spec of the given kind with every other key at its default.
    pub fn of_kind(kind: &str) -> Self {
        Self { kind: Some(kind.to_string()), ..Default::default() }
    }

    /// The optional keys that are set, in `KEY_KINDS` order.
    fn given_keys(&self) -> Vec<&'static str> {
        let set = [
            self.design_model.is_some(),
            self.reduced_order.is_some(),
            self.include_actuator_dynamics.is_some(),
            self.weights.is_some(),
            self.sensors.is_some(),
            self.kp.is_some(),
            self.ki.is_some(),
            self.kd.is_some(),
            self.derivative_filter_s.is_some(),
            self.pid_limit_n.is_some(),
            self.fuzzy_body_vel_scale_mps.is_some(),
            self.fuzzy_susp_vel_scale_mps.is_some(),
            self.fuzzy_force_scale_n.is_some(),
            self.c_sky_ns_per_m.is_some(),
            self.c_ground_ns_per_m.is_some(),
            self.hybrid_alpha.is_some(),
            self.semi_active.is_some(),
            self.c_max_ns_per_m.is_some(),
            self.horizon.is_some(),
            self.sample_time_s.is_some(),
            self.preview_s.is_some(),
            self.rear_preview.is_some(),
            self.travel_penalty.is_some(),
            self.travel_limit_m.is_some(),
            self.mpc_force_limit_n.is_some(),
            self.max_iterations.is_some(),
        ];
        KEY_KINDS.iter().zip(set).filter(|(_, s)| *s).map(|((k, _), _)| *k).collect()
    }

    /// Checks the kind, that every key given applies to it, and the values
    /// of the keys of baseline kinds (LQR values are checked at design).
    pub fn validate(&self) -> Result<()> {
        let kind = self.kind()?;
        for key in self.given_keys() {
            let applies = KEY_KINDS.iter().any(|(k, kinds)| *k == key && kinds.contains(&kind));
            if !applies {
                return Err(Error::InapplicableParameter {
                    field: format!("controller.{key}"),
                    reason: format!("is not a parameter of the {kind} controller"),
                });
            }
        }
        match kind {
            "pid" => self.pid_gains().validate(),
            "fuzzy" => FuzzyController::new(self.fuzzy_scales()).map(|_| ()),
            "skyhook" | "groundhook" | "hybrid" => self.hook_law(kind).validate(),
            _ => {
                if let Some(h) = self.horizon {
                    check_count("controller.horizon", h as u64, 1, MAX_MPC_HORIZON as u64)?;
                }
                if let Some(i) = self.max_iterations {
                    check_count("controller.max_iterations", i.into(), 1, MAX_MPC_ITERATIONS.into())?;
                }
                if let Some(WeightsSpec::Ride { ride }) = &self.weights {
                    ride.validate()?;
                }
                self.lqr_spec().map(|_| ())
            }
        }
    }

    /// This spec with another kind, keeping only the keys that apply to it
    /// (how `compare` runs several kinds with one scenario's settings).
    ///
    /// ```
    /// use fullcar_core::control::ControllerSpec;
    /// let mut lqr = ControllerSpec::of_kind("lqr");
    /// lqr.design_model = Some("reduced".into());
    /// let sky = lqr.with_kind("skyhook");
    /// assert!(sky.validate().is_ok() && sky.design_model.is_none());
    /// assert_eq!(sky.with_kind("lqr").design_model, None);
    /// ```
    pub fn with_kind(&self, kind: &str) -> Self {
        let mut out = Self::of_kind(kind);
        let keep = |key: &str| KEY_KINDS.iter().any(|(k, kinds)| *k == key && kinds.contains(&kind));
        macro_rules! carry {
            ($($f:ident),*) => { $( if keep(stringify!($f)) { out.$f = self.$f.clone(); } )* };
        }
        carry!(design_model, reduced_order, include_actuator_dynamics, weights, sensors, kp, ki, kd, derivative_filter_s,
            pid_limit_n, fuzzy_body_vel_scale_mps, fuzzy_susp_vel_scale_mps, fuzzy_force_scale_n, c_sky_ns_per_m,
            c_ground_ns_per_m, hybrid_alpha, semi_active, c_max_ns_per_m, horizon, sample_time_s, preview_s,
            rear_preview, travel_penalty, travel_limit_m, mpc_force_limit_n, max_iterations);
        out
    }

    /// The PID gains (defaults where not given).
    pub fn pid_gains(&self) -> PidGains {
        let d = PidGains::default();
        PidGains {
            kp: self.kp.unwrap_or(d.kp),
            ki: self.ki.unwrap_or(d.ki),
            kd: self.kd.unwrap_or(d.kd),
            derivative_filter_s: self.derivative_filter_s.unwrap_or(d.derivative_filter_s),
            limit_n: self.pid_limit_n,
        }
    }

    /// The fuzzy scales (defaults where not given).
    pub fn fuzzy_scales(&self) -> FuzzyScales {
        let d = FuzzyScales::default();
        FuzzyScales {
            body_vel_mps: self.fuzzy_body_vel_scale_mps.unwrap_or(d.body_vel_mps),
            susp_vel_mps: self.fuzzy_susp_vel_scale_mps.unwrap_or(d.susp_vel_mps),
            force_n: self.fuzzy_force_scale_n.unwrap_or(d.force_n),
        }
    }

    /// The skyhook / groundhook / hybrid law of `kind` (defaults where not given).
    pub fn hook_law(&self, kind: &str) -> SkyhookLaw {
        let sky = self.c_sky_ns_per_m.unwrap_or(DEFAULT_C_SKY_NS_PER_M);
        let ground = self.c_ground_ns_per_m.unwrap_or(DEFAULT_C_GROUND_NS_PER_M);
        let law = match kind {
            "skyhook" => SkyhookLaw::skyhook(sky),
            "groundhook" => SkyhookLaw::groundhook(ground),
            _ => SkyhookLaw::hybrid(sky, ground, self.hybrid_alpha.unwrap_or(DEFAULT_HYBRID_ALPHA)),
        };
        if self.semi_active.unwrap_or(false) {
            law.semi_active(self.c_max_ns_per_m)
        } else {
            law
        }
    }

    /// The passive and baseline (per-corner) controllers; `None` for LQR / LQG.
    fn build_baseline(&self, k: &str, plant: &Plant, dt_s: f64) -> Result<Option<Law>> {
        let law: Box<dyn Controller> = match k {
            "passive" => return Ok(Some(Law::passive(plant))),
            "pid" => Box::new(CornerController::new(PidController::new(self.pid_gains(), dt_s)?, plant)?),
            "fuzzy" => Box::new(CornerController::new(FuzzyController::new(self.fuzzy_scales())?, plant)?),
            "skyhook" | "groundhook" | "hybrid" => Box::new(CornerController::new(self.hook_law(k), plant)?),
            _ => return Ok(None),
        };
        Ok(Some(Law::Dynamic(law)))
    }

    /// The controller kind (default [`DEFAULT_CONTROLLER_KIND`], `lqr`), checked.
    pub fn kind(&self) -> Result<&str> {
        let k = self.kind.as_deref().unwrap_or(DEFAULT_CONTROLLER_KIND);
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
            unconstrained_shortcut: d.unconstrained_shortcut,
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
        self.validate()?;
        let k = self.kind()?;
        if let Some(controller) = self.build_baseline(k, plant, dt_s)? {
            return Ok(BuiltController { controller, design: None });
        }
        let design = design_lqr(vehicle, kind, actuator, &self.lqr_spec()?)?;
        let controller = if k == "lqr" {
            Law::StaticGain(design.controller("lqr", plant)?)
        } else if k == "mpc" {
            let opts = self.mpc_options(&ctx.limits);
            Law::Dynamic(Box::new(Mpc::new("mpc", plant, &design, &opts, vehicle.rattle_space_m, dt_s, ctx.road)?))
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
            Law::Dynamic(Box::new(Lqg::new("lqg", plant, &design.design_sys, &design.k_named, &sensors, dt_s)?))
        };
        Ok(BuiltController { controller, design: Some(design) })
    }
}
