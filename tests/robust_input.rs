//! Bad input never panics (proptest): mutated scenario and sweep TOML
//! (from the fuzz seed corpus and the built-ins) go through parsing and full
//! validation, generated road CSV through the reader; every outcome is a
//! value or a typed error. The same inputs drive the cargo-fuzz targets in
//! `fuzz/` (run by `scripts/fuzz.sh`), which explore far more of them.

use fullcar::road::MeasuredProfile;
use fullcar::scenario::{ScenarioSpec, BUILTIN_SCENARIOS};
use fullcar::sweep::{SweepSpec, MAX_SWEEP_RUNS};
use fullcar::Error;
use proptest::prelude::*;
use std::path::Path;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

/// The committed seed corpus of the fuzz targets.
const SCENARIO_SEEDS: &[&str] = &[
    include_str!("../fuzz/corpus/scenario_toml/full-doc-example.toml"),
    include_str!("../fuzz/corpus/scenario_toml/mpc-sine.toml"),
    include_str!("../fuzz/corpus/scenario_toml/pid-step.toml"),
    include_str!("../fuzz/corpus/scenario_toml/lqg-csv.toml"),
    include_str!("../fuzz/corpus/scenario_toml/hybrid-double.toml"),
];
const SWEEP_SEEDS: &[&str] = &[
    include_str!("../fuzz/corpus/sweep_toml/sweep-mass-speed.toml"),
    include_str!("../fuzz/corpus/sweep_toml/random.toml"),
    include_str!("../fuzz/corpus/sweep_toml/inline.toml"),
];
const CSV_SEEDS: &[&str] = &[
    include_str!("../fuzz/corpus/road_csv/simple.csv"),
    include_str!("../fuzz/corpus/road_csv/bom-comments.csv"),
    include_str!("../fuzz/corpus/road_csv/decreasing.csv"),
];

/// Values that have broken parsers before: signs, zero, extremes, NaN,
/// overflowing integers, wrong types.
const NASTY: &[&str] = &[
    "-1", "0", "-0.0", "1e308", "-1e308", "1e-320", "nan", "inf", "-inf", "18446744073709551615", "9223372036854775807",
    "-9223372036854775808", "4294967296", "1e9", "0.5", "\"x\"", "\"\"", "[]", "[1.0, -1.0]", "{}", "true", "1979-05-27",
    "{ min = 1.0, max = 1e308 }", "{ choices = [] }", "\"../../nonexistent.csv\"", "\"single-bump-up\"",
];

/// Keys (in and out of their sections) to insert.
const KEYS: &[&str] = &[
    "duration_s", "dt_s", "log_rate_hz", "integrator", "speed_mps", "height_m", "width_s", "start_s", "length_m", "class",
    "seed", "n_max_cycles_per_m", "n_min_cycles_per_m", "bandwidth_hz", "force_limit_n", "rate_limit_n_per_s", "model",
    "kind", "horizon", "sample_time_s", "preview_s", "reduced_order", "design_model", "weights", "sensors", "kp",
    "hybrid_alpha", "sprung_mass_kg", "wheelbase_m", "preset", "file", "samples", "base", "\"road.speed_mps\"",
    "\"sim.dt_s\"", "\"controller.horizon\"", "\"vehicle.sprung_mass_kg\"", "[sim]", "[road]", "[controller]",
    "[vehicle]", "[actuator]", "[grid]", "[random]", "[base]",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the k-th number with a nasty value.
    Number(usize, usize),
    /// Delete a line.
    Delete(usize),
    /// Duplicate a line.
    Duplicate(usize),
    /// Insert `key = value` (or a bare header) before a line.
    Insert(usize, usize, usize),
    /// Cut the text at a byte.
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..NASTY.len()).prop_map(|(k, v)| Mutation::Number(k, v)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        3 => (any::<usize>(), 0..KEYS.len(), 0..NASTY.len()).prop_map(|(l, k, v)| Mutation::Insert(l, k, v)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// Byte ranges of numeric literals.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_digit() || matches!(b[e], b'.' | b'e' | b'E' | b'+' | b'-' | b'_')) {
                e += 1;
            }
            out.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

fn mutate(seed: &str, muts: &[Mutation]) -> String {
    let mut text = seed.to_string();
    for m in muts {
        let lines: Vec<&str> = text.lines().collect();
        let nl = lines.len().max(1);
        text = match *m {
            Mutation::Number(k, v) => {
                let nums = numbers(&text);
                if nums.is_empty() {
                    continue;
                }
                let (s, e) = nums[k % nums.len()];
                format!("{}{}{}", &text[..s], NASTY[v], &text[e..])
            }
            Mutation::Delete(l) => lines.iter().enumerate().filter(|(i, _)| *i != l % nl).map(|(_, s)| *s).collect::<Vec<_>>().join("\n"),
            Mutation::Duplicate(l) => {
                let mut v = lines.clone();
                if !v.is_empty() {
                    v.insert(l % nl, lines[l % nl]);
                }
                v.join("\n")
            }
            Mutation::Insert(l, k, v) => {
                let line = if KEYS[k].starts_with('[') { KEYS[k].to_string() } else { format!("{} = {}", KEYS[k], NASTY[v]) };
                let mut v = lines.clone();
                v.insert(l % (lines.len() + 1), &line);
                v.join("\n")
            }
            Mutation::Truncate(p) => {
                let mut p = p % (text.len() + 1);
                while !text.is_char_boundary(p) {
                    p -= 1;
                }
                text[..p].to_string()
            }
        };
    }
    text
}

/// Errors a user can see: every variant is typed; this only checks that the
/// message is non-empty (a panic would have failed the test already).
fn typed(e: &Error) -> bool {
    !e.to_string().is_empty()
}

const NO_DIR: &str = "/nonexistent-fullcar-robust";

proptest! {
    #![proptest_config(config(160))]

    /// Mutated scenario TOML: parse + resolve never panics.
    #[test]
    fn mutated_scenarios_never_panic(
        seed in 0..SCENARIO_SEEDS.len() + BUILTIN_SCENARIOS.len(),
        muts in proptest::collection::vec(mutation(), 0..6),
    ) {
        let base = SCENARIO_SEEDS.get(seed).copied().unwrap_or_else(|| BUILTIN_SCENARIOS[seed - SCENARIO_SEEDS.len()].2);
        let text = mutate(base, &muts);
        match ScenarioSpec::from_toml_str(&text, "prop").and_then(|s| s.resolve(Path::new(NO_DIR))) {
            Ok(s) => prop_assert!(s.sim.dt_s > 0.0 && s.sim.duration_s >= s.sim.dt_s),
            Err(e) => prop_assert!(typed(&e)),
        }
    }

    /// Mutated sweep TOML: parse, expand and resolve of the first run never
    /// panic; the run count stays bounded and matches `len()`.
    #[test]
    fn mutated_sweeps_never_panic(seed in 0..SWEEP_SEEDS.len(), muts in proptest::collection::vec(mutation(), 0..6)) {
        let text = mutate(SWEEP_SEEDS[seed], &muts);
        match SweepSpec::from_toml_str(&text, "prop", Path::new(NO_DIR)) {
            Ok(s) => {
                prop_assert!(s.len() <= MAX_SWEEP_RUNS);
                match s.expand() {
                    Ok(runs) => {
                        prop_assert_eq!(runs.len(), s.len());
                        if let Err(e) = runs[0].spec.resolve(&s.base_dir) {
                            prop_assert!(typed(&e));
                        }
                    }
                    Err(e) => prop_assert!(typed(&e)),
                }
            }
            Err(e) => prop_assert!(typed(&e)),
        }
    }

    /// Arbitrary text is never a panic for either loader.
    #[test]
    fn arbitrary_text_never_panics(text in ".{0,400}") {
        if let Ok(s) = ScenarioSpec::from_toml_str(&text, "prop") {
            let _ = s.resolve(Path::new(NO_DIR));
        }
        let _ = SweepSpec::from_toml_str(&text, "prop", Path::new(NO_DIR));
        let _ = MeasuredProfile::parse_csv(&text, "prop.csv");
    }
}

/// A CSV cell: numbers, specials, junk.
fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-1e3f64..1e3).prop_map(|v| v.to_string()),
        1 => proptest::sample::select(vec!["nan", "inf", "-inf", "", " ", "1e400", "-1e-400", "0x10", "1,5", "\"1\"", "1e308", "-0"])
            .prop_map(str::to_string),
        1 => "[a-z#]{0,4}",
    ]
}

proptest! {
    #![proptest_config(config(200))]

    /// Generated CSV: a parsed profile satisfies the documented invariants;
    /// a rejection is a DataLine error whose line exists in the text.
    #[test]
    fn road_csv_never_panics_and_reports_a_real_line(
        header in prop_oneof![3 => Just("distance_m,left_m,right_m".to_string()), 1 => "[a-z_,]{0,30}"],
        rows in proptest::collection::vec(proptest::collection::vec(cell(), 0..5), 0..12),
        seed in 0..CSV_SEEDS.len(),
        cut in any::<usize>(),
        use_seed in any::<bool>(),
    ) {
        let text = if use_seed {
            let s = CSV_SEEDS[seed];
            let mut p = cut % (s.len() + 1);
            while !s.is_char_boundary(p) { p -= 1; }
            s[..p].to_string()
        } else {
            let body: Vec<String> = rows.iter().map(|r| r.join(",")).collect();
            format!("{header}\n{}\n", body.join("\n"))
        };
        match MeasuredProfile::parse_csv(&text, "prop.csv") {
            Ok(p) => {
                prop_assert!(p.distance_m.len() >= 2);
                prop_assert_eq!(p.distance_m.len(), p.left_m.len());
                prop_assert_eq!(p.distance_m.len(), p.right_m.len());
                prop_assert!(p.distance_m.windows(2).all(|w| w[1] > w[0]));
                prop_assert!(p.distance_m.iter().chain(&p.left_m).chain(&p.right_m).all(|v| v.is_finite()));
            }
            Err(Error::DataLine { line, source_name, message }) => {
                prop_assert_eq!(source_name, "prop.csv");
                prop_assert!(line >= 1 && line <= text.lines().count().max(1), "line {line} of {}: {message}", text.lines().count());
            }
            Err(e) => prop_assert!(false, "not a DataLine error: {e}"),
        }
    }
}

/// Sweeps too large to expand are refused up front with a typed error that
/// names the limit (and never allocate: an overflowing grid product is
/// caught too).
#[test]
fn oversized_sweeps_are_refused_before_expansion() {
    let many: Vec<String> = (0..10).map(|i| format!("{}.0", 1000 + i)).collect();
    let axes: String = ["vehicle.sprung_mass_kg", "road.speed_mps", "sim.duration_s", "road.height_m", "road.width_s", "road.start_s", "actuator.force_limit_n", "sim.log_rate_hz"]
        .iter()
        .map(|p| format!("\"{p}\" = [{}]\n", many.join(", ")))
        .collect();
    for text in [
        format!("base = \"single-bump-up\"\n[grid]\n{axes}"),
        "base = \"single-bump-up\"\nsamples = 9223372036854775807\n[random]\n\"road.speed_mps\" = { min = 1.0, max = 2.0 }\n".to_string(),
        "base = \"single-bump-up\"\nsamples = 1000000000000\n[grid]\n\"road.speed_mps\" = [1.0, 2.0, 3.0]\n[random]\n\"road.height_m\" = { min = 0.01, max = 0.02 }\n".to_string(),
    ] {
        let e = SweepSpec::from_toml_str(&text, "big", Path::new(".")).err().expect("must be refused");
        let msg = e.to_string();
        assert!(msg.contains(&MAX_SWEEP_RUNS.to_string()) && msg.contains("runs"), "{msg}");
    }
}
