//! Flags that name a core enum are parsed by the core's `FromStr`, so the
//! accepted names and the error that lists them live in one place.

use std::str::FromStr;

/// A clap value parser over `T`'s `FromStr` in fullcar-core.
pub fn core_name<T: FromStr<Err = fullcar_core::Error>>(name: &str) -> Result<T, String> {
    name.parse().map_err(|e: fullcar_core::Error| e.to_string())
}
