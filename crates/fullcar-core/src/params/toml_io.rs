//! Reading TOML documents into typed specs, with errors that name the source.

use crate::error::{Error, Result};
use crate::io::{read_input_text, MAX_TOML_BYTES};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Parses a TOML string; `source_name` appears in error messages.
pub fn parse_toml<T: DeserializeOwned>(text: &str, source_name: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::Toml {
        source_name: source_name.to_string(),
        message: e.to_string().trim_end().replace('\n', " "),
    })
}

/// Reads and parses a TOML file: a regular file of at most
/// [`MAX_TOML_BYTES`] (see [`crate::io::input`]).
pub fn read_toml_file<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_input_text(path, MAX_TOML_BYTES)?;
    parse_toml(&text, &path.display().to_string())
}
