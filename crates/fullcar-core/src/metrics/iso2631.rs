//! ISO 2631-1:1997 frequency weightings (Annex A) and weighted RMS values.

use super::basic::rms;
use super::check_sampled;
use crate::error::Result;
use num_complex::Complex64;
use realfft::RealFftPlanner;
use std::cell::RefCell;
use std::collections::HashMap;
use std::f64::consts::{PI, SQRT_2};
use std::sync::{Arc, Mutex, OnceLock};

/// An ISO 2631-1 frequency weighting.
///
/// ```
/// use fullcar_core::metrics::{weighting, Weighting};
/// assert!((weighting(1.0, Weighting::Wk).norm() - 0.482).abs() < 0.005);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Weighting {
    /// Vertical (z) acceleration, seated, standing or recumbent, for health,
    /// comfort and perception.
    Wk,
    /// Horizontal (x, y) acceleration.
    Wd,
    /// Rotational acceleration (roll, pitch, yaw; rad/s^2) for comfort.
    We,
}

/// Parameters of Table A.2 of ISO 2631-1:1997, Hz (Q dimensionless).
struct Params {
    /// Band-limiting high-pass corner `f1`.
    f1: f64,
    /// Band-limiting low-pass corner `f2`.
    f2: f64,
    /// Acceleration-velocity transition `f3`, `f4`, `Q4`.
    f3: f64,
    f4: f64,
    q4: f64,
    /// Upward step `f5`, `Q5`, `f6`, `Q6` (none for Wd, We).
    step: Option<(f64, f64, f64, f64)>,
}

impl Weighting {
    fn params(self) -> Params {
        match self {
            Weighting::Wk => Params { f1: 0.4, f2: 100.0, f3: 12.5, f4: 12.5, q4: 0.63, step: Some((2.37, 0.91, 3.35, 0.91)) },
            Weighting::Wd => Params { f1: 0.4, f2: 100.0, f3: 2.0, f4: 2.0, q4: 0.63, step: None },
            Weighting::We => Params { f1: 0.4, f2: 100.0, f3: 1.0, f4: 1.0, q4: 0.63, step: None },
        }
    }
}

/// The weighting's frequency response `W(j 2 pi f)` at `f_hz`: the product
/// of the analog transfer functions of ISO 2631-1 Annex A (A.1 to A.4),
///
/// ```text
/// high pass   Hh(s) = 1 / (1 + sqrt2 w1 / s + (w1 / s)^2)
/// low pass    Hl(s) = 1 / (1 + sqrt2 s / w2 + (s / w2)^2)
/// transition  Ht(s) = (1 + s / w3) / (1 + s / (Q4 w4) + (s / w4)^2)
/// upward step Hs(s) = (s^2 + s w5 / Q5 + w5^2) / (s^2 + s w6 / Q6 + w6^2)
/// ```
///
/// with `w_i = 2 pi f_i` and the parameters of Table A.2 (Wk: f1 0.4, f2 100,
/// f3 = f4 = 12.5, Q4 0.63, f5 2.37, Q5 0.91, f6 3.35, Q6 0.91 Hz; Wd: f3 = f4
/// = 2, We: f3 = f4 = 1, no upward step). The upward step goes from
/// `(f5 / f6)^2 = 0.50` at low frequency to 1 at high frequency, which puts
/// Wk at 0.482 at 1 Hz and 1.036 at 8 Hz, as tabulated in the standard.
/// `W(0) = 0`; negative frequencies give the complex conjugate.
///
/// ```
/// use fullcar_core::metrics::{weighting, Weighting};
/// let w = weighting(8.0, Weighting::Wk).norm();
/// assert!((w - 1.036).abs() < 0.01);
/// ```
pub fn weighting(f_hz: f64, w: Weighting) -> Complex64 {
    let p = w.params();
    let s = Complex64::new(0.0, 2.0 * PI * f_hz);
    let one = Complex64::new(1.0, 0.0);
    let (w1, w2, w3, w4) = (2.0 * PI * p.f1, 2.0 * PI * p.f2, 2.0 * PI * p.f3, 2.0 * PI * p.f4);
    let hh = s * s / (s * s + SQRT_2 * w1 * s + w1 * w1);
    let hl = one / (one + SQRT_2 * s / w2 + (s / w2) * (s / w2));
    let ht = (one + s / w3) / (one + s / (p.q4 * w4) + (s / w4) * (s / w4));
    let hs = match p.step {
        Some((f5, q5, f6, q6)) => {
            let (w5, w6) = (2.0 * PI * f5, 2.0 * PI * f6);
            (w5 * w5) / (w6 * w6) * (one + s / (q5 * w5) + (s / w5) * (s / w5))
                / (one + s / (q6 * w6) + (s / w6) * (s / w6))
        }
        None => one,
    };
    hh * hl * ht * hs
}

/// Time the weighting filters need to forget the past: their slowest pole
/// (the 0.4 Hz high pass) decays as `exp(-1.78 t)`, so `e^-21` (1e-9)
/// after 12 s.
const SETTLE_S: f64 = 12.0;

/// Weights `W(k fs / n)` at the bins `k = 0..=n/2` of an `n`-point real FFT
/// (DC and Nyquist bins real: see [`weighted_signal`]), or the spectrum of a
/// short convolution kernel (see [`short_kernel`]).
type Spectrum = Arc<Vec<Complex64>>;

/// Spectra are the same for every signal of a length and rate (all the
/// outputs of a run, all the runs of a sweep): computed once, kept.
fn cached(kind: u8, n: usize, fs_hz: f64, w: Weighting, make: impl FnOnce() -> Result<Vec<Complex64>>) -> Result<Spectrum> {
    const KEEP: usize = 32;
    type Key = (u8, usize, u64, Weighting);
    static CACHE: OnceLock<Mutex<HashMap<Key, Spectrum>>> = OnceLock::new();
    let key = (kind, n, fs_hz.to_bits(), w);
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(v) = cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
        return Ok(v);
    }
    let v: Spectrum = Arc::new(make()?);
    if let Ok(mut c) = cache.lock() {
        if c.len() >= KEEP {
            c.clear();
        }
        c.insert(key, v.clone());
    }
    Ok(v)
}

/// [`weighting`] at the bins of an `n`-point real FFT at `fs_hz`, with the
/// DC and Nyquist bins' imaginary parts dropped (a real signal's spectrum is
/// real there, so only the real part of the weight acts).
fn bin_weights(n: usize, fs_hz: f64, w: Weighting) -> Result<Spectrum> {
    cached(0, n, fs_hz, w, || {
        let df = fs_hz / n as f64;
        let mut v: Vec<Complex64> = (0..=n / 2).map(|k| weighting(k as f64 * df, w)).collect();
        v[0].im = 0.0;
        if let Some(last) = v.last_mut() {
            last.im = 0.0;
        }
        Ok(v)
    })
}

thread_local! {
    /// FFT plans (and their twiddles) reused across calls on this thread.
    static PLANNER: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
}

fn fft_error(e: impl std::fmt::Display) -> crate::error::Error {
    crate::error::Error::Numerical(format!("weighting FFT: {e}"))
}

/// `x <- IFFT(S . FFT(x)) / len(x)` for a real `x` of even length and the
/// half spectrum `s` of the same length.
fn filter_in_place(x: &mut [f64], s: &[Complex64]) -> Result<()> {
    let len = x.len();
    let (forward, inverse) = PLANNER.with(|p| {
        let mut p = p.borrow_mut();
        (p.plan_fft_forward(len), p.plan_fft_inverse(len))
    });
    let mut spectrum = forward.make_output_vec();
    forward.process(x, &mut spectrum).map_err(fft_error)?;
    for (b, wk) in spectrum.iter_mut().zip(s) {
        *b *= wk;
    }
    // The DC and Nyquist bins of the product are real up to rounding.
    spectrum[0].im = 0.0;
    if let Some(last) = spectrum.last_mut() {
        last.im = 0.0;
    }
    inverse.process(&mut spectrum, x).map_err(fft_error)?;
    let scale = 1.0 / len as f64;
    x.iter_mut().for_each(|v| *v *= scale);
    Ok(())
}

/// The spectrum, at `m = (2n - 1).next_power_of_two()` points, of the kernel
/// `g[k] = h[(k - (n - 1)) mod big]`, `k = 0..2n-1`, where `h` is the
/// `big`-periodic impulse response with spectrum [`bin_weights`]`(big)`.
/// Then the first `n` samples of the `big`-point circular filtering of a
/// signal of `n` samples are samples `n-1 .. 2n-1` of its linear
/// convolution with `g`, which an `m`-point FFT computes exactly (`m >=
/// 2n - 1` keeps those samples free of wrap-around).
fn short_kernel(n: usize, big: usize, fs_hz: f64, w: Weighting) -> Result<Spectrum> {
    cached(1, n, fs_hz, w, || {
        let mut h = vec![0.0; big];
        h[0] = 1.0;
        filter_in_place(&mut h, &bin_weights(big, fs_hz, w)?)?;
        let m = (2 * n - 1).next_power_of_two();
        let mut g: Vec<f64> = (0..m).map(|k| if k < 2 * n - 1 { h[(k + big - (n - 1)) % big] } else { 0.0 }).collect();
        let forward = PLANNER.with(|p| p.borrow_mut().plan_fft_forward(m));
        let mut spectrum = forward.make_output_vec();
        forward.process(&mut g, &mut spectrum).map_err(fft_error)?;
        Ok(spectrum)
    })
}

/// The frequency-weighted signal: `signal` (sampled at `fs_hz`) through the
/// analog weighting filter, starting from rest.
///
/// The signal is zero-padded by at least 12 s to a power of two `N` (so
/// that the filter's memory does not wrap around), transformed by a real
/// FFT, multiplied at every bin by the exact analog response [`weighting`]
/// (its conjugate symmetry makes the result real) and transformed back; the
/// result is the first `signal.len()` samples. At the bins this is exact;
/// it is the causal response to a signal that is zero before its first
/// sample, so it has the filter's start-up transient, as a measuring
/// instrument would (for a sine of 0.5 Hz switched on at t = 0, the RMS
/// over 10 s is 5 % below the steady state; the transient is gone after
/// about 5 s). Cutting the analog response at the Nyquist frequency leaves
/// a small ringing before sharp events (about 0.1 % of an impulse
/// response's peak at 500 Hz).
///
/// For a record much shorter than the pad (`2n - 1` rounded up to a power
/// of two below `N`), the same result is computed without transforming the
/// pad: as the linear convolution of the signal with the `2n - 1` samples
/// of the `N`-periodic impulse response that can reach it, by FFTs of that
/// smaller size (the kernel's spectrum is computed once per length and
/// rate). Both ways agree to rounding (tested to 1e-13 of the peak).
/// Errors if `fs_hz` is not finite and > 0 or a sample is not finite.
///
/// ```
/// use fullcar_core::metrics::{weighted_signal, Weighting};
/// let y = weighted_signal(&[0.0, 1.0, 0.0, -1.0], 100.0, Weighting::Wd).unwrap();
/// assert_eq!(y.len(), 4);
/// ```
pub fn weighted_signal(signal: &[f64], fs_hz: f64, w: Weighting) -> Result<Vec<f64>> {
    check_sampled(signal, "fs_hz", fs_hz)?;
    check_fft_len(signal.len(), fs_hz)?;
    let n = signal.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let big = (n + (SETTLE_S * fs_hz).ceil() as usize).next_power_of_two();
    let short = (2 * n - 1).next_power_of_two();
    if n >= 2 && short < big {
        let kernel = short_kernel(n, big, fs_hz, w)?;
        let mut buf = vec![0.0; short];
        buf[..n].copy_from_slice(signal);
        filter_in_place(&mut buf, &kernel)?;
        buf.copy_within(n - 1..2 * n - 1, 0);
        buf.truncate(n);
        return Ok(buf);
    }
    weighted_signal_padded(signal, big, fs_hz, w)
}

/// [`weighted_signal`] by the `big`-point padded FFT.
fn weighted_signal_padded(signal: &[f64], big: usize, fs_hz: f64, w: Weighting) -> Result<Vec<f64>> {
    let mut buf = vec![0.0; big];
    buf[..signal.len()].copy_from_slice(signal);
    filter_in_place(&mut buf, &bin_weights(big, fs_hz, w)?)?;
    buf.truncate(signal.len());
    Ok(buf)
}

/// RMS of [`weighted_signal`]: ISO 2631-1's weighted r.m.s. acceleration
/// `a_w` (m/s^2 for an acceleration in m/s^2; rad/s^2 with [`Weighting::We`]).
///
/// ```
/// use fullcar_core::metrics::{weighted_rms, Weighting};
/// let fs = 1000.0;
/// let a: Vec<f64> = (0..20_000).map(|i| (2.0 * std::f64::consts::PI * 8.0 * i as f64 / fs).sin()).collect();
/// let aw = weighted_rms(&a, fs, Weighting::Wk).unwrap();
/// assert!((aw - 1.036 / 2f64.sqrt()).abs() < 0.01);
/// ```
pub fn weighted_rms(signal: &[f64], fs_hz: f64, w: Weighting) -> Result<f64> {
    Ok(rms(&weighted_signal(signal, fs_hz, w)?))
}

/// Most FFT points of [`weighted_signal`] (samples plus the settling pad):
/// 2^25, 512 MiB of complex buffer. A larger request is an error instead of
/// an allocation that aborts the process.
pub const MAX_WEIGHTING_FFT_LEN: usize = 1 << 25;

/// The FFT length of the padded weighting of `n` samples at `fs_hz`
/// (samples plus the settling pad, rounded up to a power of two).
pub(crate) fn padded_fft_len(n: usize, fs_hz: f64) -> f64 {
    (n as f64 + (SETTLE_S * fs_hz).ceil()).log2().ceil().exp2()
}

/// The rule of [`MAX_WEIGHTING_FFT_LEN`] for `n` samples at `fs_hz`.
pub(crate) fn check_fft_len(n: usize, fs_hz: f64) -> Result<()> {
    let points = n as f64 + (SETTLE_S * fs_hz).ceil();
    if points > MAX_WEIGHTING_FFT_LEN as f64 {
        return Err(crate::error::Error::invalid(
            "fs_hz",
            format!("with {n} samples and the {SETTLE_S} s settling pad needs more than {MAX_WEIGHTING_FFT_LEN} FFT points"),
            fs_hz,
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_convolution_equals_the_padded_fft() {
        for (n, fs, w) in [(2, 1000.0, Weighting::Wk), (1001, 1000.0, Weighting::Wk), (1500, 500.0, Weighting::We), (3000, 1000.0, Weighting::Wd)] {
            // A bump, a step and noise-like content (deterministic).
            let x: Vec<f64> = (0..n)
                .map(|i| {
                    let t = i as f64 / fs;
                    (if (0.1..0.3).contains(&t) { 1.0 - (10.0 * PI * t).cos() } else { 0.0 }) + if i > n / 2 { 0.5 } else { 0.0 }
                        + 0.1 * ((i * 7919 % 104729) as f64 / 104729.0 - 0.5)
                })
                .collect();
            let big = (n + (SETTLE_S * fs).ceil() as usize).next_power_of_two();
            assert!((2 * n - 1).next_power_of_two() < big, "n = {n} must take the short path");
            let fast = weighted_signal(&x, fs, w).unwrap();
            let reference = weighted_signal_padded(&x, big, fs, w).unwrap();
            let peak = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert_eq!(fast.len(), n);
            for (i, (a, b)) in fast.iter().zip(&reference).enumerate() {
                assert!((a - b).abs() <= 1e-13 * peak, "n = {n} sample {i}: {a} vs {b} (peak {peak})");
            }
        }
    }
}
