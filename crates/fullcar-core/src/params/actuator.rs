//! Suspension actuator models and their parameters.
//!
//! Three models, each a linear system from a command to the force acting
//! between body and wheel (positive pushing the body up and the wheel down):
//!
//! * [`Actuator::Ideal`]: force = command, no states.
//! * [`Actuator::FirstOrder`]: the force lags the command,
//!   `dF/dt = 2 pi f_bw (cmd - F)`; one state per corner.
//! * [`Actuator::ElectroHydraulic`]: a linearised servo-valve and
//!   double-acting cylinder (see [`ElectroHydraulicParams`]); two states per
//!   corner, coupled to the suspension deflection rate.

use super::rules::Rule;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Parameters of the linearised electro-hydraulic actuator.
///
/// The model is the one of Alleyne & Hedrick and of Lin & Kanellakopoulos:
///
/// ```text
/// tau dx_v/dt = -x_v + k_v u                                   (servo-valve spool)
/// dP_L/dt     = -beta P_L - alpha A (dz_s - dz_u) + gamma sqrt(P_s - sgn(x_v) P_L) x_v
/// F           = A P_L
/// ```
///
/// linearised about `x_v = 0, P_L = 0`: `dF/dt = -beta F - alpha A^2 v_defl + A gamma sqrt(P_s) x_v`,
/// where `v_defl` is the suspension deflection rate (body minus wheel). The
/// term `-alpha A^2 v_defl` is the piston-velocity feedback: a moving piston
/// changes the chamber volumes, so the hydraulics act as a stiff spring
/// (`alpha A^2`, about 5 MN/m) in series with leakage, coupling the actuator to
/// the suspension motion.
///
/// The spool state is scaled to force units: `s = x_v A gamma sqrt(P_s) / beta`
/// is the force the spool position would hold against a blocked piston, and
/// the command `cmd` (N) is the blocked-piston force demanded, so
/// `tau ds/dt = cmd - s`, `dF/dt = beta (s - F) - alpha A^2 v_defl`. With the
/// piston blocked the steady force equals the command.
///
/// Default values: A. Alleyne and J. K. Hedrick, "Nonlinear adaptive control
/// of active suspensions", IEEE Trans. Control Systems Technology 3(1):94-101,
/// 1995 (`A`, `alpha`, `beta`, `gamma`, `P_s`), and J.-S. Lin and
/// I. Kanellakopoulos, "Nonlinear design of active suspensions", IEEE Control
/// Systems Magazine 17(3):45-59, 1997 (the same values and the servo-valve
/// time constant `tau = 1/30 s`). They are SI values of one actuator on a
/// quarter-car rig (sprung mass 290 kg, about a quarter of the thesis car's
/// 1136 kg), so they are used unchanged at each corner of the full car.
///
/// # What a zero command means, and the bypass
///
/// With the spool centred (`x_v = 0`, zero command) no oil flows through
/// the servo-valve: the cylinder's chambers are closed except for the
/// cross-piston leakage `C_tp` (`beta = alpha C_tp = 1/s`, i.e.
/// `C_tp = 2.2e-14 m^3/(s Pa)`). A closed cylinder is a hydraulic lock: the
/// force law above with `s = 0`, `dF/dt = -beta F - alpha A^2 v_defl`, is a
/// spring `k_h = alpha A^2` (5.07 MN/m) in series with a damper
/// `k_h / beta = A^2 / C_tp` (5 MN s/m), nearly a rigid link between body
/// and wheel (the car then rides on its tyres, a mode with damping ratio
/// below 0.001). Real suspension actuators are not locked when unpowered:
/// they have a bypass (a bypass valve or orifice between the chambers, or
/// the spool's own underlap) that lets oil flow from one chamber to the
/// other. Linearised, a bypass of flow coefficient `C_bp` (m^3/(s Pa),
/// flow `C_bp P_L`) adds to the leakage in the pressure equation:
///
/// ```text
/// dP_L/dt = (4 beta_e / V_t) (Q_valve - A v_defl - (C_tp + C_bp) P_L)
///         = -(beta + alpha C_bp) P_L - alpha A v_defl + gamma sqrt(P_s) x_v
/// ```
///
/// so the total leakage rate is `beta_total = beta + alpha C_bp`, and with a
/// zero command the actuator is the spring `k_h` in series with a damper
/// `c_bypass = k_h / beta_total = A^2 / (C_tp + C_bp)`. Below the corner
/// frequency `beta_total` (rad/s) that is a damper `c_bypass` in parallel
/// with the passive suspension. The default `C_bp = 5.61e-11 m^3/(s Pa)`
/// gives `c_bypass` = 2000 N s/m (half the thesis car's front damper):
/// the zero-command car is then a well-damped passive car. At 1 MPa across
/// the piston the bypass passes 5.6e-5 m^3/s (3.4 L/min), a small orifice.
/// With a command the spool state still holds the blocked-piston force (a
/// larger physical valve opening makes up for the flow lost through the
/// bypass), and a moving piston loses `c_bypass v_defl` of it at low
/// frequency: `F -> s - c_bypass v_defl`. `bypass_leakage_m3_per_s_pa = 0`
/// gives the locked actuator of the cited papers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElectroHydraulicParams {
    /// Piston area `A`, m^2.
    pub piston_area_m2: f64,
    /// `alpha = 4 beta_e / V_t` (effective bulk modulus over total volume), N/m^5.
    pub alpha_n_per_m5: f64,
    /// `beta = alpha C_tp` (leakage), 1/s.
    pub beta_per_s: f64,
    /// `gamma = alpha C_d w / sqrt(rho)` (valve flow gain), N / (m^(5/2) kg^(1/2)).
    pub gamma: f64,
    /// Supply pressure `P_s`, Pa.
    pub supply_pressure_pa: f64,
    /// Servo-valve time constant `tau`, s.
    pub valve_time_constant_s: f64,
    /// Flow coefficient `C_bp` of the bypass between the chambers,
    /// m^3/(s Pa) (>= 0; default 5.61e-11, a bypass damping of 2000 N s/m;
    /// 0: a locked cylinder at zero command). See the type's docs.
    #[serde(default = "default_bypass")]
    pub bypass_leakage_m3_per_s_pa: f64,
}

/// Default bypass flow coefficient, m^3/(s Pa): `A^2 / 2000 N s/m` for the
/// default piston area (a zero-command bypass damping of 2000 N s/m).
pub const DEFAULT_BYPASS_LEAKAGE_M3_PER_S_PA: f64 = 3.35e-4 * 3.35e-4 / 2000.0;

fn default_bypass() -> f64 {
    DEFAULT_BYPASS_LEAKAGE_M3_PER_S_PA
}

impl Default for ElectroHydraulicParams {
    fn default() -> Self {
        Self {
            piston_area_m2: 3.35e-4,
            alpha_n_per_m5: 4.515e13,
            beta_per_s: 1.0,
            gamma: 1.545e9,
            supply_pressure_pa: 10_342_500.0,
            valve_time_constant_s: 1.0 / 30.0,
            bypass_leakage_m3_per_s_pa: DEFAULT_BYPASS_LEAKAGE_M3_PER_S_PA,
        }
    }
}

impl ElectroHydraulicParams {
    /// Hydraulic stiffness `alpha A^2`, N/m: the gain of the piston-velocity feedback.
    pub fn hydraulic_stiffness_n_per_m(&self) -> f64 {
        self.alpha_n_per_m5 * self.piston_area_m2 * self.piston_area_m2
    }

    /// Total leakage rate `beta_total = beta + alpha C_bp`, 1/s: the rate in
    /// `dF/dt = beta_total (s - F) - alpha A^2 v_defl`.
    pub fn total_leakage_per_s(&self) -> f64 {
        self.beta_per_s + self.alpha_n_per_m5 * self.bypass_leakage_m3_per_s_pa
    }

    /// The damping of the zero-command actuator below its corner frequency,
    /// N s/m: `alpha A^2 / beta_total = A^2 / (C_tp + C_bp)`.
    pub fn zero_command_damping_ns_per_m(&self) -> f64 {
        self.hydraulic_stiffness_n_per_m() / self.total_leakage_per_s()
    }

    /// Validates every field (all finite and > 0; the bypass >= 0).
    pub fn validate(&self) -> Result<()> {
        Rule::NonNegative.check("actuator.bypass_leakage_m3_per_s_pa", self.bypass_leakage_m3_per_s_pa)?;
        for (name, v) in [
            ("piston_area_m2", self.piston_area_m2),
            ("alpha_n_per_m5", self.alpha_n_per_m5),
            ("beta_per_s", self.beta_per_s),
            ("gamma", self.gamma),
            ("supply_pressure_pa", self.supply_pressure_pa),
            ("valve_time_constant_s", self.valve_time_constant_s),
        ] {
            Rule::Positive.check(&format!("actuator.{name}"), v)?;
        }
        Ok(())
    }
}

/// Which actuator model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorKind {
    /// Force equals command.
    Ideal,
    /// First-order lag.
    FirstOrder,
    /// Linearised electro-hydraulic servo actuator.
    ElectroHydraulic,
}

impl ActuatorKind {
    /// Every kind with its name as used in TOML and on the command line.
    pub const ALL: [(ActuatorKind, &'static str); 3] = [
        (ActuatorKind::Ideal, "ideal"),
        (ActuatorKind::FirstOrder, "first_order"),
        (ActuatorKind::ElectroHydraulic, "electro_hydraulic"),
    ];

    /// Parses `ideal`, `first_order` or `electro_hydraulic`.
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(k, _)| *k)
            .ok_or_else(|| Error::UnknownName {
                what: "actuator model".into(),
                name: name.into(),
                expected: Self::ALL.map(|(_, n)| n).join(", "),
            })
    }

    /// The name used in TOML and on the command line.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(k, _)| *k == self).map(|(_, n)| *n).unwrap_or("ideal")
    }
}

/// A resolved, validated actuator model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Actuator {
    /// Force equals command.
    Ideal,
    /// First-order lag with the given bandwidth (Hz, the -3 dB frequency).
    FirstOrder {
        /// Bandwidth, Hz.
        bandwidth_hz: f64,
    },
    /// Linearised electro-hydraulic actuator.
    ElectroHydraulic(ElectroHydraulicParams),
}

/// Default bandwidth of the first-order actuator, Hz.
pub const DEFAULT_BANDWIDTH_HZ: f64 = 10.0;

impl Actuator {
    /// The model with its default parameters.
    pub fn default_of(kind: ActuatorKind) -> Self {
        match kind {
            ActuatorKind::Ideal => Actuator::Ideal,
            ActuatorKind::FirstOrder => Actuator::FirstOrder { bandwidth_hz: DEFAULT_BANDWIDTH_HZ },
            ActuatorKind::ElectroHydraulic => Actuator::ElectroHydraulic(ElectroHydraulicParams::default()),
        }
    }

    /// Which kind this is.
    pub fn kind(&self) -> ActuatorKind {
        match self {
            Actuator::Ideal => ActuatorKind::Ideal,
            Actuator::FirstOrder { .. } => ActuatorKind::FirstOrder,
            Actuator::ElectroHydraulic(_) => ActuatorKind::ElectroHydraulic,
        }
    }

    /// Number of states per corner.
    pub fn states_per_corner(&self) -> usize {
        match self {
            Actuator::Ideal => 0,
            Actuator::FirstOrder { .. } => 1,
            Actuator::ElectroHydraulic(_) => 2,
        }
    }

    /// Validates the parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            Actuator::Ideal => Ok(()),
            Actuator::FirstOrder { bandwidth_hz } => Rule::Positive.check("actuator.bandwidth_hz", *bandwidth_hz),
            Actuator::ElectroHydraulic(p) => p.validate(),
        }
    }
}

/// The `[actuator]` table of a scenario or actuator TOML: a model name and
/// the parameters that model takes (unknown or inapplicable keys are errors).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// `ideal` (default), `first_order` or `electro_hydraulic`.
    #[serde(default)]
    pub model: Option<String>,
    /// First-order bandwidth, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandwidth_hz: Option<f64>,
    /// Electro-hydraulic piston area, m^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub piston_area_m2: Option<f64>,
    /// Electro-hydraulic alpha, N/m^5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_n_per_m5: Option<f64>,
    /// Electro-hydraulic beta, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_per_s: Option<f64>,
    /// Electro-hydraulic gamma.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// Electro-hydraulic supply pressure, Pa.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supply_pressure_pa: Option<f64>,
    /// Electro-hydraulic servo-valve time constant, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub valve_time_constant_s: Option<f64>,
    /// Electro-hydraulic bypass flow coefficient, m^3/(s Pa).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bypass_leakage_m3_per_s_pa: Option<f64>,
    /// Command saturation, N (any model; used by the simulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_limit_n: Option<f64>,
    /// Command rate limit, N/s (any model; used by the simulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_limit_n_per_s: Option<f64>,
}

impl ActuatorSpec {
    /// The command limits given in the table.
    pub fn limits(&self) -> crate::sim::ActuatorLimits {
        crate::sim::ActuatorLimits { force_limit_n: self.force_limit_n, rate_limit_n_per_s: self.rate_limit_n_per_s }
    }

    /// Resolves to a validated [`Actuator`]; a parameter that the chosen
    /// model does not take is an error naming it.
    ///
    /// ```
    /// use fullcar_core::params::{Actuator, ActuatorSpec};
    /// let spec = ActuatorSpec { model: Some("first_order".into()), bandwidth_hz: Some(5.0), ..Default::default() };
    /// assert_eq!(spec.resolve().unwrap(), Actuator::FirstOrder { bandwidth_hz: 5.0 });
    /// ```
    pub fn resolve(&self) -> Result<Actuator> {
        let kind = ActuatorKind::parse(self.model.as_deref().unwrap_or("ideal"))?;
        let eh = [
            ("piston_area_m2", self.piston_area_m2),
            ("alpha_n_per_m5", self.alpha_n_per_m5),
            ("beta_per_s", self.beta_per_s),
            ("gamma", self.gamma),
            ("supply_pressure_pa", self.supply_pressure_pa),
            ("valve_time_constant_s", self.valve_time_constant_s),
            ("bypass_leakage_m3_per_s_pa", self.bypass_leakage_m3_per_s_pa),
        ];
        let reject = |name: &str| -> Result<Actuator> {
            Err(Error::InapplicableParameter {
                field: format!("actuator.{name}"),
                reason: format!("is not a parameter of the {} actuator", kind.name()),
            })
        };
        if kind != ActuatorKind::ElectroHydraulic {
            if let Some((name, _)) = eh.iter().find(|(_, v)| v.is_some()) {
                return reject(name);
            }
        }
        if kind != ActuatorKind::FirstOrder && self.bandwidth_hz.is_some() {
            return reject("bandwidth_hz");
        }
        let act = match kind {
            ActuatorKind::Ideal => Actuator::Ideal,
            ActuatorKind::FirstOrder => Actuator::FirstOrder {
                bandwidth_hz: self.bandwidth_hz.unwrap_or(DEFAULT_BANDWIDTH_HZ),
            },
            ActuatorKind::ElectroHydraulic => {
                let d = ElectroHydraulicParams::default();
                Actuator::ElectroHydraulic(ElectroHydraulicParams {
                    piston_area_m2: self.piston_area_m2.unwrap_or(d.piston_area_m2),
                    alpha_n_per_m5: self.alpha_n_per_m5.unwrap_or(d.alpha_n_per_m5),
                    beta_per_s: self.beta_per_s.unwrap_or(d.beta_per_s),
                    gamma: self.gamma.unwrap_or(d.gamma),
                    supply_pressure_pa: self.supply_pressure_pa.unwrap_or(d.supply_pressure_pa),
                    valve_time_constant_s: self.valve_time_constant_s.unwrap_or(d.valve_time_constant_s),
                    bypass_leakage_m3_per_s_pa: self.bypass_leakage_m3_per_s_pa.unwrap_or(d.bypass_leakage_m3_per_s_pa),
                })
            }
        };
        act.validate()?;
        Ok(act)
    }
}
