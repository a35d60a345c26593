//! Running many scenarios: shared designs, runs one by one in parallel.
//!
//! [`run_batch`] gives the same [`RunOutput`]s as [`run_scenario`] on each
//! scenario (in order, each run failing alone), faster for sweeps:
//!
//! 1. **Shared designs.** Runs of a static gain ([`Law::StaticGain`]:
//!    passive, LQR) with the same vehicle, model kind, actuator, controller
//!    spec, limits and step build their model and gain once (a sweep over
//!    roads or speeds designs one LQR, not hundreds) and are simulated with
//!    the shared plant and gain (a static gain holds no state: the runs
//!    borrow it).
//! 2. Other laws (LQG, PID, fuzzy, skyhook, MPC: they hold state, and some
//!    read the road when built) run as [`run_scenario`], built per run.
//! 3. Designs and runs (simulation and metric summary) run one by one on
//!    rayon's pool (all cores, or the pool the caller installs), each with
//!    [`simulate`](crate::sim::simulate)'s one path.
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
use crate::control::{BuildContext, ControllerSpec, Law, StateFeedback};
use crate::error::{catch_panic, Result};
use crate::metrics::summarize;
use crate::sim::{simulate_into, Plant, SimResult};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};

/// A built model and law, shared by the runs with the same design key.
struct Design {
    plant: Plant,
    /// The LQR design behind it, if any.
    lqr: Option<crate::control::LqrDesign>,
    /// `Some` for a static gain `u = -K x` (the runs borrow it).
    gain: Option<StateFeedback>,
}

/// Everything a model and controller build depends on (laws with a static
/// gain do not read the road when they are built).
fn design_key(s: &Scenario) -> String {
    format!("{:?}|{:?}|{:?}|{:?}|{:?}|{:e}|{:?}", s.vehicle, s.kind, s.actuator, s.controller, s.limits, s.sim.dt_s, s.plant)
}

fn build(s: &Scenario) -> Result<Design> {
    let plant = s.build_plant()?;
    let ctx = BuildContext { limits: s.limits, road: Some(&s.road) };
    let built = s.controller.build_in(&plant, &s.vehicle, s.kind, &s.actuator, s.sim.dt_s, &ctx)?;
    let gain = match built.controller {
        Law::StaticGain(k) => Some(k),
        Law::Dynamic(_) => None,
    };
    Ok(Design { lqr: built.design, plant, gain })
}

/// What a batch keeps of each run's time series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// Every run's full [`SimResult`], as [`run_scenario`](super::run_scenario) returns it.
    Keep,
    /// Only the summaries (and the rest of [`RunOutput`], including
    /// `extra_series`): each run's `result` is an empty [`SimResult`]. For
    /// sweeps that report metrics only. A static-gain run (passive, LQR on
    /// a shared design) writes its series into the memory of the last run
    /// of the same pool job ([`simulate_into`]) instead of allocating them;
    /// runs of other laws go through `run_scenario` and allocate their own,
    /// whose memory the next static-gain run then reuses.
    Drop,
}

/// Runs every scenario on rayon's pool (runs of a static-gain law with the
/// same vehicle, actuator, law, limits and step share one design and are
/// simulated one by one on it; other laws run as
/// [`run_scenario`](crate::scenario::run_scenario)); entry `i` is the
/// result of `scenarios[i]`, with its time series ([`Series::Keep`]).
pub fn run_batch(scenarios: &[Scenario]) -> Vec<Result<RunOutput>> {
    run_batch_with(scenarios, Series::Keep)
}

/// [`run_batch`], keeping each run's time series or only its summary.
///
/// ```
/// use fullcar_core::scenario::{run_batch, run_batch_with, Scenario, Series};
/// let runs: Vec<Scenario> = ["single-bump-up", "double-bump-up"].iter().map(|n| Scenario::load(n).unwrap()).collect();
/// let full = run_batch(&runs);
/// let lean = run_batch_with(&runs, Series::Drop);
/// for (a, b) in full.iter().zip(&lean) {
///     let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
///     assert_eq!(a.summary, b.summary);
///     assert!(b.result.time_s.is_empty() && !a.result.time_s.is_empty());
/// }
/// ```
pub fn run_batch_with(scenarios: &[Scenario], series: Series) -> Vec<Result<RunOutput>> {
    // 1. One design per distinct key of a law that can be a static gain,
    // built in parallel (a kind that builds to something else is still
    // run correctly below, by `run_scenario`).
    let shared = |s: &Scenario| matches!(s.controller, ControllerSpec::Passive | ControllerSpec::Lqr(_));
    let keys: Vec<String> = scenarios.iter().map(|s| if shared(s) { design_key(s) } else { String::new() }).collect();
    let mut first_of: HashMap<&str, usize> = HashMap::new();
    for (i, k) in keys.iter().enumerate() {
        if !k.is_empty() {
            first_of.entry(k.as_str()).or_insert(i);
        }
    }
    let mut unique: Vec<usize> = first_of.values().copied().collect();
    unique.sort_unstable();
    let designs: Vec<Result<Design>> = unique.par_iter().map(|&i| catch_panic(|| build(&scenarios[i]))).collect();
    let design_of: HashMap<&str, &Result<Design>> = unique.iter().map(|&i| keys[i].as_str()).zip(&designs).collect();

    // 2. Every run on its design, in parallel: a static gain on the shared
    // plant (no rebuild), any other law built and run one by one.
    // Under `Series::Drop` each job of the pool keeps one result whose
    // memory its runs reuse.
    scenarios
        .par_iter()
        .zip(&keys)
        .map_init(SimResult::default, |buf, (s, key)| {
            let one_by_one = |buf: &mut SimResult| {
                let mut out = catch_panic(|| super::run::run_scenario(s, None))?;
                if series == Series::Drop {
                    *buf = std::mem::take(&mut out.result);
                }
                Ok(out)
            };
            if key.is_empty() {
                return one_by_one(buf);
            }
            match design_of[key.as_str()] {
                Err(e) => Err(e.clone()),
                Ok(d) => match &d.gain {
                    Some(k) => catch_panic(|| {
                        simulate_into(&d.plant, k, &s.road, &s.limits, &s.sim, None, buf)?;
                        let summary = summarize(buf, &s.vehicle)?;
                        let result = match series {
                            Series::Keep => std::mem::take(buf),
                            Series::Drop => SimResult::default(),
                        };
                        Ok(RunOutput {
                            controller: k.name().to_string(),
                            result,
                            summary,
                            design: d.lqr.clone(),
                            controller_stats: None,
                            extra_series: BTreeMap::new(),
                        })
                    }),
                    None => one_by_one(buf),
                },
            }
        })
        .collect()
}
