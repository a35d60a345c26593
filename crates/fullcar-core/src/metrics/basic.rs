//! Amplitude metrics: peak, RMS, vibration dose value, relative improvement.

use super::check_sampled;
use crate::error::Result;

/// Largest absolute value; 0 for an empty signal, NaN if a sample is NaN.
///
/// ```
/// use fullcar_core::metrics::peak_abs;
/// assert_eq!(peak_abs(&[0.1, -0.7, 0.3]), 0.7);
/// ```
pub fn peak_abs(signal: &[f64]) -> f64 {
    // Four independent lanes (vectorised); the maximum is exact, so the
    // value does not depend on the order.
    let (mut peak, mut nan) = ([0.0f64; 4], [false; 4]);
    let mut chunks = signal.chunks_exact(4);
    for c in &mut chunks {
        for l in 0..4 {
            let a = c[l].abs();
            peak[l] = if a > peak[l] { a } else { peak[l] };
            nan[l] |= c[l].is_nan();
        }
    }
    for &x in chunks.remainder() {
        let a = x.abs();
        peak[0] = if a > peak[0] { a } else { peak[0] };
        nan[0] |= x.is_nan();
    }
    if nan.iter().any(|&n| n) {
        return f64::NAN;
    }
    peak.iter().fold(0.0, |m, &p| if p > m { p } else { m })
}

/// `sum f(x_i)` over four interleaved partial sums (vectorised), added at
/// the end in a fixed order.
#[inline]
pub(crate) fn lane_sum(signal: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = signal.chunks_exact(4);
    for c in &mut chunks {
        for l in 0..4 {
            acc[l] += f(c[l]);
        }
    }
    for &x in chunks.remainder() {
        acc[0] += f(x);
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Root mean square `sqrt(mean(x^2))`; 0 for an empty signal.
///
/// ```
/// use fullcar_core::metrics::rms;
/// assert!((rms(&[3.0, -3.0, 3.0, -3.0]) - 3.0).abs() < 1e-15);
/// ```
pub fn rms(signal: &[f64]) -> f64 {
    if signal.is_empty() {
        return 0.0;
    }
    (lane_sum(signal, |x| x * x) / signal.len() as f64).sqrt()
}

/// Fourth-power vibration dose value (ISO 2631-1, 6.3.2),
/// `VDV = (sum x_i^4 dt)^(1/4)`, in m/s^1.75 for an acceleration in m/s^2.
/// Apply it to a frequency-weighted acceleration
/// ([`weighted_signal`](super::weighted_signal)) for the standard's VDV.
///
/// ```
/// use fullcar_core::metrics::vdv;
/// let v = vdv(&[2.0; 1600], 0.01).unwrap(); // 2 m/s^2 for 16 s
/// assert!((v - 2.0 * 16f64.powf(0.25)).abs() < 1e-12);
/// ```
pub fn vdv(signal: &[f64], dt_s: f64) -> Result<f64> {
    check_sampled(signal, "dt_s", dt_s)?;
    Ok((lane_sum(signal, |x| (x * x) * (x * x)) * dt_s).powf(0.25))
}

/// Improvement of `candidate` over `baseline` in percent,
/// `100 (baseline - candidate) / baseline`: positive when the candidate is
/// smaller (better, for a cost such as an RMS acceleration). `None` when the
/// baseline is numerically zero (`|baseline| < 1e-12` in SI units: e.g. roll
/// on a symmetric road is rounding noise of ~1e-16, whose ratios mean
/// nothing) or either value is not finite.
///
/// ```
/// use fullcar_core::metrics::percent_improvement;
/// assert_eq!(percent_improvement(2.0, 1.5), Some(25.0));
/// assert_eq!(percent_improvement(0.0, 1.0), None);
/// assert_eq!(percent_improvement(5.7e-16, 1.7e-16), None);
/// ```
pub fn percent_improvement(baseline: f64, candidate: f64) -> Option<f64> {
    if !(baseline.abs() >= 1e-12) || !baseline.is_finite() || !candidate.is_finite() {
        return None;
    }
    Some(100.0 * (baseline - candidate) / baseline)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive_peak(s: &[f64]) -> f64 {
        s.iter().fold(0.0, |m: f64, &x| if x.is_nan() || m.is_nan() { f64::NAN } else { m.max(x.abs()) })
    }

    #[test]
    fn lane_reductions_match_the_sequential_definitions() {
        for n in 0..14 {
            let s: Vec<f64> = (0..n).map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.3).collect();
            assert_eq!(peak_abs(&s), naive_peak(&s), "n = {n}");
            let sq: f64 = s.iter().map(|x| x * x).sum();
            assert!((lane_sum(&s, |x| x * x) - sq).abs() <= 1e-14 * sq.max(1.0), "n = {n}");
            for pos in 0..n {
                let mut t = s.clone();
                t[pos] = f64::NAN;
                assert!(peak_abs(&t).is_nan(), "NaN at {pos} of {n}");
                t[pos] = f64::NEG_INFINITY;
                assert_eq!(peak_abs(&t), f64::INFINITY);
            }
        }
    }
}
