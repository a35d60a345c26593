//! Time histories of a run.

use super::nonlinear::PlantModel;
use crate::error::{Error, Result};

/// Everything a run produced, sampled at every step. The default is an
/// empty result (no samples, no series): a starting point for
/// [`simulate_into`](super::simulate_into).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimResult {
    /// Step, s.
    pub dt_s: f64,
    /// Sample times, s (`t_k = k dt`, `k = 0..=steps`).
    pub time_s: Vec<f64>,
    /// Names of the plant outputs, in `outputs` order.
    pub output_names: Vec<String>,
    /// One series per output.
    pub outputs: Vec<Vec<f64>>,
    /// Names of the actuator commands.
    pub command_names: Vec<String>,
    /// Applied (limited) commands, one series per actuator.
    pub commands: Vec<Vec<f64>>,
    /// Road heights under `[fl, fr, rl, rr]`, one series per corner.
    pub road: [Vec<f64>; 4],
    /// How many command samples the limits clipped.
    pub clipped_commands: usize,
    /// The plant that ran (linear unless the run integrated the nonlinear plant).
    pub plant: PlantModel,
}

impl SimResult {
    /// The series of output `name`.
    pub fn output(&self, name: &str) -> Result<&[f64]> {
        self.output_names
            .iter()
            .position(|n| n == name)
            .map(|i| self.outputs[i].as_slice())
            .ok_or_else(|| Error::UnknownName {
                what: "output".into(),
                name: name.into(),
                expected: self.output_names.join(", "),
            })
    }

    /// Sampling rate, Hz.
    pub fn fs_hz(&self) -> f64 {
        1.0 / self.dt_s
    }
}
