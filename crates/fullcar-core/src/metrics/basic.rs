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
    signal.iter().fold(0.0, |m: f64, &x| if x.is_nan() || m.is_nan() { f64::NAN } else { m.max(x.abs()) })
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
    (signal.iter().map(|x| x * x).sum::<f64>() / signal.len() as f64).sqrt()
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
    Ok((signal.iter().map(|x| (x * x) * (x * x)).sum::<f64>() * dt_s).powf(0.25))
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
