//! Reading TOML documents into typed specs, with errors that name the source.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Parses a TOML string; `source_name` appears in error messages.
pub fn parse_toml<T: DeserializeOwned>(text: &str, source_name: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::Toml {
        source_name: source_name.to_string(),
        message: e.to_string().trim_end().replace('\n', " "),
    })
}

/// Reads and parses a TOML file.
pub fn read_toml_file<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_toml(&text, &path.display().to_string())
}
