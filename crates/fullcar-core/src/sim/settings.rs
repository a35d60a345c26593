//! Simulation settings: the `[sim]` table of a scenario.

use crate::error::{format_value, Error, Result};
use crate::limits::{check_time, MAX_SIM_STEPS};
use crate::params::Rule;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How the plant is advanced between control updates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Exact zero-order-hold discretisation (matrix exponential).
    Zoh,
    /// Classic fixed-step fourth-order Runge-Kutta.
    Rk4,
}

/// Validated simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Control and integration step, s.
    pub dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Rate of logged messages, Hz (metrics use every step).
    pub log_rate_hz: f64,
    /// The outputs the run records (`None`: every output of the model).
    /// Each entry is an output name (`heave_accel`) or a prefix ending in
    /// `*` (`susp_defl_*`); see [`output_rows`](Self::output_rows). Commands
    /// and road heights are always recorded. Fewer outputs make long runs
    /// and sweeps lighter; the summary then holds metrics of the recorded
    /// outputs only.
    pub outputs: Option<Vec<String>>,
    /// The initial state by state name (`heave`, `pitch_rate`,
    /// `wheel_z_fl`, ... as in the model's `state_names`), SI units,
    /// relative to static equilibrium; states not named start at 0. Empty
    /// (the default): the car starts at rest in equilibrium. Resolved
    /// against a model by [`initial_state_vector`](Self::initial_state_vector);
    /// an explicit `x0` given to [`simulate`](super::simulate) takes its place.
    pub initial_state: Vec<(String, f64)>,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self { duration_s: 10.0, dt_s: 1e-3, integrator: Integrator::Zoh, log_rate_hz: 100.0, outputs: None, initial_state: Vec::new() }
    }
}

/// The `[sim]` table: every key optional (defaults: 10 s, 1 ms, `zoh`,
/// 100 Hz, every output recorded, starting in equilibrium).
///
/// ```toml
/// [sim]
/// duration_s = 3.0
/// initial_state = { heave = 0.02, pitch_rate = 0.1 }   # a free response from 2 cm up
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Duration, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Step, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    /// `zoh` or `rk4`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrator: Option<Integrator>,
    /// Log rate, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_rate_hz: Option<f64>,
    /// Recorded outputs: names or `prefix*` patterns (default: all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Vec<String>>,
    /// Initial state by state name, relative to equilibrium (default: all 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_state: Option<BTreeMap<String, f64>>,
}

impl SimSpec {
    /// The settings with defaults filled in, validated.
    pub fn resolve(&self) -> Result<SimSettings> {
        let d = SimSettings::default();
        let s = SimSettings {
            duration_s: self.duration_s.unwrap_or(d.duration_s),
            dt_s: self.dt_s.unwrap_or(d.dt_s),
            integrator: self.integrator.unwrap_or(d.integrator),
            log_rate_hz: self.log_rate_hz.unwrap_or(d.log_rate_hz),
            outputs: self.outputs.clone(),
            initial_state: self.initial_state.iter().flatten().map(|(k, v)| (k.clone(), *v)).collect(),
        };
        s.validate()?;
        Ok(s)
    }
}

impl SimSettings {
    /// Checks positivity and that the step fits the duration and log rate.
    pub fn validate(&self) -> Result<()> {
        Rule::Positive.check("sim.duration_s", self.duration_s)?;
        check_time("sim.dt_s", self.dt_s)?;
        Rule::Positive.check("sim.log_rate_hz", self.log_rate_hz)?;
        if self.dt_s > self.duration_s {
            return Err(Error::invalid("sim.dt_s", format!("must be <= sim.duration_s ({})", format_value(self.duration_s)), self.dt_s));
        }
        if self.log_rate_hz * self.dt_s > 1.0 + 1e-9 {
            return Err(Error::invalid(
                "sim.log_rate_hz",
                format!("must be <= 1 / sim.dt_s ({})", format_value(1.0 / self.dt_s)),
                self.log_rate_hz,
            ));
        }
        if self.steps() > MAX_SIM_STEPS {
            return Err(Error::invalid("sim.dt_s", format!("gives more than {MAX_SIM_STEPS} steps; use a larger step"), self.dt_s));
        }
        if let Some(list) = &self.outputs {
            if list.is_empty() {
                return Err(Error::InvalidParameter {
                    field: "sim.outputs".into(),
                    rule: "must name at least one output (leave it out to record every output)".into(),
                    value: "[]".into(),
                });
            }
        }
        for (name, v) in &self.initial_state {
            Rule::Finite.check(&format!("sim.initial_state.{name}"), *v)?;
        }
        Ok(())
    }

    /// The initial state vector for a model whose states are `state_names`:
    /// `None` without [`initial_state`](Self::initial_state) (start at 0),
    /// else the named entries set and the others 0.
    ///
    /// Errors: a name that is not a state ([`Error::UnknownName`] listing
    /// the model's states), a name given twice.
    ///
    /// ```
    /// use fullcar_core::sim::SimSettings;
    /// let names: Vec<String> = ["heave", "wheel_z_fl", "heave_rate", "wheel_vel_fl"].map(String::from).into();
    /// let s = SimSettings { initial_state: vec![("heave".into(), 0.02)], ..SimSettings::default() };
    /// assert_eq!(s.initial_state_vector(&names).unwrap(), Some(vec![0.02, 0.0, 0.0, 0.0]));
    /// let bad = SimSettings { initial_state: vec![("pitch".into(), 0.1)], ..SimSettings::default() };
    /// let e = bad.initial_state_vector(&names).unwrap_err().to_string();
    /// assert!(e.contains("pitch") && e.contains("heave, wheel_z_fl, heave_rate, wheel_vel_fl"));
    /// ```
    pub fn initial_state_vector(&self, state_names: &[String]) -> Result<Option<Vec<f64>>> {
        if self.initial_state.is_empty() {
            return Ok(None);
        }
        let mut x = vec![0.0; state_names.len()];
        let mut set = vec![false; state_names.len()];
        for (name, v) in &self.initial_state {
            let i = state_names.iter().position(|n| n == name).ok_or_else(|| Error::UnknownName {
                what: "sim.initial_state state".into(),
                name: name.clone(),
                expected: state_names.join(", "),
            })?;
            if set[i] {
                return Err(Error::InvalidParameter {
                    field: format!("sim.initial_state.{name}"),
                    rule: "must be given once".into(),
                    value: format!("{v}"),
                });
            }
            Rule::Finite.check(&format!("sim.initial_state.{name}"), *v)?;
            set[i] = true;
            x[i] = *v;
        }
        Ok(Some(x))
    }

    /// The rows (indices into `names`, in model order, each once) of the
    /// outputs to record: all of them without [`outputs`](Self::outputs),
    /// else those named exactly or matching a `prefix*` entry.
    ///
    /// Errors: an entry that matches no output ([`Error::UnknownName`]
    /// listing the outputs).
    ///
    /// ```
    /// use fullcar_core::sim::SimSettings;
    /// let names: Vec<String> = ["heave", "heave_accel", "susp_defl_fl", "susp_defl_fr"].map(String::from).into();
    /// let s = SimSettings { outputs: Some(vec!["susp_defl_*".into(), "heave".into()]), ..SimSettings::default() };
    /// assert_eq!(s.output_rows(&names).unwrap(), [0, 2, 3]);
    /// let bad = SimSettings { outputs: Some(vec!["heave_acc".into()]), ..SimSettings::default() };
    /// assert!(bad.output_rows(&names).unwrap_err().to_string().contains("heave_acc"));
    /// ```
    pub fn output_rows(&self, names: &[String]) -> Result<Vec<usize>> {
        let Some(list) = &self.outputs else { return Ok((0..names.len()).collect()) };
        let matches = |entry: &str, name: &str| match entry.strip_suffix('*') {
            Some(prefix) => name.starts_with(prefix),
            None => name == entry,
        };
        if let Some(entry) = list.iter().find(|e| !names.iter().any(|n| matches(e, n))) {
            return Err(Error::UnknownName {
                what: "sim.outputs entry (an output name or a prefix ending in *)".into(),
                name: entry.clone(),
                expected: names.join(", "),
            });
        }
        Ok((0..names.len()).filter(|&i| list.iter().any(|e| matches(e, &names[i]))).collect())
    }

    /// Number of steps (`duration / dt`, rounded).
    pub fn steps(&self) -> usize {
        (self.duration_s / self.dt_s).round() as usize
    }
}
