//! The simulated plant: a model split into command and road inputs.

use crate::error::{Error, Result};
use crate::lti::StateSpace;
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
        Ok(Self { sys, command_inputs, road_inputs, road_rate_inputs })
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

    /// `B` restricted to the command inputs.
    pub fn b_commands(&self) -> Mat<f64> {
        Mat::from_fn(self.sys.nx(), self.n_commands(), |i, j| self.sys.b[(i, self.command_inputs[j])])
    }
}
