//! The fixed-step simulation loop.

use super::closed_loop::ClosedLoop;
use super::limits::ActuatorLimits;
use super::plant::Plant;
use super::record::{Recorder, CHUNK};
use super::result::SimResult;
use super::settings::{Integrator, SimSettings};
use crate::control::Controller;
use crate::error::Result;
use crate::road::Road;

/// Road heights and rates under the four wheels `[fl, fr, rl, rr]`.
pub trait RoadSource {
    /// Heights (m) and rates (m/s) at `t_s`. Must not allocate.
    fn sample(&self, t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]);

    /// [`sample`](Self::sample) at each of `times_s` (ascending), sample
    /// `i` into `heights[i]` and `rates[i]`; the simulation loop samples a
    /// block of times at once. The default samples one by one; a source
    /// with a faster block evaluation overrides it (it must give the same
    /// values as `sample`). Must not allocate.
    fn sample_many(&self, times_s: &[f64], heights: &mut [[f64; 4]], rates: &mut [[f64; 4]]) {
        for ((&t, h), r) in times_s.iter().zip(heights.iter_mut()).zip(rates.iter_mut()) {
            self.sample(t, h, r);
        }
    }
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

    fn sample_many(&self, times_s: &[f64], heights: &mut [[f64; 4]], rates: &mut [[f64; 4]]) {
        self.heights_and_rates_many(times_s, heights, rates);
    }
}

/// Steps per block of road samples in the loop (two samples a step under
/// ZOH); also the chunk of states the lean loop logs at once.
const ROAD_BLOCK: usize = CHUNK;

/// Simulates `plant` under `controller` over `road` from `x0` (zero if `None`).
///
/// Before an RK4 run the step is checked against the closed loop's
/// eigenvalues (the controller's linear closed loop if it has one, else the
/// plant's); an unstable step is refused with the largest stable `dt_s`.
/// A state beyond [`DIVERGENCE_LIMIT`](super::DIVERGENCE_LIMIT) (1e9) in
/// magnitude or not finite stops the run with the time and the state's
/// name (a plant in small units, such as micrometres or pascals, could
/// reach it in a normal run: the limit is meant for SI units). The loop is [`ClosedLoop`] stepped `steps` times, logged
/// by the recorder (outputs formed in blocks of samples; only those
/// `settings.outputs` selects, every output by default). The road is
/// sampled ahead of the loop, up to 64 steps at a time
/// ([`RoadSource::sample_many`] at `t_k`, and `t_k + dt/2` under ZOH,
/// ascending); a source must therefore not depend on the order of its
/// calls.
///
/// Under ZOH, a static-gain law (`Controller::static_gain`: LQR and other
/// state feedback, passive) without actuator limits on the full car's
/// input layout runs lean: the loop steps the states alone (`x+ = Bd_w
/// w_road + (Ad - Bd_u K) x`) and forms the commands `-K x`, the inputs
/// and the outputs a block of samples at a time when it logs them; the
/// law's `update` is not called. The results are the same bits as
/// stepping [`ClosedLoop`] (tested).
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
    // The road at t_k (and, under ZOH, at the step's midpoint t_k + dt/2),
    // a block of steps at a time: the same times and values as sampling
    // step by step. RK4 samples its stages' road itself in `advance`.
    let zoh = settings.integrator == Integrator::Zoh;
    let per_step = if zoh { 2 } else { 1 };
    let (mut times, mut h, mut r) = ([0.0; 2 * ROAD_BLOCK], [[0.0; 4]; 2 * ROAD_BLOCK], [[0.0; 4]; 2 * ROAD_BLOCK]);
    // The lean loop (see `ClosedLoop::lean_gain`): the block's states and times.
    let lean = if zoh { cl.lean_gain().cloned() } else { None };
    let nx = plant.sys.nx();
    let (mut xs, mut times_k) = (vec![0.0; if lean.is_some() { ROAD_BLOCK * nx } else { 0 }], [0.0; ROAD_BLOCK]);
    for k0 in (0..=steps).step_by(ROAD_BLOCK) {
        let n = ROAD_BLOCK.min(steps + 1 - k0);
        for (i, slot) in times[..per_step * n].chunks_exact_mut(per_step).enumerate() {
            let t = (k0 + i) as f64 * dt;
            slot[0] = t;
            if zoh {
                slot[1] = t + 0.5 * dt;
            }
        }
        // The last step has no midpoint to sample.
        let m = if zoh && k0 + n > steps { 2 * n - 1 } else { per_step * n };
        road.sample_many(&times[..m], &mut h[..m], &mut r[..m]);
        if let Some(minus_k) = &lean {
            // The states alone; the commands (`-K x`), inputs and outputs
            // are formed for the block when it is logged.
            for i in 0..n {
                let (k, at) = (k0 + i, 2 * i);
                for (d, v) in xs[i * nx..(i + 1) * nx].iter_mut().zip(cl.state()) {
                    *d = *v;
                }
                if k < steps {
                    cl.advance_folded(times[at], &h[at + 1], &r[at + 1])?;
                }
            }
            for (i, t) in times_k[..n].iter_mut().enumerate() {
                *t = times[2 * i];
            }
            rec.record_states(&times_k[..n], &xs, &h, &r, 2, minus_k);
            continue;
        }
        for i in 0..n {
            let (k, at) = (k0 + i, per_step * i);
            let t = times[at];
            cl.control(t, &h[at], &r[at]);
            rec.record(t, cl.state(), cl.inputs(), cl.command(), &h[at]);
            if k < steps {
                if zoh {
                    cl.advance_zoh(t, &h[at + 1], &r[at + 1])?;
                } else {
                    cl.advance(t, road)?;
                }
            }
        }
    }
    let clipped = cl.clipped_commands();
    Ok(rec.finish(plant.command_names(), dt, clipped))
}
