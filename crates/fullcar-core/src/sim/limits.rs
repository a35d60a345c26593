//! Actuator saturation and rate limits: the loop's nonlinearity.

use crate::error::Result;
use crate::params::Rule;

/// Limits applied to every command before it reaches the plant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ActuatorLimits {
    /// Largest absolute command, N (`None`: unlimited).
    pub force_limit_n: Option<f64>,
    /// Largest absolute change of the command per second, N/s (`None`: unlimited).
    pub rate_limit_n_per_s: Option<f64>,
}

impl ActuatorLimits {
    /// Validates the limits (finite and > 0 where given).
    pub fn validate(&self) -> Result<()> {
        if let Some(f) = self.force_limit_n {
            Rule::Positive.check("actuator.force_limit_n", f)?;
        }
        if let Some(r) = self.rate_limit_n_per_s {
            Rule::Positive.check("actuator.rate_limit_n_per_s", r)?;
        }
        Ok(())
    }

    /// Whether any limit is active (the closed loop is then nonlinear).
    pub fn is_active(&self) -> bool {
        self.force_limit_n.is_some() || self.rate_limit_n_per_s.is_some()
    }

    /// Limits `u` in place given the previous command and the step.
    /// Returns how many entries were clipped.
    #[inline]
    pub fn apply(&self, u: &mut [f64], u_prev: &[f64], dt_s: f64) -> usize {
        let mut clipped = 0;
        for (ui, up) in u.iter_mut().zip(u_prev) {
            let orig = *ui;
            if let Some(r) = self.rate_limit_n_per_s {
                let step = r * dt_s;
                *ui = ui.clamp(up - step, up + step);
            }
            if let Some(f) = self.force_limit_n {
                *ui = ui.clamp(-f, f);
            }
            if *ui != orig {
                clipped += 1;
            }
        }
        clipped
    }
}
