//! Sweep TOML: parsing, path checks and expansion into runs must return a
//! value or a typed error for any bytes, never panic or allocate without bound.
#![no_main]

use fullcar_core::sweep::SweepSpec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(sweep) = SweepSpec::from_toml_str(text, "fuzz", std::path::Path::new("/nonexistent-fullcar-fuzz")) {
        if let Ok(runs) = sweep.expand() {
            if let Some(run) = runs.first() {
                let _ = run.spec.resolve(&sweep.base_dir);
            }
        }
    }
});
