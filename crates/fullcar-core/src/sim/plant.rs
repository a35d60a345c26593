//! The simulated plant: a model split into command and road inputs.

use super::nonlinear::{NonlinearPlant, PlantModel};
use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::model::{build_model, ModelKind};
use crate::params::{Actuator, VehicleParams};
use faer::Mat;

/// Corner suffixes in road order `[fl, fr, rl, rr]`.
pub const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// A model ready to simulate: `x' = A x + B_u u + B_w w`,
/// `y = C x + D_u u + D_w w`, where `u` are the actuator inputs
/// (`force_*` or `cmd_*`) and `w` the road heights (and rates).
#[derive(Debug, Clone)]
pub struct Plant {
    /// The full model.
    pub sys: StateSpace,
    /// Indices of the actuator inputs in `sys`.
    pub command_inputs: Vec<usize>,
    /// For each road-height input of `sys`: (input index, corner 0..4).
    pub road_inputs: Vec<(usize, usize)>,
    /// For each road-rate input of `sys`: (input index, corner 0..4).
    pub road_rate_inputs: Vec<(usize, usize)>,
    /// The nonlinear plant the loop integrates instead of `sys`, if any
    /// (see [`Plant::of`]); `sys` is then its linearisation.
    pub nonlinear: Option<Box<NonlinearPlant>>,
}

fn corner_of(name: &str, prefix: &str) -> Option<usize> {
    let suffix = name.strip_prefix(prefix)?;
    CORNERS.iter().position(|c| *c == suffix)
}

impl Plant {
    /// Splits the inputs of a model built by [`build_model`](crate::model::build_model).
    pub fn new(sys: StateSpace) -> Result<Self> {
        let mut command_inputs = Vec::new();
        let mut road_inputs = Vec::new();
        let mut road_rate_inputs = Vec::new();
        for (i, n) in sys.input_names.iter().enumerate() {
            if n.starts_with("force_") || n.starts_with("cmd_") {
                command_inputs.push(i);
            } else if let Some(c) = corner_of(n, "road_rate_") {
                road_rate_inputs.push((i, c));
            } else if let Some(c) = corner_of(n, "road_") {
                road_inputs.push((i, c));
            } else {
                return Err(Error::UnknownName {
                    what: "plant input".into(),
                    name: n.clone(),
                    expected: "force_*, cmd_*, road_*, road_rate_*".into(),
                });
            }
        }
        Ok(Self { sys, command_inputs, road_inputs, road_rate_inputs, nonlinear: None })
    }

    /// The `model` plant (linear or nonlinear) of `kind` for `vehicle` with `actuator`.
    pub fn of(vehicle: &VehicleParams, kind: ModelKind, actuator: &Actuator, model: PlantModel) -> Result<Self> {
        let mut plant = Self::new(build_model(vehicle, kind, actuator)?)?;
        if model == PlantModel::Nonlinear {
            plant.nonlinear = Some(Box::new(NonlinearPlant::new(vehicle, kind, actuator, &plant.sys)?));
        }
        Ok(plant)
    }

    /// Which plant this is.
    pub fn model(&self) -> PlantModel {
        if self.nonlinear.is_some() { PlantModel::Nonlinear } else { PlantModel::Linear }
    }

    /// Names of the outputs a run records (the linear model's, and the
    /// nonlinear plant's own after them).
    pub fn output_names(&self) -> &[String] {
        self.nonlinear.as_ref().map_or(&self.sys.output_names, |n| &n.output_names)
    }

    /// `C` and `D` of [`output_names`](Self::output_names); a nonlinear
    /// plant's `D` has [`n_residuals`](Self::n_residuals) more columns.
    pub fn output_matrices(&self) -> (&Mat<f64>, &Mat<f64>) {
        self.nonlinear.as_ref().map_or((&self.sys.c, &self.sys.d), |n| (&n.c, &n.d))
    }

    /// The nonlinear force residuals that follow the inputs (0 for the linear plant).
    pub fn n_residuals(&self) -> usize {
        self.nonlinear.as_ref().map_or(0, |n| n.model.n_residuals())
    }

    /// Number of actuator commands.
    pub fn n_commands(&self) -> usize {
        self.command_inputs.len()
    }

    /// Names of the actuator commands.
    pub fn command_names(&self) -> Vec<String> {
        self.command_inputs.iter().map(|&i| self.sys.input_names[i].clone()).collect()
    }

    /// Fills the full input vector from commands, road heights and rates.
    #[inline]
    pub(crate) fn assemble_input(&self, u: &[f64], heights: &[f64; 4], rates: &[f64; 4], out: &mut [f64]) {
        for (k, &i) in self.command_inputs.iter().enumerate() {
            out[i] = u[k];
        }
        for &(i, c) in &self.road_inputs {
            out[i] = heights[c];
        }
        for &(i, c) in &self.road_rate_inputs {
            out[i] = rates[c];
        }
    }

    /// Whether the inputs are laid out as `build_model` lays out a full
    /// car: the commands first, then the four road heights in corner order,
    /// then the rates (if any) in corner order. [`assemble_input`](Self::assemble_input)
    /// is then three copies ([`assemble_canonical`](Self::assemble_canonical)).
    pub(crate) fn is_canonical(&self) -> bool {
        let nc = self.n_commands();
        let corner_order = |inputs: &[(usize, usize)], first: usize| inputs.iter().enumerate().all(|(k, &(i, c))| i == first + k && c == k);
        self.command_inputs.iter().enumerate().all(|(k, &i)| i == k)
            && self.road_inputs.len() == 4
            && corner_order(&self.road_inputs, nc)
            && (self.road_rate_inputs.is_empty() || (self.road_rate_inputs.len() == 4 && corner_order(&self.road_rate_inputs, nc + 4)))
            && self.sys.nu() == nc + 4 + self.road_rate_inputs.len()
    }

    /// [`assemble_input`](Self::assemble_input) by copies when `canonical`
    /// (the caller's cached [`is_canonical`](Self::is_canonical)).
    #[inline(always)]
    pub(crate) fn assemble(&self, canonical: bool, u: &[f64], heights: &[f64; 4], rates: &[f64; 4], out: &mut [f64]) {
        if canonical {
            self.assemble_canonical(u, heights, rates, out);
        } else {
            self.assemble_input(u, heights, rates, out);
        }
    }

    /// [`assemble_input`](Self::assemble_input) for a plant that
    /// [`is_canonical`](Self::is_canonical).
    #[inline]
    pub(crate) fn assemble_canonical(&self, u: &[f64], heights: &[f64; 4], rates: &[f64; 4], out: &mut [f64]) {
        let nc = u.len();
        copy_short(&mut out[..nc], u);
        out[nc..nc + 4].copy_from_slice(heights);
        if out.len() == nc + 8 {
            out[nc + 4..].copy_from_slice(rates);
        }
    }

    /// The road inputs' values in the order [`road_columns`](Self::road_columns)
    /// gives: heights, then rates, each in the plant's input order.
    #[inline]
    pub(crate) fn road_values(&self, heights: &[f64; 4], rates: &[f64; 4], out: &mut [f64]) {
        let (h, r) = out.split_at_mut(self.road_inputs.len());
        for (o, &(_, c)) in h.iter_mut().zip(&self.road_inputs) {
            *o = heights[c];
        }
        for (o, &(_, c)) in r.iter_mut().zip(&self.road_rate_inputs) {
            *o = rates[c];
        }
    }

    /// The input indices of the road heights, then of the road rates (the
    /// columns of `B` that [`road_values`](Self::road_values) multiplies).
    pub(crate) fn road_columns(&self) -> Vec<usize> {
        self.road_inputs.iter().chain(&self.road_rate_inputs).map(|&(i, _)| i).collect()
    }

    /// `B` restricted to the command inputs.
    pub fn b_commands(&self) -> Mat<f64> {
        Mat::from_fn(self.sys.nx(), self.n_commands(), |i, j| self.sys.b[(i, self.command_inputs[j])])
    }
}

/// `dst.copy_from_slice(src)` for the hot loop: a 4-entry slice (a full
/// car's commands) as one array copy instead of a call to `memcpy`.
#[inline(always)]
pub(crate) fn copy_short(dst: &mut [f64], src: &[f64]) {
    match (<&mut [f64; 4]>::try_from(&mut *dst), <&[f64; 4]>::try_from(src)) {
        (Ok(d), Ok(s)) => *d = *s,
        _ => dst.copy_from_slice(src),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{build_model, ModelKind};
    use crate::params::{Actuator, VehicleParams};

    #[test]
    fn canonical_assembly_equals_the_general_one() {
        let v = VehicleParams::thesis();
        let mut canonical = 0;
        for kind in [ModelKind::Quarter, ModelKind::Half, ModelKind::Full] {
            for act in [Actuator::Ideal, Actuator::FirstOrder { bandwidth_hz: 20.0 }, Actuator::ElectroHydraulic(Default::default())] {
                let p = Plant::new(build_model(&v, kind, &act).expect("model")).expect("plant");
                let u: Vec<f64> = (0..p.n_commands()).map(|k| 100.0 + k as f64).collect();
                let (h, r) = ([0.1, 0.2, 0.3, 0.4], [-1.0, -2.0, -3.0, -4.0]);
                let mut general = vec![f64::NAN; p.sys.nu()];
                p.assemble_input(&u, &h, &r, &mut general);
                if p.is_canonical() {
                    canonical += 1;
                    let mut fast = vec![f64::NAN; p.sys.nu()];
                    p.assemble_canonical(&u, &h, &r, &mut fast);
                    assert_eq!(fast, general, "{kind:?} {act:?}");
                }
            }
        }
        assert!(canonical >= 3, "the full car (every actuator) takes the copies: {canonical}");
        let mut p = Plant::new(build_model(&v, ModelKind::Full, &Actuator::Ideal).expect("model")).expect("plant");
        p.road_inputs.swap(0, 1);
        assert!(!p.is_canonical(), "another corner order is not canonical");
    }

    #[test]
    fn copy_short_copies_any_length() {
        for n in [0, 1, 3, 4, 5, 9] {
            let src: Vec<f64> = (0..n).map(|i| i as f64 * 1.5).collect();
            let mut dst = vec![0.0; n];
            copy_short(&mut dst, &src);
            assert_eq!(dst, src);
        }
    }
}
