//! Road CSV: any bytes parse to a valid profile or a typed error naming
//! the line; a parsed profile satisfies the documented invariants.
#![no_main]

use fullcar_core::road::MeasuredProfile;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(p) = MeasuredProfile::parse_csv(text, "fuzz.csv") {
        assert!(p.distance_m.len() >= 2);
        assert_eq!(p.distance_m.len(), p.left_m.len());
        assert_eq!(p.distance_m.len(), p.right_m.len());
        assert!(p.distance_m.windows(2).all(|w| w[1] > w[0]));
        assert!(p.left_m.iter().chain(&p.right_m).chain(&p.distance_m).all(|v| v.is_finite()));
    }
});
