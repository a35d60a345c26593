//! Simulation settings: the `[sim]` table of a scenario.

use crate::error::{Error, Result};
use crate::params::Rule;
use serde::{Deserialize, Serialize};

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Control and integration step, s.
    pub dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Rate of logged messages, Hz (metrics use every step).
    pub log_rate_hz: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self { duration_s: 10.0, dt_s: 1e-3, integrator: Integrator::Zoh, log_rate_hz: 100.0 }
    }
}

/// The `[sim]` table: every key optional (defaults: 10 s, 1 ms, `zoh`, 100 Hz).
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
        };
        s.validate()?;
        Ok(s)
    }
}

impl SimSettings {
    /// Checks positivity and that the step fits the duration and log rate.
    pub fn validate(&self) -> Result<()> {
        Rule::Positive.check("sim.duration_s", self.duration_s)?;
        Rule::Positive.check("sim.dt_s", self.dt_s)?;
        Rule::Positive.check("sim.log_rate_hz", self.log_rate_hz)?;
        if self.dt_s > self.duration_s {
            return Err(Error::invalid("sim.dt_s", format!("must be <= sim.duration_s ({})", self.duration_s), self.dt_s));
        }
        if self.log_rate_hz * self.dt_s > 1.0 + 1e-9 {
            return Err(Error::invalid(
                "sim.log_rate_hz",
                format!("must be <= 1 / sim.dt_s ({})", 1.0 / self.dt_s),
                self.log_rate_hz,
            ));
        }
        if self.steps() > 50_000_000 {
            return Err(Error::invalid("sim.dt_s", "gives more than 50 million steps; use a larger step", self.dt_s));
        }
        Ok(())
    }

    /// Number of steps (`duration / dt`, rounded).
    pub fn steps(&self) -> usize {
        (self.duration_s / self.dt_s).round() as usize
    }
}
