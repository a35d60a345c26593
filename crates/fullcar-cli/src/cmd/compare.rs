//! `fullcar compare`: several controllers on one scenario, side by side.

use crate::error::CliError;
use crate::table;
use clap::Args;
use fullcar_core::control::ControllerSpec;
use fullcar_core::scenario::{compare, default_comparison_metrics, ComparisonTable, Scenario};
use serde_json::json;

/// Run several controllers on one scenario and tabulate their metrics.
#[derive(Args, Debug)]
#[command(after_help = "Examples:\n  \
fullcar compare double-bump-up --controllers passive,lqr,lqg\n  \
fullcar compare my.toml --controllers passive,lqr --metrics heave_accel.wk_rms,overall.susp_travel_peak --json\n\n\
The first controller is the baseline; improvement = 100 (baseline - candidate) / baseline, \
positive when the candidate is smaller (better). Each controller runs with the scenario's other \
[controller] settings (design model, weights...) and its own kind.")]
pub struct CompareCmd {
    /// Scenario: a TOML file or a built-in name.
    scenario: String,
    /// Controller kinds, comma separated; the first is the baseline.
    #[arg(long, value_delimiter = ',', default_value = "passive,lqr")]
    controllers: Vec<String>,
    /// Metrics (`output.metric`), comma separated; `all` for every one.
    /// Default: the thesis's Table 4.18/4.19 set plus comfort and peaks,
    /// for the outputs the scenario's model has (no pitch or roll for a quarter car).
    #[arg(long, value_delimiter = ',')]
    metrics: Vec<String>,
    /// Print the table as JSON.
    #[arg(long)]
    json: bool,
}

impl CompareCmd {
    /// Runs the command.
    pub fn run(&self) -> Result<(), CliError> {
        let scenario = Scenario::load(&self.scenario)?;
        let specs: Vec<ControllerSpec> = self
            .controllers
            .iter()
            .map(|k| Ok(scenario.controller.with_kind(k.trim())?))
            .collect::<Result<_, CliError>>()?;
        let metrics: Vec<String> = if self.metrics.iter().any(|m| m == "all") {
            Vec::new()
        } else if self.metrics.is_empty() {
            default_comparison_metrics(scenario.kind)
        } else {
            self.metrics.clone()
        };
        let table = compare(&scenario, &specs, &metrics)?;
        if self.json {
            outln!("{}", serde_json::to_string_pretty(&table_json(&table))?);
        } else {
            out!("{}", render(&table));
        }
        Ok(())
    }
}

/// JSON form: `{scenario, baseline, controllers, rows: [{metric, values: {ctrl: v}, improvement_pct: {ctrl: p}}]}`.
pub fn table_json(t: &ComparisonTable) -> serde_json::Value {
    let rows: Vec<_> = t
        .rows
        .iter()
        .map(|r| {
            let values: serde_json::Map<String, serde_json::Value> =
                t.controllers.iter().zip(&r.values).map(|(c, v)| (c.clone(), json!(v))).collect();
            let imp: serde_json::Map<String, serde_json::Value> =
                t.controllers.iter().zip(&r.improvement_pct).map(|(c, v)| (c.clone(), json!(v))).collect();
            json!({"metric": r.metric, "values": values, "improvement_pct": imp})
        })
        .collect();
    json!({"scenario": t.scenario, "baseline": t.baseline, "controllers": t.controllers, "rows": rows})
}

/// The table as text.
pub fn render(t: &ComparisonTable) -> String {
    let mut header: Vec<String> = vec!["metric".into()];
    for (i, c) in t.controllers.iter().enumerate() {
        header.push(c.clone());
        if i > 0 {
            header.push(format!("{c} vs {}", t.baseline));
        }
    }
    let rows: Vec<Vec<String>> = t
        .rows
        .iter()
        .map(|r| {
            let mut row = vec![r.metric.clone()];
            for (i, v) in r.values.iter().enumerate() {
                row.push(format!("{v:.4e}"));
                if i > 0 {
                    row.push(r.improvement_pct[i].map(|p| format!("{p:+.1}%")).unwrap_or_else(|| "-".into()));
                }
            }
            row
        })
        .collect();
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    format!("scenario '{}', baseline '{}' (improvement = (baseline - candidate) / baseline)\n{}", t.scenario, t.baseline, table::render(&h, &rows))
}
