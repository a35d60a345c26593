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
                *ui = clamp_or_nan(*ui, up - step, up + step);
            }
            if let Some(f) = self.force_limit_n {
                *ui = clamp_or_nan(*ui, -f, f);
            }
            if *ui != orig && !(ui.is_nan() && orig.is_nan()) {
                clipped += 1;
            }
        }
        clipped
    }
}

/// `x` clamped to `[lo, hi]`, or NaN where `f64::clamp` would panic (a NaN
/// bound, `lo > hi`): a NaN command makes the run fail as diverged instead
/// of a panic.
///
/// ```
/// use fullcar_core::sim::clamp_or_nan;
/// assert_eq!(clamp_or_nan(5.0, -1.0, 1.0), 1.0);
/// assert!(clamp_or_nan(0.0, f64::NAN, f64::NAN).is_nan());
/// ```
#[inline]
pub fn clamp_or_nan(x: f64, lo: f64, hi: f64) -> f64 {
    if lo <= hi { x.clamp(lo, hi) } else { f64::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_previous_command_gives_nan_not_a_panic() {
        let l = ActuatorLimits { force_limit_n: Some(1000.0), rate_limit_n_per_s: Some(1e5) };
        let mut u = [500.0, 2000.0];
        let out = std::panic::catch_unwind(move || {
            l.apply(&mut u, &[f64::NAN, 0.0], 1e-3);
            u
        });
        let u = out.expect("no panic");
        assert!(u[0].is_nan());
        assert_eq!(u[1], 100.0); // the rate limit: 1e5 N/s over 1 ms
    }
}
