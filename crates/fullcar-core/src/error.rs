//! Error types of the core.
//!
//! Every error names what is wrong and, where it applies, the offending field
//! and value, so that the CLI and the Python module can show it unchanged.

use thiserror::Error;

/// Everything that can go wrong in `fullcar-core`.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A parameter failed validation. `field` is the dotted path
    /// (`vehicle.sprung_mass_kg`), `rule` the violated rule (`must be > 0`).
    #[error("{field} {rule}, got {value}")]
    InvalidParameter {
        /// Dotted path of the parameter.
        field: String,
        /// The rule it violates, e.g. `must be > 0`.
        rule: String,
        /// The offending value, formatted.
        value: String,
    },
    /// A parameter was given that does not apply (e.g. `bandwidth_hz` for the ideal actuator).
    #[error("{field} {reason}")]
    InapplicableParameter {
        /// Dotted path of the parameter.
        field: String,
        /// Why it does not apply.
        reason: String,
    },
    /// A TOML document could not be read (syntax error, unknown key, wrong type).
    #[error("{source_name}: {message}")]
    Toml {
        /// Where the document came from (a file path or `<string>`).
        source_name: String,
        /// The parser's message (names the key and line).
        message: String,
    },
    /// A line of a text data file (e.g. a road CSV) is malformed. `line` is
    /// 1-based, counting the header.
    #[error("{source_name} line {line}: {message}")]
    DataLine {
        /// Where the data came from (a file path or `<string>`).
        source_name: String,
        /// The 1-based line number.
        line: usize,
        /// What is wrong, naming the column and value.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// An unknown name was given (preset, model kind, signal name ...).
    #[error("unknown {what} '{name}' (expected one of: {expected})")]
    UnknownName {
        /// What kind of name, e.g. `vehicle preset`.
        what: String,
        /// The name given.
        name: String,
        /// The accepted names, comma separated.
        expected: String,
    },
    /// Matrix shapes do not conform.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A matrix or vector contains NaN or infinity.
    #[error("{0} contains a non-finite value (NaN or infinity)")]
    NonFinite(String),
    /// A matrix that must be symmetric / definite is not.
    #[error("{0}")]
    NotDefinite(String),
    /// The problem has no solution of the required kind (e.g. not stabilisable).
    #[error("{0}")]
    NoSolution(String),
    /// A numerical method failed (no convergence, breakdown).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, rule: impl Into<String>, value: f64) -> Self {
        Error::InvalidParameter {
            field: field.into(),
            rule: rule.into(),
            value: format_value(value),
        }
    }
}

/// Formats a number as users typed it: `-5` rather than `-5.0`, `NaN`, `inf`.
pub(crate) fn format_value(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v}")
    }
}

/// Runs `f`, turning a panic inside the engine into an error of this call
/// (`internal error (panic): ...`), so one bad run never takes down a sweep
/// or a batch.
pub(crate) fn catch_panic<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default();
        Err(Error::Numerical(format!("internal error (panic): {msg}")))
    })
}
