//! The fixed-step simulation loop.

use super::closed_loop::ClosedLoop;
use super::limits::ActuatorLimits;
use super::plant::Plant;
use super::record::Recorder;
use super::result::SimResult;
use super::settings::SimSettings;
use crate::control::Controller;
use crate::error::Result;
use crate::road::Road;

/// Road heights and rates under the four wheels `[fl, fr, rl, rr]`.
pub trait RoadSource {
    /// Heights (m) and rates (m/s) at `t_s`. Must not allocate.
    fn sample(&self, t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]);
}

/// A flat road (everything zero), for free responses.
#[derive(Debug, Clone, Copy, Default)]
pub struct FlatRoad;

impl RoadSource for FlatRoad {
    fn sample(&self, _t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]) {
        heights.fill(0.0);
        rates.fill(0.0);
    }
}

impl RoadSource for Road {
    fn sample(&self, t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]) {
        self.heights_and_rates(t_s, heights, rates);
    }
}

/// Simulates `plant` under `controller` over `road` from `x0` (zero if `None`).
///
/// Before an RK4 run the step is checked against the closed loop's
/// eigenvalues (the controller's linear closed loop if it has one, else the
/// plant's); an unstable step is refused with the largest stable `dt_s`.
/// A state that becomes non-finite stops the run with the time and the
/// state's name. The loop is [`ClosedLoop`] stepped `steps` times, logged
/// by the recorder (outputs formed in blocks of samples; only those
/// `settings.outputs` selects, every output by default).
pub fn simulate(
    plant: &Plant,
    controller: &mut dyn Controller,
    road: &dyn RoadSource,
    limits: &ActuatorLimits,
    settings: &SimSettings,
    x0: Option<&[f64]>,
) -> Result<SimResult> {
    settings.validate()?;
    let dt = settings.dt_s;
    let steps = settings.steps();
    let rows = settings.output_rows(&plant.sys.output_names)?;
    let mut cl = ClosedLoop::new(plant, controller, *limits, settings.integrator, dt, x0)?;
    let mut rec = Recorder::new(&plant.sys, &rows, plant.n_commands(), steps + 1);
    let (mut h, mut r) = ([0.0; 4], [0.0; 4]);
    for k in 0..=steps {
        let t = k as f64 * dt;
        road.sample(t, &mut h, &mut r);
        cl.control(t, &h, &r);
        rec.record(t, cl.state(), cl.inputs(), cl.command(), &h);
        if k < steps {
            cl.advance(t, road)?;
        }
    }
    let clipped = cl.clipped_commands();
    Ok(rec.finish(plant.command_names(), dt, clipped))
}
