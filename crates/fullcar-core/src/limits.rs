//! The documented limits of every size-like or time-like input.
//!
//! Each input is checked against its limit when it is read (a scenario,
//! a sweep or tune spec, a Python argument), so that a mistyped value is an
//! error naming the field and the limit rather than an allocation that
//! aborts the process, or a loop that runs for hours.
//!
//! | input | limit | constant |
//! |---|---|---|
//! | `sim.duration_s / sim.dt_s` | at most 50 million steps | [`MAX_SIM_STEPS`] |
//! | memory of one run (recorded series, weighting FFTs, road) | at most 4 GiB, estimated before the run | [`MAX_RUN_BYTES`] |
//! | weighting FFT of a recorded acceleration (samples + 12 s pad) | at most 2^25 points | [`MAX_WEIGHTING_FFT_LEN`] |
//! | samples of a generated road (ISO 8608 profile, `fullcar.road.iso8608`) | at most 2^24 | [`MAX_ROAD_SAMPLES`] |
//! | durations, widths, time constants (`road.width_s`, `sim.dt_s`, `controller.sample_time_s`, `1 / road.frequency_hz`) | at least 1 us | [`MIN_TIME_S`] |
//! | `road.speed_mps` | at least 0.01 m/s | [`MIN_SPEED_MPS`] |
//! | `controller.horizon` (MPC) | 1 ..= 500 samples | [`MAX_MPC_HORIZON`] |
//! | `controller.max_iterations` (MPC) | 1 ..= 10000 | [`MAX_MPC_ITERATIONS`] |
//! | `controller.reduced_order` | 1 .. the design model's order | (checked at design) |
//! | `tune --budget` | 2 ..= 100000 evaluations | [`MAX_TUNE_BUDGET`] |
//! | `tune --particles` | 1 ..= 1000 | [`MAX_TUNE_PARTICLES`] |
//! | runs of a sweep (grid points x samples) | at most 1 million | [`MAX_SWEEP_RUNS`] |
//! | `sweep --jobs` | 1 ..= 256 worker threads | [`MAX_SWEEP_JOBS`] |
//! | order of a dense linear-algebra call of the Python module (`care`, `lyap`, `hsvd`, ...) | states, inputs, outputs each at most 500 | [`MAX_DENSE_ORDER`] |
//! | result of a Python `forced_response`, `freqresp` | at most 4 GiB | [`MAX_RUN_BYTES`] |
//! | a value echoed in an error message | at most 80 characters | [`MAX_ECHO_CHARS`] |

use crate::error::{Error, Result};

pub use crate::metrics::MAX_WEIGHTING_FFT_LEN;
pub use crate::sweep::MAX_SWEEP_RUNS;

/// Most steps of one run (`sim.duration_s / sim.dt_s`).
pub const MAX_SIM_STEPS: usize = 50_000_000;

/// Most memory one run may need, bytes (4 GiB), estimated before it starts
/// (see [`crate::sim::RunEstimate`]); a larger run is refused with the
/// estimate in the message.
pub const MAX_RUN_BYTES: u64 = 4 << 30;

/// Most samples of a generated road profile (per track): 2^24, about 1 GiB
/// while an ISO 8608 profile is generated (complex spectra of heights and
/// slopes for two tracks).
pub const MAX_ROAD_SAMPLES: usize = 1 << 24;

/// Shortest duration, width or time constant, s (1 us): a bump narrower
/// than this, a step below it or a sine faster than `1 / MIN_TIME_S` is a
/// typing mistake, and an extreme value (`5e-324`) makes the road NaN.
pub const MIN_TIME_S: f64 = 1e-6;

/// Lowest forward speed, m/s: the rear wheels see the front road
/// `wheelbase / speed` later, which the MPC's rear preview buffers step by
/// step.
pub const MIN_SPEED_MPS: f64 = 0.01;

/// Longest MPC horizon, samples (the QP grows linearly, its solve time
/// faster; the default is 20).
pub const MAX_MPC_HORIZON: usize = 500;

/// Largest MPC solver iteration limit.
pub const MAX_MPC_ITERATIONS: u32 = 10_000;

/// Largest tuning budget, cost evaluations (each runs every scenario).
pub const MAX_TUNE_BUDGET: usize = 100_000;

/// Largest particle swarm of the tuner.
pub const MAX_TUNE_PARTICLES: usize = 1_000;

/// Most worker threads of `fullcar sweep --jobs`.
pub const MAX_SWEEP_JOBS: usize = 256;

/// Largest dimension (states, inputs or outputs) of a dense linear-algebra
/// call of the Python module: those solvers are `O(n^3)` and cannot be
/// interrupted (n = 1000 takes about 27 s), so larger systems are refused.
pub const MAX_DENSE_ORDER: usize = 500;

/// Most characters of a value echoed in an error message (longer values
/// are cut, with their length said).
pub const MAX_ECHO_CHARS: usize = 80;

/// Checks an integer parameter against `lo ..= hi`; the error names the
/// field, the range and the value.
///
/// ```
/// use fullcar_core::limits::check_count;
/// assert!(check_count("controller.horizon", 20, 1, 500).is_ok());
/// let e = check_count("controller.horizon", 2147483648, 1, 500).unwrap_err();
/// assert_eq!(e.to_string(), "controller.horizon must be between 1 and 500, got 2147483648");
/// ```
pub fn check_count(field: &str, value: u64, lo: u64, hi: u64) -> Result<()> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Error::InvalidParameter { field: field.into(), rule: format!("must be between {lo} and {hi}"), value: value.to_string() })
    }
}

/// Checks a duration, width or time constant: finite and at least
/// [`MIN_TIME_S`].
///
/// ```
/// use fullcar_core::limits::check_time;
/// assert!(check_time("road.width_s", 0.1).is_ok());
/// assert_eq!(check_time("road.width_s", 5e-324).unwrap_err().to_string(), "road.width_s must be >= 1e-6 s, got 5e-324");
/// ```
pub fn check_time(field: &str, value_s: f64) -> Result<()> {
    crate::params::Rule::Positive.check(field, value_s)?;
    if value_s < MIN_TIME_S {
        return Err(Error::invalid(field, format!("must be >= {MIN_TIME_S:e} s"), value_s));
    }
    Ok(())
}

/// Checks the dimensions of a dense linear-algebra call against
/// [`MAX_DENSE_ORDER`]; `dims` are `(name, size)` pairs such as `("A", n)`.
///
/// ```
/// use fullcar_core::limits::check_dense_order;
/// assert!(check_dense_order("care", &[("A", 14), ("B", 4)]).is_ok());
/// assert!(check_dense_order("care", &[("A", 3000)]).unwrap_err().to_string().contains("at most 500"));
/// ```
pub fn check_dense_order(what: &str, dims: &[(&str, usize)]) -> Result<()> {
    for &(name, n) in dims {
        if n > MAX_DENSE_ORDER {
            return Err(Error::InvalidParameter {
                field: format!("{what}: {name}"),
                rule: format!("must have at most {MAX_DENSE_ORDER} rows and columns (the dense solvers are O(n^3) and cannot be interrupted)"),
                value: format!("size {n}"),
            });
        }
    }
    Ok(())
}

/// Checks that a result of `bytes` bytes fits [`MAX_RUN_BYTES`] (a dense
/// time or frequency response of many points, computed before it is
/// returned).
///
/// ```
/// use fullcar_core::limits::check_result_bytes;
/// assert!(check_result_bytes("forced_response", 1e6).is_ok());
/// assert!(check_result_bytes("forced_response", 1e12).unwrap_err().to_string().contains("4 GiB"));
/// ```
pub fn check_result_bytes(what: &str, bytes: f64) -> Result<()> {
    if bytes > MAX_RUN_BYTES as f64 {
        return Err(Error::InvalidParameter {
            field: what.into(),
            rule: format!("would return more than {} GiB (fewer points or a smaller system)", MAX_RUN_BYTES >> 30),
            value: format!("{:.1} GiB", bytes / (1u64 << 30) as f64),
        });
    }
    Ok(())
}
