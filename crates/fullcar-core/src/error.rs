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
    #[error("{field} {rule}, got {}", echo(.value))]
    InvalidParameter {
        /// Dotted path of the parameter.
        field: String,
        /// The rule it violates, e.g. `must be > 0`.
        rule: String,
        /// The offending value, formatted.
        value: String,
    },
    /// A parameter was given that does not apply (e.g. `bandwidth_hz` for the ideal actuator).
    #[error("{} {}", echo(.field), echo_message(.reason))]
    InapplicableParameter {
        /// Dotted path of the parameter.
        field: String,
        /// Why it does not apply.
        reason: String,
    },
    /// A TOML document could not be read (syntax error, unknown key, wrong type).
    #[error("{source_name}: {}", echo_message(.message))]
    Toml {
        /// Where the document came from (a file path or `<string>`).
        source_name: String,
        /// The parser's message (names the key and line).
        message: String,
    },
    /// A line of a text data file (e.g. a road CSV) is malformed. `line` is
    /// 1-based, counting the header.
    #[error("{source_name} line {line}: {}", echo_message(.message))]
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
    #[error("unknown {what} '{}' (expected one of: {expected})", echo(.name))]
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

/// Formats a number as users typed it: `-5` rather than `-5.0`, `NaN`,
/// `inf`; beyond `1e16` or below `1e-5` in magnitude in the shortest
/// exponent form (`1e300`, `5e-324`), never as hundreds of digits.
///
/// ```
/// use fullcar_core::error::format_value;
/// assert_eq!(format_value(-5.0), "-5");
/// assert_eq!(format_value(0.25), "0.25");
/// assert_eq!(format_value(1e300), "1e300");
/// assert_eq!(format_value(5e-324), "5e-324");
/// assert_eq!(format_value(f64::NEG_INFINITY), "-inf");
/// ```
pub fn format_value(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else if v == 0.0 || (1e-5..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Longest message (a parser's or a data line's) an error shows, characters.
const MAX_MESSAGE_CHARS: usize = 500;

/// `s` cut to `max` characters, saying how long it was.
fn cut(s: &str, max: usize) -> std::borrow::Cow<'_, str> {
    match s.char_indices().nth(max) {
        None => s.into(),
        Some((end, _)) => format!("{}... ({} characters)", &s[..end], s.chars().count()).into(),
    }
}

/// A value or name as an error shows it: at most
/// [`MAX_ECHO_CHARS`](crate::limits::MAX_ECHO_CHARS) characters, longer
/// ones cut with their length said (a 50 MB field gives one short line).
///
/// ```
/// use fullcar_core::error::echo;
/// assert_eq!(echo("heave"), "heave");
/// let long = "9".repeat(1_000_000);
/// assert_eq!(echo(&long), format!("{}... (1000000 characters)", &long[..80]));
/// ```
pub fn echo(s: &str) -> std::borrow::Cow<'_, str> {
    cut(s, crate::limits::MAX_ECHO_CHARS)
}

/// A message holding user text (a TOML parser's, a data line's): at most
/// 500 characters.
pub fn echo_message(s: &str) -> std::borrow::Cow<'_, str> {
    cut(s, MAX_MESSAGE_CHARS)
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
