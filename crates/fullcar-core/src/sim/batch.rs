//! Many independent runs of equal structure, stepped together.
//!
//! A sweep runs the same model structure (states, inputs, outputs) many
//! times with other parameters, roads or gains. [`simulate_batch`] steps
//! several such runs at once in structure-of-arrays form: every matrix
//! entry is a vector across runs, so each multiply-add of the step is one
//! vector operation over the lanes, selected at run time for the CPU.
//!
//! - A batch in which no run has active limits and every plant has the
//!   full car's input layout (every unlimited static-gain sweep of the car)
//!   takes the **lean lanes**, eight runs at a time: each lane does what the
//!   lean loop of [`simulate`](super::simulate) does (the states alone
//!   stepped by the folded matrix `Ad - Bd_u K`, the commands, road and
//!   outputs logged a block of samples at a time), the eight steps one
//!   sequence of vector multiply-adds (fused on AVX-512 or AVX2 with FMA,
//!   portable code otherwise).
//! - Otherwise the whole batch takes the **general lanes**, [`LANES`] at a time: the loop of
//!   `simulate` with the exact ZOH step, `u = -K x` (`K = 0`: the passive
//!   car), the same saturation and rate limits, road sampling (`t_k` for the
//!   law and the log, the step's midpoint for the step) and logged series.
//!
//! Either way a lane's [`SimResult`] equals the one-by-one result up to
//! the rounding of the products' order (tested to 1e-12 relative), and a
//! lane that diverges fails alone.
//!
//! **Speed.** Where the one-by-one step already fills the vector unit
//! (with AVX-512 a 14-state column is two registers), lanes across runs
//! add no width: they save only the fusing of the multiply-adds, while road
//! sampling, the log and the result memory stay per run and weigh more
//! with eight results alive at once. So the batch is not faster than one
//! run after the other on such a machine (BENCHMARKS.md); the lean lanes
//! are the faster of its two forms. Sweeps therefore use the one-by-one
//! loop ([`run_batch`](crate::scenario::run_batch)); this engine stays for
//! callers that step many equal-structure runs in lockstep.
//!
//! ```
//! use fullcar_core::control::ControllerSpec;
//! use fullcar_core::model::build_model;
//! use fullcar_core::scenario::Scenario;
//! use fullcar_core::sim::batch::{simulate_batch, BatchRun};
//! use fullcar_core::sim::{Plant, SimSettings};
//! let s = Scenario::load("single-bump-up").unwrap();
//! let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
//! let lqr = ControllerSpec::of_kind("lqr").build(&plant, &s.vehicle, s.kind, &s.actuator, 1e-3).unwrap();
//! let k = lqr.controller.static_gain(&plant).unwrap();
//! let zero = faer::Mat::zeros(4, plant.sys.nx());
//! let runs = [
//!     BatchRun { plant: &plant, gain: &zero, road: &s.road, limits: s.limits },
//!     BatchRun { plant: &plant, gain: &k, road: &s.road, limits: s.limits },
//! ];
//! let settings = SimSettings { duration_s: 1.0, ..SimSettings::default() };
//! let results = simulate_batch(&runs, &settings).unwrap();
//! assert_eq!(results.len(), 2);
//! assert!(results.iter().all(|r| r.is_ok()));
//! ```

use super::batch_lean::{lean_lanes, LEAN_LANES};
use super::limits::ActuatorLimits;
use super::plant::Plant;
use super::record::Recorder;
use super::result::SimResult;
use super::run::RoadSource;
use super::settings::{Integrator, SimSettings};
use crate::error::{Error, Result};
use super::closed_loop::{beyond_limit, diverged, DIVERGENCE_LIMIT};
use crate::lti::c2d_state;
use crate::lti::check::slice_all_within;
use faer::Mat;

/// Runs stepped together by the general lanes (the lean lanes take eight).
pub const LANES: usize = 4;

type Lanes = [f64; LANES];

/// One run of a batch.
pub struct BatchRun<'a> {
    /// The plant (all runs of a batch must have the structure of the first).
    pub plant: &'a Plant,
    /// Static state feedback `u = -K x`, commands x states (zeros: passive).
    pub gain: &'a Mat<f64>,
    /// The road.
    pub road: &'a (dyn RoadSource + Sync),
    /// Saturation and rate limits on the commands.
    pub limits: ActuatorLimits,
}

fn same_structure(a: &Plant, b: &Plant) -> bool {
    a.sys.state_names == b.sys.state_names
        && a.sys.input_names == b.sys.input_names
        && a.sys.output_names == b.sys.output_names
}

/// Simulates `runs` (all of the same structure) with the exact ZOH step,
/// several at a time (the lean lanes when no run has active limits and the
/// plant has the full car's input layout, else the general ones; see the
/// module docs). The outer error is for the batch as a whole
/// (settings, structure, gain shapes); each run's own failure (divergence,
/// a singular discretisation) is its entry. Every run starts at rest
/// (settings with an `initial_state` are refused).
pub fn simulate_batch(runs: &[BatchRun<'_>], settings: &SimSettings) -> Result<Vec<Result<SimResult>>> {
    settings.validate()?;
    if settings.integrator != Integrator::Zoh {
        return Err(Error::invalid("sim.integrator", "must be zoh for a batched run (rk4 runs one by one)", f64::NAN));
    }
    if !settings.initial_state.is_empty() {
        // The lanes start every run at rest; refuse rather than ignore it.
        return Err(Error::InapplicableParameter {
            field: "sim.initial_state".into(),
            reason: "is not taken by a batched run (every run starts at rest); run one by one with simulate".into(),
        });
    }
    let Some(first) = runs.first() else { return Ok(Vec::new()) };
    let (nx, nc) = (first.plant.sys.nx(), first.plant.n_commands());
    let rows = settings.output_rows(&first.plant.sys.output_names)?;
    super::RunEstimate::for_outputs(settings, &first.plant.sys.output_names, &rows, nc).check()?;
    for (i, r) in runs.iter().enumerate() {
        r.limits.validate()?;
        if r.plant.nonlinear.is_some() {
            return Err(Error::InapplicableParameter {
                field: format!("batch run {i}: plant"),
                reason: "is nonlinear: the batch steps linear plants only (run it with `simulate`)".into(),
            });
        }
        if !same_structure(first.plant, r.plant) {
            return Err(Error::Dimension(format!("batch run {i}: its model's states, inputs or outputs differ from run 0's")));
        }
        if (r.gain.nrows(), r.gain.ncols()) != (nc, nx) {
            return Err(Error::Dimension(format!(
                "batch run {i}: gain is {}x{}, expected {nc}x{nx} (commands x states)",
                r.gain.nrows(),
                r.gain.ncols()
            )));
        }
    }
    let mut out = Vec::with_capacity(runs.len());
    if takes_lean_lanes(runs) {
        for chunk in runs.chunks(LEAN_LANES) {
            out.extend(lean_lanes(chunk, settings, &rows));
        }
        return Ok(out);
    }
    for chunk in runs.chunks(LANES) {
        out.extend(simulate_lanes(chunk, settings, &rows));
    }
    Ok(out)
}

/// Whether a batch takes the lean lanes: no run has active limits, and
/// every plant has the full car's input layout with run 0's numbers of
/// commands and road inputs (`Plant`'s fields are public: the names alone
/// do not settle the layout).
fn takes_lean_lanes(runs: &[BatchRun<'_>]) -> bool {
    let Some(first) = runs.first() else { return false };
    let shape = |p: &Plant| (p.command_inputs.len(), p.road_inputs.len(), p.road_rate_inputs.len());
    runs.iter().all(|r| !r.limits.is_active() && r.plant.is_canonical() && shape(r.plant) == shape(first.plant))
}

/// Matrices of up to `L` runs, entry-major (`m[j * stride + i][lane]`),
/// each column padded with zero rows to a multiple of [`ROW_BLOCK`] (the
/// general lanes take [`LANES`], the lean ones eight).
pub(super) struct SoaMat<const L: usize> {
    pub rows: usize,
    pub cols: usize,
    pub stride: usize,
    pub data: Vec<[f64; L]>,
}

/// Rows per register block of the kernels (8 accumulators).
pub(super) const ROW_BLOCK: usize = 8;

impl<const L: usize> SoaMat<L> {
    /// `scale` times `mats[l]` in lane `l` (lanes past `mats` zero).
    pub fn new(mats: &[Mat<f64>], scale: f64) -> Self {
        let (rows, cols) = (mats[0].nrows(), mats[0].ncols());
        let stride = rows.div_ceil(ROW_BLOCK) * ROW_BLOCK;
        let mut data = vec![[0.0; L]; stride * cols];
        for (l, m) in mats.iter().enumerate() {
            for j in 0..cols {
                for i in 0..rows {
                    data[j * stride + i][l] = scale * m[(i, j)];
                }
            }
        }
        Self { rows, cols, stride, data }
    }
}

/// `y += M x` over the lanes, a block of [`ROW_BLOCK`] rows at a time with
/// the block's sums in registers; `FMA` fuses each multiply-add.
#[inline(always)]
fn soa_mul_add<const FMA: bool>(m: &SoaMat<LANES>, x: &[Lanes], y: &mut [Lanes]) {
    for r0 in (0..m.rows).step_by(ROW_BLOCK) {
        let mut acc = [[0.0; LANES]; ROW_BLOCK];
        for (j, xj) in x[..m.cols].iter().enumerate() {
            let col = &m.data[j * m.stride + r0..j * m.stride + r0 + ROW_BLOCK];
            for r in 0..ROW_BLOCK {
                for l in 0..LANES {
                    acc[r][l] = if FMA { col[r][l].mul_add(xj[l], acc[r][l]) } else { acc[r][l] + col[r][l] * xj[l] };
                }
            }
        }
        for (yi, a) in y[r0..m.rows.min(r0 + ROW_BLOCK)].iter_mut().zip(&acc) {
            for l in 0..LANES {
                yi[l] += a[l];
            }
        }
    }
}

fn soa_mul_add_portable(m: &SoaMat<LANES>, x: &[Lanes], y: &mut [Lanes]) {
    soa_mul_add::<false>(m, x, y);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn soa_mul_add_avx2(m: &SoaMat<LANES>, x: &[Lanes], y: &mut [Lanes]) {
    // The same loop, compiled with AVX2/FMA: one 4-wide FMA per entry.
    soa_mul_add::<true>(m, x, y);
}

#[derive(Clone, Copy)]
enum Kernel {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl Kernel {
    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Kernel::Avx2;
        }
        Kernel::Portable
    }

    #[inline(always)]
    fn mul_add(self, m: &SoaMat<LANES>, x: &[Lanes], y: &mut [Lanes]) {
        match self {
            Kernel::Portable => soa_mul_add_portable(m, x, y),
            // SAFETY: selected only when the CPU reports AVX2 and FMA.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { soa_mul_add_avx2(m, x, y) },
        }
    }
}

fn simulate_lanes(runs: &[BatchRun<'_>], settings: &SimSettings, rows: &[usize]) -> Vec<Result<SimResult>> {
    let n_runs = runs.len();
    let plant0 = runs[0].plant;
    let sys0 = &plant0.sys;
    let (nx, nu_all, nc) = (sys0.nx(), sys0.nu(), plant0.n_commands());
    let dt = settings.dt_s;
    let steps = settings.steps();
    let n = steps + 1;
    let mut failed: Vec<Option<Error>> = (0..n_runs).map(|_| None).collect();
    // Discretise each lane; padding lanes repeat lane 0 and are dropped.
    let mut ads = Vec::with_capacity(LANES);
    let mut bds = Vec::with_capacity(LANES);
    let mut ks = Vec::with_capacity(LANES);
    for l in 0..LANES {
        let r = &runs[l.min(n_runs - 1)];
        match c2d_state(&r.plant.sys, dt) {
            Ok((ad, bd)) => {
                ads.push(ad);
                bds.push(bd);
            }
            Err(e) => {
                if l < n_runs {
                    failed[l] = Some(e);
                }
                ads.push(Mat::zeros(nx, nx));
                bds.push(Mat::zeros(nx, nu_all));
            }
        }
        ks.push(r.gain.to_owned());
    }
    let (ad, bd, k) = (SoaMat::new(&ads, 1.0), SoaMat::new(&bds, 1.0), SoaMat::new(&ks, -1.0));
    let kernel = Kernel::detect();

    let mut recorders: Vec<Recorder> = runs.iter().map(|r| Recorder::new(&r.plant.sys, rows, nc, n)).collect();
    let mut clipped = vec![0usize; n_runs];

    let mut x = vec![[0.0; LANES]; nx];
    let mut xt = vec![[0.0; LANES]; nx];
    let mut u = vec![[0.0; LANES]; nc];
    let mut w = vec![[0.0; LANES]; nu_all];
    let mut u_prev = vec![vec![0.0; nc]; n_runs];
    let mut ul = vec![0.0; nc];
    let mut wl = vec![0.0; nu_all];
    let (mut h, mut r) = ([0.0; 4], [0.0; 4]);

    for step in 0..n {
        let t = step as f64 * dt;
        for c in u.iter_mut() {
            *c = [0.0; LANES];
        }
        kernel.mul_add(&k, &x, &mut u);
        for (l, run) in runs.iter().enumerate() {
            for (c, v) in ul.iter_mut().enumerate() {
                *v = u[c][l];
            }
            clipped[l] += run.limits.apply(&mut ul, &u_prev[l], dt);
            run.road.sample(t, &mut h, &mut r);
            run.plant.assemble_input(&ul, &h, &r, &mut wl);
            recorders[l].record_lane(t, &x, l, &wl, &ul, &h);
            if step < steps {
                run.road.sample(t + 0.5 * dt, &mut h, &mut r);
                run.plant.assemble_input(&ul, &h, &r, &mut wl);
                for (j, v) in wl.iter().enumerate() {
                    w[j][l] = *v;
                }
            }
            u_prev[l].copy_from_slice(&ul);
        }
        if step == steps {
            break;
        }
        for v in xt.iter_mut() {
            *v = [0.0; LANES];
        }
        kernel.mul_add(&ad, &x, &mut xt);
        kernel.mul_add(&bd, &w, &mut xt);
        std::mem::swap(&mut x, &mut xt);
        // (The common case, every lane within the divergence limit, checked in one pass.)
        let all_within = x.iter().all(|v| slice_all_within(v, DIVERGENCE_LIMIT));
        for l in 0..n_runs {
            if all_within && failed[l].is_none() {
                continue;
            }
            if failed[l].is_none() && (0..nx).any(|i| beyond_limit(x[i][l])) {
                let lane: Vec<f64> = (0..nx).map(|i| x[i][l]).collect();
                failed[l] = Some(diverged(t + dt, &sys0.state_names, &lane));
            }
            if failed[l].is_some() {
                for xi in x.iter_mut() {
                    xi[l] = 0.0;
                }
            }
        }
    }

    let mut results = Vec::with_capacity(n_runs);
    for (l, rec) in recorders.into_iter().enumerate() {
        results.push(match failed[l].take() {
            Some(e) => Err(e),
            None => Ok(rec.finish(runs[l].plant.command_names(), dt, clipped[l])),
        });
    }
    results
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{build_model, ModelKind};
    use crate::params::{Actuator, VehicleParams};

    /// The lean lanes are taken exactly when every run is unlimited on the
    /// full car's layout with run 0's input counts.
    #[test]
    fn the_lean_lanes_are_taken_exactly_where_they_hold() {
        let v = VehicleParams::thesis();
        let car = Plant::new(build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap()).unwrap();
        let quarter = Plant::new(build_model(&v, ModelKind::Quarter, &Actuator::Ideal).unwrap()).unwrap();
        let mut odd = car.clone();
        odd.command_inputs.pop();
        let (k, kq) = (Mat::zeros(4, car.sys.nx()), Mat::zeros(1, quarter.sys.nx()));
        let road = super::super::FlatRoad;
        let run = |plant, gain, limits| BatchRun { plant, gain, road: &road, limits };
        let limited = ActuatorLimits { force_limit_n: Some(1e3), rate_limit_n_per_s: None };
        assert!(!takes_lean_lanes(&[]));
        assert!(takes_lean_lanes(&[run(&car, &k, ActuatorLimits::default()), run(&car, &k, ActuatorLimits::default())]));
        assert!(!takes_lean_lanes(&[run(&car, &k, ActuatorLimits::default()), run(&car, &k, limited)]));
        assert!(!takes_lean_lanes(&[run(&quarter, &kq, ActuatorLimits::default())]));
        assert!(!takes_lean_lanes(&[run(&car, &k, ActuatorLimits::default()), run(&odd, &k, ActuatorLimits::default())]));
    }
}
