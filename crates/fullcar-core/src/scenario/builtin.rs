//! Built-in scenarios, stored as the TOML a user would write.
//!
//! Bump timings follow the thesis (ch. 3.3 and 4.2). The thesis gives no
//! heights (5 cm is used) and its rear timings imply two different speeds:
//! single bump up, front 4.00-4.25 s and rear 4.30-4.55 s, a rear delay of
//! 0.30 s, i.e. 9.33 m/s for the 2.8 m wheelbase; single bump down and the
//! first double bump, front 1.00 s and rear 1.50 s, a delay of 0.50 s,
//! i.e. 5.6 m/s. The thesis's second double bump (front 2.50 s, rear
//! 2.80 s) contradicts its first; a vehicle has one speed, so the double
//! bumps use 5.6 m/s throughout and their rear bumps come 0.5 s after the
//! front ones. The thesis's double-bump widths (0.35 s, then 0.25 s) are kept.

macro_rules! iso {
    ($lower:literal, $class:literal) => {
        concat!(
            "name = \"iso8608-", $lower, "\"\n[road]\nkind = \"iso8608\"\nclass = \"", $class,
            "\"\nspeed_mps = 20.0\nseed = 1\n[sim]\nduration_s = 10.0\n"
        )
    };
}

/// `(name, one-line description, TOML)`.
pub const BUILTIN_SCENARIOS: &[(&str, &str, &str)] = &[
    (
        "single-bump-up",
        "5 cm cosine bump, both sides, front 4.00-4.25 s, rear 0.30 s later (9.33 m/s)",
        r#"name = "single-bump-up"
[road]
kind = "bump"
height_m = 0.05
start_s = 4.0
width_s = 0.25
speed_mps = 9.333333333333334
sides = "both"
[sim]
duration_s = 8.0
"#,
    ),
    (
        "double-bump-up",
        "two 5 cm bumps, front at 1.00 s (0.35 s wide) and 2.50 s (0.25 s), rear 0.5 s later (5.6 m/s)",
        r#"name = "double-bump-up"
[road]
kind = "double_bump"
speed_mps = 5.6
bumps = [
  { height_m = 0.05, start_s = 1.0, width_s = 0.35, sides = "both" },
  { height_m = 0.05, start_s = 2.5, width_s = 0.25, sides = "both" },
]
[sim]
duration_s = 6.0
"#,
    ),
    (
        "single-bump-down",
        "5 cm cosine dip, both sides, front 1.00-1.25 s, rear 0.5 s later (5.6 m/s)",
        r#"name = "single-bump-down"
[road]
kind = "bump"
height_m = -0.05
start_s = 1.0
width_s = 0.25
speed_mps = 5.6
sides = "both"
[sim]
duration_s = 5.0
"#,
    ),
    (
        "double-bump-down",
        "two 5 cm dips, front at 1.00 s (0.35 s wide) and 2.50 s (0.25 s), rear 0.5 s later (5.6 m/s)",
        r#"name = "double-bump-down"
[road]
kind = "double_bump"
speed_mps = 5.6
bumps = [
  { height_m = -0.05, start_s = 1.0, width_s = 0.35, sides = "both" },
  { height_m = -0.05, start_s = 2.5, width_s = 0.25, sides = "both" },
]
[sim]
duration_s = 6.0
"#,
    ),
    (
        "thesis-comparison",
        "thesis ch. 4.3: z1 = 0.15(1 - cos 2 pi t), z2 = 0.10(1 - cos 2 pi t) on 1-2 s, z3 = z4 = 0.10(1 - cos 2 pi t) on 6-7 s",
        r#"name = "thesis-comparison"
[road]
kind = "wheel_bumps"
bumps = [
  { wheel = "fl", height_m = 0.30, start_s = 1.0, width_s = 1.0 },
  { wheel = "fr", height_m = 0.20, start_s = 1.0, width_s = 1.0 },
  { wheel = "rl", height_m = 0.20, start_s = 6.0, width_s = 1.0 },
  { wheel = "rr", height_m = 0.20, start_s = 6.0, width_s = 1.0 },
]
[sim]
duration_s = 10.0
"#,
    ),
    ("iso8608-a", "ISO 8608 class A (very good) random road at 20 m/s, 10 s, seed 1", iso!("a", "A")),
    ("iso8608-b", "ISO 8608 class B (good) random road at 20 m/s, 10 s, seed 1", iso!("b", "B")),
    ("iso8608-c", "ISO 8608 class C (average) random road at 20 m/s, 10 s, seed 1", iso!("c", "C")),
    ("iso8608-d", "ISO 8608 class D (poor) random road at 20 m/s, 10 s, seed 1", iso!("d", "D")),
    ("iso8608-e", "ISO 8608 class E (very poor) random road at 20 m/s, 10 s, seed 1", iso!("e", "E")),
    ("iso8608-f", "ISO 8608 class F random road at 20 m/s, 10 s, seed 1", iso!("f", "F")),
    ("iso8608-g", "ISO 8608 class G random road at 20 m/s, 10 s, seed 1", iso!("g", "G")),
    ("iso8608-h", "ISO 8608 class H random road at 20 m/s, 10 s, seed 1", iso!("h", "H")),
];
