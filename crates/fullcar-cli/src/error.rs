//! CLI errors and their exit codes.

use fullcar_core::Error as CoreError;

/// What can end a command: bad input (exit 2) or a failed run (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The user's input is wrong: arguments, files, parameters.
    #[error("{0}")]
    Input(String),
    /// The input was fine but the computation failed.
    #[error("{0}")]
    Run(String),
    /// Stopped by the user (Ctrl-C) before the work was done (exit 130).
    #[error("{0}")]
    Interrupted(String),
}

impl CliError {
    /// 2 for bad input, 1 for a failed run, 130 when interrupted.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Run(_) => 1,
            CliError::Interrupted(_) => 130,
        }
    }
}

impl From<CoreError> for CliError {
    fn from(e: CoreError) -> Self {
        match e {
            CoreError::InvalidParameter { .. }
            | CoreError::InapplicableParameter { .. }
            | CoreError::Toml { .. }
            | CoreError::Io { .. }
            | CoreError::DataLine { .. }
            | CoreError::UnknownName { .. }
            | CoreError::Dimension(_)
            | CoreError::NonFinite(_)
            | CoreError::NotDefinite(_) => CliError::Input(e.to_string()),
            CoreError::NoSolution(_) | CoreError::Numerical(_) => CliError::Run(e.to_string()),
        }
    }
}

impl From<serde_json::Error> for CliError {
    fn from(e: serde_json::Error) -> Self {
        CliError::Run(format!("writing JSON: {e}"))
    }
}
