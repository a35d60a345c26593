//! Objective and constraint metrics of the tuner.
//!
//! A metric is an `output.metric` name of the run summary
//! (`heave_accel.wk_rms`). Short names: `wk_rms` means `heave_accel.wk_rms`;
//! any other name without a dot is an `overall` metric
//! (`susp_travel_peak` = `overall.susp_travel_peak`).

use crate::error::{Error, Result};
use crate::metrics::Summary;

/// The full `output.metric` name of a possibly short metric name.
///
/// ```
/// use fullcar_core::tune::metric_name;
/// assert_eq!(metric_name("wk_rms"), "heave_accel.wk_rms");
/// assert_eq!(metric_name("susp_travel_peak"), "overall.susp_travel_peak");
/// assert_eq!(metric_name("pitch_accel.we_rms"), "pitch_accel.we_rms");
/// ```
pub fn metric_name(name: &str) -> String {
    let name = name.trim();
    if name == "wk_rms" {
        "heave_accel.wk_rms".into()
    } else if name.contains('.') {
        name.into()
    } else {
        format!("overall.{name}")
    }
}

/// A metric's value in a summary, or an error naming it.
pub fn metric_value(summary: &Summary, full_name: &str) -> Result<f64> {
    let (output, metric) = full_name.split_once('.').unwrap_or(("overall", full_name));
    summary.get(output, metric).ok_or_else(|| Error::UnknownName {
        what: "metric".into(),
        name: full_name.into(),
        expected: "output.metric names of the summary, e.g. heave_accel.wk_rms, overall.susp_travel_peak".into(),
    })
}

/// `metric <= bound` or `metric >= bound`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Full metric name.
    pub metric: String,
    /// True for `<=`, false for `>=`.
    pub upper: bool,
    /// The bound, in the metric's unit.
    pub bound: f64,
}

impl Constraint {
    /// Parses `metric<=value` or `metric>=value`.
    ///
    /// ```
    /// use fullcar_core::tune::Constraint;
    /// let c = Constraint::parse("susp_travel_peak<=0.08").unwrap();
    /// assert_eq!((c.metric.as_str(), c.upper, c.bound), ("overall.susp_travel_peak", true, 0.08));
    /// assert!(Constraint::parse("susp_travel_peak=0.08").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self> {
        let (metric, upper, value) = if let Some((m, v)) = text.split_once("<=") {
            (m, true, v)
        } else if let Some((m, v)) = text.split_once(">=") {
            (m, false, v)
        } else {
            return Err(Error::InapplicableParameter {
                field: format!("constraint '{text}'"),
                reason: "must be METRIC<=VALUE or METRIC>=VALUE".into(),
            });
        };
        let bound: f64 = value.trim().parse().map_err(|_| Error::InapplicableParameter {
            field: format!("constraint '{text}'"),
            reason: format!("has a bound '{}' that is not a number", value.trim()),
        })?;
        if !bound.is_finite() {
            return Err(Error::invalid(format!("constraint '{text}' bound"), "must be finite", bound));
        }
        Ok(Self { metric: metric_name(metric), upper, bound })
    }

    /// How far `value` violates the constraint, relative to `|bound|` (0 if
    /// satisfied; a zero bound counts absolutely).
    pub fn violation(&self, value: f64) -> f64 {
        let excess = if self.upper { value - self.bound } else { self.bound - value };
        excess.max(0.0) / if self.bound != 0.0 { self.bound.abs() } else { 1.0 }
    }
}
