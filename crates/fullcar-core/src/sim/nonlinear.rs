//! The nonlinear plant in the simulation loop: which plant a scenario
//! simulates, and the nonlinear plant's outputs.
//!
//! A [`Plant`](super::Plant) always carries the linear model (controllers
//! are designed on it, and its step is checked on its eigenvalues); a
//! nonlinear plant also carries a [`NonlinearPlant`], and the loop then
//! advances the state by classic RK4 on [`NonlinearModel::rhs`] instead of
//! the linear step.
//!
//! # Outputs
//!
//! Every output of the linear model is linear in the state and the inputs
//! except where a force enters: the accelerations (`*_accel`) and the tyre
//! forces (`tyre_force_*`). The nonlinear forces differ from the linear
//! ones by the [`residuals`](NonlinearModel::residuals) `r_s` (suspension,
//! acting as an actuator force does) and `r_t` (tyre), so the plant's
//! outputs are `y = C x + D w + D_s r_s + D_t r_t` with `D_s`, `D_t` the
//! linear mechanical model's feed-through of a corner force and of a tyre
//! force (the road input over the tyre stiffness), except on the rows
//! that are not forces (`actuator_force_*` under `D_s`: the actuators are
//! linear; `tyre_defl_*` under `D_t`: a deflection). The recorder and the
//! sensors take these columns as three more inputs per corner, formed once
//! per step (the residuals do not depend on the command). The plant adds
//! the outputs `bump_stop_force_*` (N, positive in compression).

use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::model::{build_model, mechanical_model, stiff_elements, Layout, ModelKind, NonlinearModel, StiffElement};
use crate::params::{Actuator, VehicleParams};
use faer::Mat;
use serde::{Deserialize, Serialize};

/// Which plant a run simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantModel {
    /// The linear state-space model (exact ZOH or RK4), as designed on.
    #[default]
    Linear,
    /// The nonlinear plant ([`NonlinearModel`]) by fixed-step RK4.
    Nonlinear,
}

impl PlantModel {
    /// Parses `linear` or `nonlinear`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "linear" => Ok(Self::Linear),
            "nonlinear" => Ok(Self::Nonlinear),
            _ => Err(Error::UnknownName { what: "plant".into(), name: name.into(), expected: "linear, nonlinear".into() }),
        }
    }

    /// The name used in TOML and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Nonlinear => "nonlinear",
        }
    }
}

/// The nonlinear model with its output map (see the module docs).
#[derive(Debug, Clone)]
pub struct NonlinearPlant {
    /// The right-hand side.
    pub model: NonlinearModel,
    /// `C` of every output: the linear model's rows, then `bump_stop_force_*`.
    pub c: Mat<f64>,
    /// `[D, D_s, D_t, D_b]`: the linear model's `D`, then the residuals' columns.
    pub d: Mat<f64>,
    /// Output names: the linear model's, then `bump_stop_force_*`.
    pub output_names: Vec<String>,
    /// The elements at their stiffest tangents ([`stiff_elements`]), each
    /// with what it adds to the linear model's `A` there (the RK4 step
    /// check adds it to the closed loop's).
    pub stiff: Vec<(StiffElement, Mat<f64>)>,
}

impl NonlinearPlant {
    /// The nonlinear plant of `vehicle`, `kind`, `actuator`; `sys` is the
    /// linear model `build_model` gives for them.
    pub fn new(vehicle: &VehicleParams, kind: ModelKind, actuator: &Actuator, sys: &StateSpace) -> Result<Self> {
        let model = NonlinearModel::new(vehicle, kind, actuator)?;
        let layout = Layout::new(vehicle, kind);
        let mech = mechanical_model(&layout)?;
        if mech.output_names != sys.output_names || (model.nx(), model.nu()) != (sys.nx(), sys.nu()) {
            return Err(Error::Dimension("the nonlinear plant's layout differs from the linear model's".into()));
        }
        let nc = layout.corners.len();
        let (ny, nu, nx) = (sys.ny(), sys.nu(), sys.nx());
        let nr = model.n_residuals();
        let is = |row: usize, prefix: &str| sys.output_names[row].starts_with(prefix);
        let d = Mat::from_fn(ny + nc, nu + nr, |i, j| {
            if j < nu {
                return if i < ny { sys.d[(i, j)] } else { 0.0 };
            }
            let (block, c) = ((j - nu) / nc, (j - nu) % nc);
            match block {
                _ if i >= ny => if block == 2 && i - ny == c { 1.0 } else { 0.0 },
                0 if !is(i, "actuator_force_") => mech.d[(i, c)],
                1 if !is(i, "tyre_defl_") => mech.d[(i, nc + c)] / layout.corners[c].tyre_stiffness_n_per_m,
                _ => 0.0,
            }
        });
        let c = Mat::from_fn(ny + nc, nx, |i, j| if i < ny { sys.c[(i, j)] } else { 0.0 });
        let mut output_names = sys.output_names.clone();
        output_names.extend(layout.corners.iter().map(|c| format!("bump_stop_force_{}", c.name)));
        let mut stiff = Vec::new();
        for e in stiff_elements(vehicle) {
            let delta = &build_model(&e.vehicle, kind, actuator)?.a - &sys.a;
            // (An element of an axle this model does not have adds nothing.)
            if (0..nx).any(|i| (0..nx).any(|j| delta[(i, j)] != 0.0)) {
                stiff.push((e, delta));
            }
        }
        Ok(Self { model, c, d, output_names, stiff })
    }
}
