//! Running many scenarios as a batch: shared designs, batched stepping.
//!
//! [`run_batch`] gives the same [`RunOutput`]s as [`run_scenario`] on each
//! scenario (in order, each run failing alone), faster for sweeps:
//!
//! 1. **Shared designs.** Runs with the same vehicle, model kind, actuator,
//!    controller spec, limits and step build their model and controller
//!    once (a sweep over roads or speeds designs one LQR, not hundreds).
//! 2. **Batched stepping.** Runs whose law is a static state feedback
//!    (passive, LQR) with the exact ZOH step are grouped by model structure,
//!    step and duration and stepped [`LANES`](crate::sim::batch::LANES) at
//!    a time ([`simulate_batch`]); the others run one by one.
//! 3. Designs, batches and metric summaries run on rayon's pool (all
//!    cores, or the pool the caller installs).
//!
//! ```
//! use fullcar_core::scenario::{run_batch, run_scenario, Scenario};
//! let mut runs = Vec::new();
//! for (mass_kg, kind) in [(1000.0, "passive"), (1000.0, "lqr"), (1200.0, "lqr")] {
//!     let mut s = Scenario::load("double-bump-up").unwrap();
//!     s.vehicle.sprung_mass_kg = mass_kg;
//!     s.controller = fullcar_core::control::ControllerSpec::of_kind(kind);
//!     runs.push(s);
//! }
//! let batch = run_batch(&runs);
//! let one = run_scenario(&runs[2], None).unwrap();
//! let b = batch[2].as_ref().unwrap();
//! let rel = (b.summary.get("heave_accel", "rms").unwrap() - one.summary.get("heave_accel", "rms").unwrap()).abs()
//!     / one.summary.get("heave_accel", "rms").unwrap();
//! assert!(rel < 1e-9);
//! ```

use super::run::RunOutput;
use super::spec::Scenario;
use crate::control::BuildContext;
use crate::error::{catch_panic, Error, Result};
use crate::metrics::summarize;
use crate::model::build_model;
use crate::sim::batch::{simulate_batch, BatchRun, LANES};
use crate::sim::{Integrator, Plant};
use faer::Mat;
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};

/// A built model and law, shared by the runs with the same design key.
struct Design {
    plant: Plant,
    /// The law's name.
    name: String,
    /// The LQR design behind it, if any.
    lqr: Option<crate::control::LqrDesign>,
    /// `Some(K)` for a static state feedback `u = -K x`.
    gain: Option<Mat<f64>>,
}

/// Everything a model and controller build depends on (laws with a static
/// gain do not read the road when they are built).
fn design_key(s: &Scenario) -> String {
    format!("{:?}|{:?}|{:?}|{:?}|{:?}|{:e}", s.vehicle, s.kind, s.actuator, s.controller, s.limits, s.sim.dt_s)
}

fn build(s: &Scenario) -> Result<Design> {
    let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator)?)?;
    let ctx = BuildContext { limits: s.limits, road: Some(&s.road) };
    let built = s.controller.build_in(&plant, &s.vehicle, s.kind, &s.actuator, s.sim.dt_s, &ctx)?;
    let gain = built.controller.static_gain(&plant);
    Ok(Design { name: built.controller.name().to_string(), lqr: built.design, plant, gain })
}

fn output_of(s: &Scenario, d: &Design, result: crate::sim::SimResult) -> Result<RunOutput> {
    let summary = summarize(&result, &s.vehicle)?;
    Ok(RunOutput {
        controller: d.name.clone(),
        result,
        summary,
        design: d.lqr.clone(),
        controller_stats: None,
        extra_series: BTreeMap::new(),
    })
}

/// Runs every scenario (see the [module docs](self)); entry `i` is the
/// result of `scenarios[i]`.
pub fn run_batch(scenarios: &[Scenario]) -> Vec<Result<RunOutput>> {
    // 1. One design per distinct key, built in parallel.
    let keys: Vec<String> = scenarios.iter().map(design_key).collect();
    let mut first_of: HashMap<&str, usize> = HashMap::new();
    for (i, k) in keys.iter().enumerate() {
        first_of.entry(k.as_str()).or_insert(i);
    }
    let mut unique: Vec<usize> = first_of.values().copied().collect();
    unique.sort_unstable();
    let designs: Vec<Result<Design>> = unique.par_iter().map(|&i| catch_panic(|| build(&scenarios[i]))).collect();
    let design_of: HashMap<&str, &Result<Design>> = unique.iter().map(|&i| keys[i].as_str()).zip(&designs).collect();

    // 2. Batchable runs grouped by structure, step and duration.
    let mut out: Vec<Option<Result<RunOutput>>> = (0..scenarios.len()).map(|_| None).collect();
    let mut groups: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut single = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        match design_of[keys[i].as_str()] {
            Err(e) => out[i] = Some(Err(e.clone())),
            Ok(d) if d.gain.is_some() && s.sim.integrator == Integrator::Zoh && s.sim.validate().is_ok() => {
                let sys = &d.plant.sys;
                let g = format!("{:?}|{:?}|{:?}|{:e}|{}", sys.state_names, sys.input_names, sys.output_names, s.sim.dt_s, s.sim.steps());
                groups.entry(g).or_default().push(i);
            }
            Ok(_) => single.push(i),
        }
    }

    // 3. Batches and single runs in parallel.
    let chunks: Vec<&[usize]> = groups.values().flat_map(|v| v.chunks(LANES)).collect();
    let batched: Vec<Vec<(usize, Result<RunOutput>)>> = chunks
        .par_iter()
        .map(|idx| {
            let ds: Vec<&Design> = idx.iter().filter_map(|&i| design_of[keys[i].as_str()].as_ref().ok()).collect();
            let runs: Vec<BatchRun<'_>> = idx
                .iter()
                .zip(&ds)
                .filter_map(|(&i, d)| {
                    let s = &scenarios[i];
                    d.gain.as_ref().map(|gain| BatchRun { plant: &d.plant, gain, road: &s.road, limits: s.limits })
                })
                .collect();
            match catch_panic(|| simulate_batch(&runs, &scenarios[idx[0]].sim)) {
                Ok(results) => idx
                    .iter()
                    .zip(ds)
                    .zip(results)
                    .map(|((&i, d), r)| (i, r.and_then(|r| output_of(&scenarios[i], d, r))))
                    .collect(),
                Err(e) => idx.iter().map(|&i| (i, Err(e.clone()))).collect(),
            }
        })
        .collect();
    let singles: Vec<(usize, Result<RunOutput>)> =
        single.par_iter().map(|&i| (i, catch_panic(|| super::run::run_scenario(&scenarios[i], None)))).collect();
    for (i, r) in batched.into_iter().flatten().chain(singles) {
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|r| r.unwrap_or_else(|| Err(Error::Numerical("internal error: a batch run produced no result".into()))))
        .collect()
}
