//! Random sweep parameters: uniform ranges and choices.

use crate::error::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toml::Value;

/// How one random parameter is drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum Draw {
    /// Uniform on `[min, max)` (`min == max` gives `min`).
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// One of the values, each equally likely.
    Choices(Vec<Value>),
}

/// The random stream of a sweep (ChaCha8, reproducible across platforms).
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

impl Draw {
    /// One draw.
    pub fn draw(&self, rng: &mut ChaCha8Rng) -> Value {
        match self {
            Draw::Uniform { min, max } => Value::Float(if max > min { rng.random_range(*min..*max) } else { *min }),
            Draw::Choices(c) => c[rng.random_range(0..c.len())].clone(),
        }
    }

    /// A representative value (for checking the path).
    pub fn example(&self) -> Value {
        match self {
            Draw::Uniform { min, .. } => Value::Float(*min),
            Draw::Choices(c) => c[0].clone(),
        }
    }
}

fn number(field: &str, v: Option<&Value>) -> Result<f64> {
    match v {
        Some(Value::Float(x)) if x.is_finite() => Ok(*x),
        Some(Value::Integer(i)) => Ok(*i as f64),
        _ => Err(Error::InapplicableParameter { field: field.into(), reason: "must be a finite number".into() }),
    }
}

/// Parses `{ min = .., max = .. }` or `{ choices = [..] }` for `path`.
pub fn parse_random(path: &str, v: &Value) -> Result<Draw> {
    let field = format!("random.{path}");
    let t = v.as_table().ok_or_else(|| Error::InapplicableParameter { field: field.clone(), reason: "must be { min = .., max = .. } or { choices = [..] }".into() })?;
    if let Some(unknown) = t.keys().find(|k| !["min", "max", "choices"].contains(&k.as_str())) {
        return Err(Error::UnknownName { what: format!("key of {field}"), name: unknown.clone(), expected: "min, max, choices".into() });
    }
    if let Some(c) = t.get("choices") {
        if t.len() > 1 {
            return Err(Error::InapplicableParameter { field, reason: "takes either choices or min and max".into() });
        }
        return match c {
            Value::Array(a) if !a.is_empty() => Ok(Draw::Choices(a.clone())),
            _ => Err(Error::InapplicableParameter { field: format!("{field}.choices"), reason: "must be a non-empty array".into() }),
        };
    }
    let min = number(&format!("{field}.min"), t.get("min"))?;
    let max = number(&format!("{field}.max"), t.get("max"))?;
    if max < min {
        return Err(Error::invalid(format!("{field}.max"), format!("must be >= min ({})", crate::error::format_value(min)), max));
    }
    Ok(Draw::Uniform { min, max })
}
