//! Scenario TOML: parsing and full validation (`resolve`) must return a
//! value or a typed error for any bytes, never panic.
#![no_main]

use fullcar_core::scenario::ScenarioSpec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(spec) = ScenarioSpec::from_toml_str(text, "fuzz") {
        // Relative files (vehicle, road CSV) resolve against a directory
        // that does not exist: a typed Io error.
        let _ = spec.resolve(std::path::Path::new("/nonexistent-fullcar-fuzz"));
    }
});
