//! Running scenarios and comparing controllers on one scenario.

use super::spec::Scenario;
use crate::control::{BuildContext, ControllerSpec, LqrDesign};
use crate::error::{Error, Result};
use crate::metrics::{percent_improvement, summarize, Summary};
use crate::model::{BodyDof, ModelKind};
use crate::sim::{simulate, SimResult};
use std::collections::BTreeMap;

/// The outcome of one run.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Name of the controller that ran.
    pub controller: String,
    /// Time histories.
    pub result: SimResult,
    /// Metric summary.
    pub summary: Summary,
    /// The LQR design, for LQR and LQG.
    pub design: Option<LqrDesign>,
    /// The controller's run statistics, if it keeps any (MPC: solve counts
    /// and times, see [`MpcStats::to_map`](crate::control::MpcStats::to_map)).
    pub controller_stats: Option<BTreeMap<String, f64>>,
    /// Controller-specific series at every step (same length as
    /// `result.time_s`), e.g. MPC solve times or observer estimates; logged
    /// on `/controller`. Empty for the passive, LQR and LQG controllers.
    pub extra_series: BTreeMap<String, Vec<f64>>,
}

/// Runs `scenario` with its own controller, or with `controller` instead.
pub fn run_scenario(scenario: &Scenario, controller: Option<&ControllerSpec>) -> Result<RunOutput> {
    let spec = controller.unwrap_or(&scenario.controller);
    let plant = scenario.build_plant()?;
    let ctx = BuildContext { limits: scenario.limits, road: Some(&scenario.road) };
    let mut built = spec.build_in(&plant, &scenario.vehicle, scenario.kind, &scenario.actuator, scenario.sim.dt_s, &ctx)?;
    let result = simulate(&plant, built.controller.as_mut(), &scenario.road, &scenario.limits, &scenario.sim, None)?;
    let summary = summarize(&result, &scenario.vehicle)?;
    let controller_stats = built.controller.stats();
    Ok(RunOutput {
        controller: built.controller.name().to_string(),
        result,
        summary,
        design: built.design,
        controller_stats,
        extra_series: BTreeMap::new(),
    })
}

/// The metrics a comparison shows by default for a model of `kind`: the
/// thesis's Tables 4.18/4.19 (RMS of corner displacement, suspension
/// travel and corner acceleration at the first corner, body heave, heave
/// acceleration, and pitch and roll where the model has them) plus ISO 2631
/// comfort, peak travel and peak force. Built from the kind's body DOFs and
/// corners, so every name is an output of that model (a quarter car has no
/// `pitch.rms`).
///
/// ```
/// use fullcar_core::{model::ModelKind, scenario::default_comparison_metrics};
/// let q = default_comparison_metrics(ModelKind::Quarter);
/// assert!(q.contains(&"heave_accel.wk_rms".to_string()) && !q.iter().any(|m| m.starts_with("pitch")));
/// assert!(default_comparison_metrics(ModelKind::Full).contains(&"roll.rms".to_string()));
/// ```
pub fn default_comparison_metrics(kind: ModelKind) -> Vec<String> {
    let corner = kind.corner_names()[0];
    let mut m: Vec<String> =
        ["body_z", "susp_defl", "body_accel"].iter().map(|o| format!("{o}_{corner}.rms")).collect();
    m.push("heave.rms".into());
    m.push("heave_accel.rms".into());
    m.extend(kind.body_dofs().iter().filter(|d| **d != BodyDof::Heave).map(|d| format!("{}.rms", d.name())));
    m.extend(["heave_accel.wk_rms", "overall.susp_travel_peak", "overall.actuator_force_peak"].map(String::from));
    m
}

/// One metric across controllers.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonRow {
    /// `output.metric`, e.g. `heave_accel.wk_rms`.
    pub metric: String,
    /// Value per controller, in the table's controller order.
    pub values: Vec<f64>,
    /// Percent improvement over the baseline, `100 (baseline - value) / baseline`
    /// (`None` where the baseline is zero).
    pub improvement_pct: Vec<Option<f64>>,
}

/// Several controllers on one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonTable {
    /// Scenario name.
    pub scenario: String,
    /// Controller names, in column order.
    pub controllers: Vec<String>,
    /// The baseline's name (the first controller).
    pub baseline: String,
    /// One row per metric.
    pub rows: Vec<ComparisonRow>,
}

/// Runs every controller on `scenario`; the first is the baseline. `metrics`
/// selects rows (`output.metric` names); empty means every metric of the
/// summary.
pub fn compare(scenario: &Scenario, controllers: &[ControllerSpec], metrics: &[String]) -> Result<ComparisonTable> {
    if controllers.is_empty() {
        return Err(Error::invalid("controllers", "must name at least one controller", 0.0));
    }
    let runs: Vec<RunOutput> = controllers.iter().map(|c| run_scenario(scenario, Some(c))).collect::<Result<_>>()?;
    let flat: Vec<Vec<(String, f64)>> = runs.iter().map(|r| r.summary.flatten()).collect();
    let names: Vec<String> = if metrics.is_empty() { flat[0].iter().map(|(n, _)| n.clone()).collect() } else { metrics.to_vec() };
    let mut rows = Vec::new();
    for m in &names {
        let values: Vec<f64> = flat
            .iter()
            .map(|f| {
                f.iter().find(|(n, _)| n == m).map(|(_, v)| *v).ok_or_else(|| Error::UnknownName {
                    what: "metric".into(),
                    name: m.clone(),
                    expected: match &scenario.sim.outputs {
                        // Most likely an output the scenario does not record: say which ones it has.
                        Some(list) => format!(
                            "the metrics of the outputs the scenario records, sim.outputs = {list:?}: {}",
                            f.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ")
                        ),
                        None => "output.metric names of the summary, e.g. heave_accel.wk_rms".into(),
                    },
                })
            })
            .collect::<Result<_>>()?;
        let base = values[0];
        let improvement_pct = values.iter().map(|v| percent_improvement(base, *v)).collect();
        rows.push(ComparisonRow { metric: m.clone(), values, improvement_pct });
    }
    let controllers: Vec<String> = runs.iter().map(|r| r.controller.clone()).collect();
    Ok(ComparisonTable { scenario: scenario.name.clone(), baseline: controllers[0].clone(), controllers, rows })
}
