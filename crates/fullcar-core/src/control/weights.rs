//! LQR weights: explicit matrices, Bryson's rule, or the output-weighted
//! ride cost.
//!
//! The ride cost weighs performance outputs `z = C_z x + D_z u` and the
//! commands: `J = integral z' W z + u' R_u u`, so that
//! `Q = C_z' W C_z`, `N = C_z' W D_z`, `R = R_u + D_z' W D_z`. The body
//! accelerations have feed-through from the actuator forces, which is where
//! the cross term `N` of the thesis's eq. 3.27 comes from.

use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::params::{Rule, VehicleParams};
use faer::Mat;
use serde::{Deserialize, Serialize};

/// Limits of Bryson's rule on the states: each state is weighted by
/// `1 / limit^2`, each command by `1 / force_limit^2`.
///
/// Defaults: heave, wheel heights 0.05 m; pitch, roll 0.05 rad; heave rate
/// 0.5 m/s; pitch and roll rates 0.5 rad/s; wheel velocities 2 m/s;
/// actuator states (valve, force) 2000 N; commands 2000 N.
/// (A name ending in `_` is a prefix.)
pub const BRYSON_LIMITS: [(&str, f64); 10] = [
    ("heave", 0.05),
    ("pitch", 0.05),
    ("roll", 0.05),
    ("wheel_z_", 0.05),
    ("heave_rate", 0.5),
    ("pitch_rate", 0.5),
    ("roll_rate", 0.5),
    ("wheel_vel_", 2.0),
    ("actuator_", 2000.0),
    ("valve_", 2000.0),
];

/// Default command scale of Bryson's rule and the ride cost, N.
pub const FORCE_SCALE_N: f64 = 2000.0;

/// The ride cost: `(output prefix, scale)`, each output weighted by
/// `1/scale^2`. Suspension deflections are scaled by the vehicle's
/// `rattle_space_m`.
///
/// Defaults: heave acceleration 0.5 m/s^2, pitch and roll accelerations
/// 0.5 rad/s^2, tyre deflection 0.01 m (about half the static tyre
/// deflection of the thesis car), commands 2000 N.
pub const RIDE_SCALES: [(&str, f64); 4] =
    [("heave_accel", 0.5), ("pitch_accel", 0.5), ("roll_accel", 0.5), ("tyre_defl_", 0.01)];

/// Which weights an LQR uses (the `weights` key of `[controller]`).
/// Unknown keys of a table are errors (`N` for `n` would otherwise drop
/// the cross term):
///
/// ```
/// use fullcar_core::control::ControllerSpec;
/// let e = toml::from_str::<ControllerSpec>("weights = { q = [[1.0]], r = [[1.0]], N = [[0.0]] }").unwrap_err();
/// assert!(e.to_string().contains("unknown key 'N'"), "{e}");
/// assert!(toml::from_str::<ControllerSpec>("weights = { ride = { accel = 2.0 }, colour = 1 }").is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "RawWeights")]
pub enum WeightsSpec {
    /// `"bryson"` or `"ride"`.
    Named(String),
    /// Explicit matrices on the design model: `{ q = [[..]], r = [[..]], n = [[..]] }`.
    Explicit {
        /// State weight, `nx x nx`.
        q: Vec<Vec<f64>>,
        /// Command weight, `nu x nu`.
        r: Vec<Vec<f64>>,
        /// Optional cross weight, `nx x nu`.
        #[serde(default)]
        n: Option<Vec<Vec<f64>>>,
    },
    /// The ride cost with its terms scaled: `{ ride = { accel = 2.0, force = 0.5 } }`.
    Ride {
        /// Multipliers of the ride-cost terms.
        ride: RideMultipliers,
    },
}

/// What the `weights` key holds before its table's keys are checked.
#[derive(Deserialize)]
#[serde(untagged, expecting = "\"ride\", \"bryson\", a table { q, r, n } or { ride = { .. } }")]
enum RawWeights {
    Named(String),
    Table(toml::Table),
}

/// The explicit matrices of a `weights` table (its keys checked first).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExplicitWeights {
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
    #[serde(default)]
    n: Option<Vec<Vec<f64>>>,
}

/// The ride multipliers of a `weights` table.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RideWeights {
    ride: RideMultipliers,
}

impl TryFrom<RawWeights> for WeightsSpec {
    type Error = String;

    fn try_from(raw: RawWeights) -> std::result::Result<Self, String> {
        let table = match raw {
            RawWeights::Named(n) => return Ok(WeightsSpec::Named(n)),
            RawWeights::Table(t) => t,
        };
        let ride = table.contains_key("ride");
        let allowed: &[&str] = if ride { &["ride"] } else { &["q", "r", "n"] };
        if let Some(k) = table.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(format!(
                "controller.weights: unknown key '{}' (expected {})",
                crate::error::echo(k),
                if ride { "ride = { .. } alone" } else { "q, r and optionally n; or ride" }
            ));
        }
        let value = toml::Value::Table(table);
        if ride {
            let w: RideWeights = value.try_into().map_err(|e| format!("controller.weights: {e}"))?;
            Ok(WeightsSpec::Ride { ride: w.ride })
        } else {
            let w: ExplicitWeights = value.try_into().map_err(|e| format!("controller.weights: {e}"))?;
            Ok(WeightsSpec::Explicit { q: w.q, r: w.r, n: w.n })
        }
    }
}

fn one() -> f64 {
    1.0
}

/// Multipliers of the ride-cost weights (each default 1, must be > 0):
/// `accel` on the heave, pitch and roll accelerations, `susp_defl` on the
/// suspension deflections, `tyre_defl` on the tyre deflections, `force` on
/// the commands. `weights = "ride"` is all four at 1.
///
/// ```
/// use fullcar_core::control::{RideMultipliers, WeightsSpec};
/// let w: WeightsSpec = toml::from_str::<toml::Table>("w = { ride = { accel = 4.0 } }").unwrap()["w"].clone().try_into().unwrap();
/// assert_eq!(w, WeightsSpec::Ride { ride: RideMultipliers { accel: 4.0, ..Default::default() } });
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RideMultipliers {
    /// Multiplier of the body acceleration weights.
    #[serde(default = "one")]
    pub accel: f64,
    /// Multiplier of the suspension deflection weights.
    #[serde(default = "one")]
    pub susp_defl: f64,
    /// Multiplier of the tyre deflection weights.
    #[serde(default = "one")]
    pub tyre_defl: f64,
    /// Multiplier of the command weights.
    #[serde(default = "one")]
    pub force: f64,
}

impl Default for RideMultipliers {
    fn default() -> Self {
        Self { accel: 1.0, susp_defl: 1.0, tyre_defl: 1.0, force: 1.0 }
    }
}

impl RideMultipliers {
    /// Checks every multiplier is finite and > 0.
    pub fn validate(&self) -> Result<()> {
        for (k, v) in [("accel", self.accel), ("susp_defl", self.susp_defl), ("tyre_defl", self.tyre_defl), ("force", self.force)] {
            Rule::Positive.check(&format!("controller.weights.ride.{k}"), v)?;
        }
        Ok(())
    }

    fn of_output(&self, name: &str) -> f64 {
        if name.starts_with("susp_defl_") {
            self.susp_defl
        } else if name.starts_with("tyre_defl_") {
            self.tyre_defl
        } else {
            self.accel
        }
    }
}

impl Default for WeightsSpec {
    fn default() -> Self {
        WeightsSpec::Named("ride".into())
    }
}

/// LQR weight matrices for a design model.
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    /// State weight.
    pub q: Mat<f64>,
    /// Command weight.
    pub r: Mat<f64>,
    /// Cross weight (zero when unused).
    pub n: Mat<f64>,
}

fn rows_to_mat(name: &str, rows: &[Vec<f64>], nr: usize, nc: usize) -> Result<Mat<f64>> {
    if rows.len() != nr || rows.iter().any(|r| r.len() != nc) {
        return Err(Error::Dimension(format!("controller.weights.{name} must be {nr}x{nc}")));
    }
    Ok(Mat::from_fn(nr, nc, |i, j| rows[i][j]))
}

/// The command columns of a design model (inputs `force_*` or `cmd_*`).
pub fn command_inputs(sys: &StateSpace) -> Vec<usize> {
    sys.input_names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.starts_with("force_") || n.starts_with("cmd_"))
        .map(|(i, _)| i)
        .collect()
}

impl WeightsSpec {
    /// The weights for `design` (a model from `build_model`, possibly
    /// reduced: then the named outputs are still there).
    pub fn weights(&self, design: &StateSpace, vehicle: &VehicleParams) -> Result<Weights> {
        let cmd = command_inputs(design);
        let (nx, nu) = (design.nx(), cmd.len());
        match self {
            WeightsSpec::Named(n) if n == "bryson" => bryson(design, nu),
            WeightsSpec::Named(n) if n == "ride" => ride(design, &cmd, vehicle, &RideMultipliers::default()),
            WeightsSpec::Ride { ride: m } => {
                m.validate()?;
                ride(design, &cmd, vehicle, m)
            }
            WeightsSpec::Named(n) => Err(Error::UnknownName {
                what: "weights".into(),
                name: n.clone(),
                expected: "bryson, ride, or a table {q, r, n}".into(),
            }),
            WeightsSpec::Explicit { q, r, n } => Ok(Weights {
                q: rows_to_mat("q", q, nx, nx)?,
                r: rows_to_mat("r", r, nu, nu)?,
                n: match n {
                    Some(n) => rows_to_mat("n", n, nx, nu)?,
                    None => Mat::zeros(nx, nu),
                },
            }),
        }
    }
}

fn bryson(design: &StateSpace, nu: usize) -> Result<Weights> {
    let nx = design.nx();
    let mut q = Mat::zeros(nx, nx);
    for (i, name) in design.state_names.iter().enumerate() {
        let limit = BRYSON_LIMITS
            .iter()
            .find(|(p, _)| if p.ends_with('_') { name.starts_with(p) } else { name == p })
            .map(|(_, l)| *l)
            .ok_or_else(|| {
                Error::NoSolution(format!(
                    "Bryson's rule has no limit for state '{name}' (a reduced design model has no physical states: use weights = \"ride\")"
                ))
            })?;
        q[(i, i)] = 1.0 / (limit * limit);
    }
    let r = Mat::from_fn(nu, nu, |i, j| if i == j { 1.0 / (FORCE_SCALE_N * FORCE_SCALE_N) } else { 0.0 });
    Ok(Weights { q, r, n: Mat::zeros(nx, nu) })
}

fn ride(design: &StateSpace, cmd: &[usize], vehicle: &VehicleParams, m: &RideMultipliers) -> Result<Weights> {
    let (nx, nu) = (design.nx(), cmd.len());
    let mut scales: Vec<(usize, f64)> = Vec::new();
    for (i, name) in design.output_names.iter().enumerate() {
        let s = if name.starts_with("susp_defl_") {
            Some(vehicle.rattle_space_m)
        } else {
            RIDE_SCALES.iter().find(|(p, _)| name.starts_with(p)).map(|(_, s)| *s)
        };
        if let Some(s) = s {
            scales.push((i, s / m.of_output(name).sqrt()));
        }
    }
    if scales.is_empty() {
        return Err(Error::NoSolution("the design model has none of the ride-cost outputs".into()));
    }
    let mut q = Mat::zeros(nx, nx);
    let mut n = Mat::zeros(nx, nu);
    let mut r = Mat::from_fn(nu, nu, |i, j| if i == j { m.force / (FORCE_SCALE_N * FORCE_SCALE_N) } else { 0.0 });
    for &(o, s) in &scales {
        let w = 1.0 / (s * s);
        for i in 0..nx {
            let ci = design.c[(o, i)];
            if ci != 0.0 {
                for j in 0..nx {
                    q[(i, j)] += w * ci * design.c[(o, j)];
                }
            }
            for (k, &uc) in cmd.iter().enumerate() {
                n[(i, k)] += w * ci * design.d[(o, uc)];
            }
        }
        for (k, &uk) in cmd.iter().enumerate() {
            for (l, &ul) in cmd.iter().enumerate() {
                r[(k, l)] += w * design.d[(o, uk)] * design.d[(o, ul)];
            }
        }
    }
    Ok(Weights { q, r, n })
}
