//! Response timing: settling time and rise time.
//!
//! Sample `i` is at time `i dt_s`; crossings are located by linear
//! interpolation between samples.

use super::basic::peak_abs;
use super::check_sampled;
use crate::error::{Error, Result};

/// Time after which `signal` stays within `final_value +- tolerance`.
///
/// `Some(0.0)` if it is always inside; `None` if the last sample is outside
/// (the signal did not settle within the record). Otherwise the time at
/// which the deviation `|x - final_value|` last crosses `tolerance`, by
/// linear interpolation between the last sample outside and the next one.
///
/// ```
/// use fullcar_core::metrics::settling_time_band_s;
/// let x = [1.0, 0.6, 0.2, 0.0, 0.0];
/// assert_eq!(settling_time_band_s(&x, 0.1, 0.0, 0.1).unwrap(), Some(0.25));
/// assert_eq!(settling_time_band_s(&x, 0.1, 1.0, 0.1).unwrap(), None);
/// ```
pub fn settling_time_band_s(signal: &[f64], dt_s: f64, final_value: f64, tolerance: f64) -> Result<Option<f64>> {
    check_sampled(signal, "dt_s", dt_s)?;
    if !final_value.is_finite() {
        return Err(Error::invalid("final_value", "must be finite", final_value));
    }
    if !tolerance.is_finite() || tolerance < 0.0 {
        return Err(Error::invalid("tolerance", "must be finite and >= 0", tolerance));
    }
    let dev = |i: usize| (signal[i] - final_value).abs();
    let Some(k) = (0..signal.len()).rev().find(|&i| dev(i) > tolerance) else {
        return Ok(Some(0.0));
    };
    if k + 1 == signal.len() {
        return Ok(None);
    }
    let (a, b) = (dev(k), dev(k + 1));
    Ok(Some((k as f64 + (a - tolerance) / (a - b)) * dt_s))
}

/// Settling time, s: the time after which the signal stays within a band
/// of +-2 % of its peak absolute value ([`peak_abs`]) around its final value
/// (the last sample). See [`settling_time_band_s`] for the interpolation.
///
/// Returns 0 if the signal is always inside the band (also for an all-zero
/// or empty signal). Since the final value is the last sample, the record's
/// end is always inside: a signal still moving at the end gives a time
/// within the last sampling interval or two, `(n - 1) dt_s` at most. Use
/// [`settling_time_band_s`] with a known final value to detect that it
/// never settled.
///
/// A first-order step response `1 - exp(-t / tau)` settles at `tau ln 50`.
///
/// ```
/// use fullcar_core::metrics::settling_time_s;
/// let dt = 1e-3;
/// let x: Vec<f64> = (0..20_000).map(|i| 1.0 - (-(i as f64) * dt / 0.5).exp()).collect();
/// assert!((settling_time_s(&x, dt).unwrap() - 0.5 * 50f64.ln()).abs() < 1e-3);
/// ```
pub fn settling_time_s(signal: &[f64], dt_s: f64) -> Result<f64> {
    let Some(&last) = signal.last() else {
        return Ok(0.0);
    };
    let band = 0.02 * peak_abs(signal);
    Ok(settling_time_band_s(signal, dt_s, last, band)?.unwrap_or((signal.len() - 1) as f64 * dt_s))
}

/// Rise time, s: from the first crossing of 10 % to the first crossing of
/// 90 % of a reference excursion, all measured from the first sample `x0`.
///
/// The reference is the final excursion `x_last - x0` (a step response),
/// unless it is smaller than 10 % of the largest excursion `max |x - x0|`:
/// then the signal is taken as a pulse that returns to its start (a bump
/// response) and the reference is the largest excursion, with its sign.
/// `None` if the signal never leaves `x0` (or is empty).
///
/// A first-order step response rises in `tau ln 9`; a pulse
/// `sin(pi t / T)` on `[0, T]` in `T (asin 0.9 - asin 0.1) / pi`.
///
/// ```
/// use fullcar_core::metrics::rise_time_s;
/// let dt = 1e-3;
/// let x: Vec<f64> = (0..20_000).map(|i| 1.0 - (-(i as f64) * dt / 0.5).exp()).collect();
/// assert!((rise_time_s(&x, dt).unwrap().unwrap() - 0.5 * 9f64.ln()).abs() < 1e-5);
/// ```
pub fn rise_time_s(signal: &[f64], dt_s: f64) -> Result<Option<f64>> {
    check_sampled(signal, "dt_s", dt_s)?;
    let (Some(&x0), Some(&last)) = (signal.first(), signal.last()) else {
        return Ok(None);
    };
    // The largest excursion with its sign: the first sample of the largest
    // |x - x0| (the extremes found in four vectorised lanes).
    let (mut hi4, mut lo4) = ([x0; 4], [x0; 4]);
    let mut chunks = signal.chunks_exact(4);
    for c in &mut chunks {
        for l in 0..4 {
            hi4[l] = if c[l] > hi4[l] { c[l] } else { hi4[l] };
            lo4[l] = if c[l] < lo4[l] { c[l] } else { lo4[l] };
        }
    }
    for &x in chunks.remainder() {
        hi4[0] = if x > hi4[0] { x } else { hi4[0] };
        lo4[0] = if x < lo4[0] { x } else { lo4[0] };
    }
    let hi = hi4.iter().fold(x0, |m, &v| if v > m { v } else { m });
    let lo = lo4.iter().fold(x0, |m, &v| if v < m { v } else { m });
    let peak = if hi - x0 > x0 - lo {
        hi - x0
    } else if x0 - lo > hi - x0 {
        lo - x0
    } else {
        // A tie: the excursion met first, as a scan would report it.
        signal.iter().map(|x| x - x0).find(|e| e.abs() == hi - x0).unwrap_or(0.0)
    };
    let reference = if (last - x0).abs() >= 0.1 * peak.abs() { last - x0 } else { peak };
    if reference == 0.0 {
        return Ok(None);
    }
    // Excursions in the direction of the reference, as fractions of it.
    let frac = |i: usize| (signal[i] - x0) / reference;
    // `frac(i) >= level` without a division per sample.
    let reached = |i: usize, bound: f64| if reference > 0.0 { signal[i] - x0 >= bound } else { signal[i] - x0 <= bound };
    let crossing = |level: f64| -> Option<f64> {
        let bound = level * reference;
        let i = (0..signal.len()).find(|&i| reached(i, bound))?;
        if i == 0 {
            return Some(0.0);
        }
        let (a, b) = (frac(i - 1), frac(i));
        Some((i - 1) as f64 + (level - a) / (b - a))
    };
    match (crossing(0.1), crossing(0.9)) {
        (Some(t10), Some(t90)) => Ok(Some((t90 - t10) * dt_s)),
        _ => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rise time as first defined: a scan for the signed largest
    /// excursion and a division per sample.
    fn naive_rise(signal: &[f64], dt: f64) -> Option<f64> {
        let (x0, last) = (signal[0], *signal.last()?);
        let peak = signal.iter().map(|x| x - x0).fold(0.0f64, |m, e| if e.abs() > m.abs() { e } else { m });
        let reference = if (last - x0).abs() >= 0.1 * peak.abs() { last - x0 } else { peak };
        if reference == 0.0 {
            return None;
        }
        let frac = |i: usize| (signal[i] - x0) / reference;
        let crossing = |level: f64| {
            let i = (0..signal.len()).find(|&i| frac(i) >= level)?;
            if i == 0 {
                return Some(0.0);
            }
            Some((i - 1) as f64 + (level - frac(i - 1)) / (frac(i) - frac(i - 1)))
        };
        Some((crossing(0.9)? - crossing(0.1)?) * dt)
    }

    #[test]
    fn rise_time_matches_its_first_definition() {
        let cases: Vec<Vec<f64>> = vec![
            vec![0.0, 1.0, -1.0, 0.0],
            vec![0.0, -1.0, 1.0, 0.0],
            vec![0.5, 0.5, 0.5],
            vec![0.0, 0.3, 0.8, 1.0, 1.0],
            (0..103).map(|i| -(i as f64 * 0.05).sin() * (1.0 - i as f64 / 103.0)).collect(),
            (0..57).map(|i| 2.0 - (-(i as f64) / 9.0).exp()).collect(),
        ];
        for s in cases {
            let (got, want) = (rise_time_s(&s, 0.01).unwrap(), naive_rise(&s, 0.01));
            match (got, want) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-12, "{s:?}: {a} vs {b}"),
                (a, b) => assert_eq!(a, b, "{s:?}"),
            }
        }
    }
}
