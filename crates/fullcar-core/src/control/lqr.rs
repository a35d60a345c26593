//! LQR design on the full or a balanced-truncation reduced model, with or
//! without the actuator dynamics in the design model.

use super::state_feedback::StateFeedback;
use super::weights::{command_inputs, Weights, WeightsSpec, FORCE_SCALE_N, RIDE_SCALES};
use crate::error::{Error, Result};
use crate::lti::{balred, care, BalredMethod, BalredResult, ReductionOrder, RiccatiSolution, StateSpace};
use crate::model::{build_model, ModelKind};
use crate::params::{Actuator, VehicleParams};
use crate::sim::Plant;
use faer::Mat;

/// Which model the LQR is designed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignModel {
    /// The full design model.
    Full,
    /// A balanced truncation of it, of this order.
    Reduced(usize),
}

/// What to design.
#[derive(Debug, Clone, PartialEq)]
pub struct LqrSpec {
    /// Full or reduced design model.
    pub design_model: DesignModel,
    /// Whether the design model includes the plant's actuator dynamics
    /// (otherwise it assumes an ideal actuator).
    pub include_actuator_dynamics: bool,
    /// The weights.
    pub weights: WeightsSpec,
}

impl Default for LqrSpec {
    fn default() -> Self {
        Self { design_model: DesignModel::Full, include_actuator_dynamics: true, weights: WeightsSpec::default() }
    }
}

/// A finished LQR design and everything needed to report it.
#[derive(Debug, Clone)]
pub struct LqrDesign {
    /// The (unreduced) design model.
    pub design_sys: StateSpace,
    /// The balanced truncation, when the design model is reduced.
    pub reduction: Option<BalredResult>,
    /// The model the Riccati equation was solved on (reduced or not).
    pub lqr_sys: StateSpace,
    /// Weights on `lqr_sys`.
    pub weights: Weights,
    /// The Riccati solution on `lqr_sys` (`k` is the gain on its states).
    pub solution: RiccatiSolution,
    /// The gain on the named states of `design_sys` (`K T_left` when reduced).
    pub k_named: Mat<f64>,
}

/// Output prefixes the reduction keeps (the ride-cost outputs), with scales.
fn reduction_outputs(sys: &StateSpace, vehicle: &VehicleParams) -> Vec<(usize, f64)> {
    sys.output_names
        .iter()
        .enumerate()
        .filter_map(|(i, n)| {
            if n.starts_with("susp_defl_") {
                Some((i, vehicle.rattle_space_m))
            } else {
                RIDE_SCALES.iter().find(|(p, _)| n.starts_with(p)).map(|(_, s)| (i, *s))
            }
        })
        .collect()
}

/// Reduces `sys` by balanced truncation of the map from scaled commands and
/// road inputs to the scaled ride outputs (each output divided by its
/// ride-cost scale, commands by 2000 N, road heights by 0.05 m), so that the
/// gramians weigh commensurate quantities. The reduced system keeps the
/// physical (unscaled) outputs and inputs and their names.
pub fn reduce_for_design(sys: &StateSpace, vehicle: &VehicleParams, order: usize) -> Result<(StateSpace, BalredResult)> {
    let outs = reduction_outputs(sys, vehicle);
    let in_scale: Vec<f64> = sys
        .input_names
        .iter()
        .map(|n| if n.starts_with("road_rate_") { 0.5 } else if n.starts_with("road_") { 0.05 } else { FORCE_SCALE_N })
        .collect();
    let b = Mat::from_fn(sys.nx(), sys.nu(), |i, j| sys.b[(i, j)] * in_scale[j]);
    let c = Mat::from_fn(outs.len(), sys.nx(), |i, j| sys.c[(outs[i].0, j)] / outs[i].1);
    let d = Mat::from_fn(outs.len(), sys.nu(), |i, j| sys.d[(outs[i].0, j)] * in_scale[j] / outs[i].1);
    let names: Vec<String> = outs.iter().map(|(i, _)| sys.output_names[*i].clone()).collect();
    let scaled = StateSpace::with_names(sys.a.clone(), b, c, d, sys.state_names.clone(), sys.input_names.clone(), names)?;
    let red = balred(&scaled, ReductionOrder::Order(order), BalredMethod::Truncate)?;
    let r = &red.sys;
    let br = Mat::from_fn(r.nx(), r.nu(), |i, j| r.b[(i, j)] / in_scale[j]);
    let cr = Mat::from_fn(r.ny(), r.nx(), |i, j| r.c[(i, j)] * outs[i].1);
    let dr = Mat::from_fn(r.ny(), r.nu(), |i, j| r.d[(i, j)] * outs[i].1 / in_scale[j]);
    let physical = StateSpace::with_names(
        r.a.clone(),
        br,
        cr,
        dr,
        r.state_names.clone(),
        r.input_names.clone(),
        r.output_names.clone(),
    )?;
    Ok((physical, red))
}

/// The design model for `spec`: the plant's model kind, with the plant's
/// actuator or (if `include_actuator_dynamics` is false) an ideal one.
pub fn design_model(vehicle: &VehicleParams, kind: ModelKind, actuator: &Actuator, spec: &LqrSpec) -> Result<StateSpace> {
    let act = if spec.include_actuator_dynamics { *actuator } else { Actuator::Ideal };
    build_model(vehicle, kind, &act)
}

/// Designs the LQR of `spec` for a car with `vehicle`, `kind`, `actuator`.
pub fn design_lqr(vehicle: &VehicleParams, kind: ModelKind, actuator: &Actuator, spec: &LqrSpec) -> Result<LqrDesign> {
    let design_sys = design_model(vehicle, kind, actuator, spec)?;
    let (lqr_sys, reduction) = match spec.design_model {
        DesignModel::Full => (design_sys.clone(), None),
        DesignModel::Reduced(order) => {
            if order == 0 || order >= design_sys.nx() {
                return Err(Error::invalid(
                    "controller.reduced_order",
                    format!("must be between 1 and {} (the design model's order minus one)", design_sys.nx() - 1),
                    order as f64,
                ));
            }
            let (r, red) = reduce_for_design(&design_sys, vehicle, order)?;
            (r, Some(red))
        }
    };
    let weights = spec.weights.weights(&lqr_sys, vehicle)?;
    let cmd = command_inputs(&lqr_sys);
    let b = Mat::from_fn(lqr_sys.nx(), cmd.len(), |i, j| lqr_sys.b[(i, cmd[j])]);
    let solution = care(lqr_sys.a.as_ref(), b.as_ref(), weights.q.as_ref(), weights.r.as_ref(), Some(weights.n.as_ref()))?;
    let k_named = match &reduction {
        Some(red) => &solution.k * &red.t_left,
        None => solution.k.clone(),
    };
    Ok(LqrDesign { design_sys, reduction, lqr_sys, weights, solution, k_named })
}

impl LqrDesign {
    /// The controller `u = -K x` on `plant`, matching design states to plant
    /// states by name.
    pub fn controller(&self, name: &str, plant: &Plant) -> Result<StateFeedback> {
        StateFeedback::from_design(name, plant, &self.k_named, &self.design_sys.state_names, None)
    }
}
