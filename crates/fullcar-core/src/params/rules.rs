//! Validation rules shared by every parameter set.

use crate::error::{Error, Result};

/// What a scalar parameter must satisfy. Every rule also requires a finite value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Finite and strictly positive (masses, inertias, stiffnesses, lengths).
    Positive,
    /// Finite and non-negative (damping coefficients).
    NonNegative,
    /// Finite, any sign (heights, offsets).
    Finite,
}

impl Rule {
    /// Checks `value` against the rule; the error names `field` and `value`.
    pub fn check(self, field: &str, value: f64) -> Result<()> {
        if !value.is_finite() {
            return Err(Error::invalid(field, "must be finite", value));
        }
        match self {
            Rule::Positive if value <= 0.0 => Err(Error::invalid(field, "must be > 0", value)),
            Rule::NonNegative if value < 0.0 => Err(Error::invalid(field, "must be >= 0", value)),
            _ => Ok(()),
        }
    }
}
