//! The passive suspension: no actuator command.

use super::Controller;
use crate::sim::Plant;
use faer::Mat;

/// Commands zero force: the suspension is its springs and dampers only.
#[derive(Debug, Clone, Default)]
pub struct Passive;

impl Controller for Passive {
    fn name(&self) -> &str {
        "passive"
    }
    fn reset(&mut self) {}
    fn update(&mut self, _t_s: f64, _x: &[f64], _y: &[f64], u: &mut [f64]) {
        u.fill(0.0);
    }
    fn reads_outputs(&self) -> bool {
        false
    }
    fn static_gain(&self, plant: &Plant) -> Option<Mat<f64>> {
        Some(Mat::zeros(plant.n_commands(), plant.sys.nx()))
    }
}
