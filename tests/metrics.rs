//! Signal metrics against signals with known answers, and the ISO 2631-1
//! weightings against the Annex A formulas written out independently here.

use fullcar::metrics::{
    comfort_class, comfort_label, peak_abs, percent_improvement, rise_time_s, rms, settling_time_band_s,
    settling_time_s, vdv, weighted_rms, weighted_signal, weighting, ComfortClass, Weighting,
};
use num_complex::Complex64;
use std::f64::consts::PI;

/// |W(f)| of ISO 2631-1 Annex A, in the polynomial form of the standard
/// (A.1-A.4), for (f1, f2, f3, f4, Q4, optional (f5, Q5, f6, Q6)).
fn annex_a(f: f64, f1: f64, f2: f64, f3: f64, f4: f64, q4: f64, step: Option<(f64, f64, f64, f64)>) -> f64 {
    let p = Complex64::new(0.0, 2.0 * PI * f);
    let w = |x: f64| 2.0 * PI * x;
    let hh = 1.0 / (1.0 + 2f64.sqrt() * w(f1) / p + (w(f1) * w(f1)) / (p * p));
    let hl = 1.0 / (1.0 + 2f64.sqrt() * p / w(f2) + (p * p) / (w(f2) * w(f2)));
    let ht = (1.0 + p / w(f3)) / (1.0 + p / (q4 * w(f4)) + (p * p) / (w(f4) * w(f4)));
    let hs = match step {
        Some((f5, q5, f6, q6)) => {
            (p * p + p * w(f5) / q5 + w(f5) * w(f5)) / (p * p + p * w(f6) / q6 + w(f6) * w(f6))
        }
        None => Complex64::new(1.0, 0.0),
    };
    (hh * hl * ht * hs).norm()
}

fn annex_a_of(f: f64, w: Weighting) -> f64 {
    match w {
        Weighting::Wk => annex_a(f, 0.4, 100.0, 12.5, 12.5, 0.63, Some((2.37, 0.91, 3.35, 0.91))),
        Weighting::Wd => annex_a(f, 0.4, 100.0, 2.0, 2.0, 0.63, None),
        Weighting::We => annex_a(f, 0.4, 100.0, 1.0, 1.0, 0.63, None),
    }
}

fn sine(f: f64, fs: f64, duration_s: f64) -> Vec<f64> {
    (0..(fs * duration_s) as usize).map(|i| (2.0 * PI * f * i as f64 / fs).sin()).collect()
}

/// One-third-octave centre frequencies from 0.5 to 80 Hz.
fn third_octaves() -> Vec<f64> {
    (-3..=19).map(|i| 10f64.powf(i as f64 / 10.0)).filter(|f| (0.49..=81.0).contains(f)).collect()
}

#[test]
fn weighting_magnitudes_match_annex_a_formulas() {
    for w in [Weighting::Wk, Weighting::Wd, Weighting::We] {
        for f in [0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0, 80.0, 250.0] {
            let (got, want) = (weighting(f, w).norm(), annex_a_of(f, w));
            assert!((got - want).abs() <= 1e-12 * want, "{w:?} at {f} Hz: {got} vs {want}");
        }
        assert_eq!(weighting(0.0, w).norm(), 0.0);
        assert!((weighting(-3.0, w) - weighting(3.0, w).conj()).norm() < 1e-15);
    }
}

/// Values of |W| tabulated in ISO 2631-1:1997 (Table 3 for Wk, Table 4 for
/// Wd, factor x 1000 there), at the nominal third-octave frequencies.
#[test]
fn weighting_matches_tabulated_values() {
    let wk = [(0.5, 0.418), (1.0, 0.482), (2.0, 0.531), (4.0, 0.967), (8.0, 1.036), (16.0, 0.768), (31.5, 0.405), (63.0, 0.186)];
    let wd = [(0.5, 0.853), (1.0, 1.011), (2.0, 0.890), (4.0, 0.512), (8.0, 0.253), (16.0, 0.125)];
    for (w, table) in [(Weighting::Wk, &wk[..]), (Weighting::Wd, &wd[..])] {
        for &(f, want) in table {
            let got = weighting(f, w).norm();
            assert!((got / want - 1.0).abs() < 0.01, "{w:?} at {f} Hz: {got:.4} vs table {want}");
        }
    }
}

/// In the steady state (after the 0.4 Hz high pass has forgotten the
/// switch-on, over a whole number of periods) a unit sine gives |W(f)|/sqrt2.
#[test]
fn weighted_sine_steady_state_is_w_over_sqrt2_within_1_percent() {
    let fs = 1000.0;
    let mut worst: f64 = 0.0;
    for w in [Weighting::Wk, Weighting::We, Weighting::Wd] {
        for f in third_octaves().into_iter().chain([0.55, 1.13, 7.7, 33.3, 77.7]) {
            let x = sine(f, fs, 10.0);
            let y = weighted_signal(&x, fs, w).unwrap();
            assert_eq!(y.len(), x.len());
            let periods = (5.0 * f).floor();
            let tail = &y[y.len() - (periods / f * fs).round() as usize..];
            let want = weighting(f, w).norm() / 2f64.sqrt();
            let err = (rms(tail) / want - 1.0).abs();
            worst = worst.max(err);
            assert!(err < 0.01, "{w:?} at {f:.3} Hz: {} vs {want} ({:.2} %)", rms(tail), 100.0 * err);
        }
    }
    println!("worst steady-state error {:.4} %", 100.0 * worst);
}

/// Over a whole record the causal filter's switch-on transient counts; with
/// 100 s it is below 1 % from 0.5 to 80 Hz.
#[test]
fn weighted_rms_of_long_sine_is_w_over_sqrt2_within_1_percent() {
    let fs = 1000.0;
    for w in [Weighting::Wk, Weighting::We] {
        for f in third_octaves() {
            let got = weighted_rms(&sine(f, fs, 100.0), fs, w).unwrap();
            let want = weighting(f, w).norm() / 2f64.sqrt();
            assert!((got / want - 1.0).abs() < 0.01, "{w:?} at {f:.3} Hz: {got} vs {want}");
        }
    }
}

/// The weighting is linear and causal up to the ringing of the band edge
/// (the analog response is cut at the Nyquist frequency): before an impulse
/// the output stays below 0.5 % of its peak (0.13 % at fs = 500 Hz).
#[test]
fn weighted_signal_is_causal_and_linear() {
    let fs = 500.0;
    let mut x = vec![0.0; 2000];
    x[1000] = 1.0;
    let y = weighted_signal(&x, fs, Weighting::Wk).unwrap();
    let before = y[..990].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let after = y[1000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(before < 5e-3 * after, "response before the impulse: {before} vs {after}");
    let y2 = weighted_signal(&x.iter().map(|v| 3.0 * v).collect::<Vec<_>>(), fs, Weighting::Wk).unwrap();
    assert!(y.iter().zip(&y2).all(|(a, b)| (3.0 * a - b).abs() < 1e-12));
    assert!(weighted_signal(&x, 0.0, Weighting::Wk).is_err());
    assert!(weighted_signal(&[0.0, f64::NAN], 100.0, Weighting::Wk).is_err());
    assert!(weighted_signal(&[], 100.0, Weighting::Wk).unwrap().is_empty());
}

fn first_order(tau: f64, dt: f64, duration: f64) -> Vec<f64> {
    (0..(duration / dt) as usize).map(|i| 1.0 - (-(i as f64) * dt / tau).exp()).collect()
}

#[test]
fn first_order_step_rise_and_settling_times() {
    let (tau, dt) = (0.3, 1e-3);
    let x = first_order(tau, dt, 15.0 * tau);
    let rise = rise_time_s(&x, dt).unwrap().unwrap();
    let settle = settling_time_s(&x, dt).unwrap();
    assert!((rise - tau * 9f64.ln()).abs() < 1e-5, "rise {rise} vs {}", tau * 9f64.ln());
    // The final value is the last sample, 1 - e^-15, so the band is shifted by 3e-7.
    assert!((settle - tau * 50f64.ln()).abs() < 1e-4, "settling {settle} vs {}", tau * 50f64.ln());
}

#[test]
fn ramp_rise_and_settling_times() {
    // 0 -> 1 linearly over T = 2 s, then held for 2 s.
    let (dt, t_ramp) = (1e-3, 2.0);
    let x: Vec<f64> = (0..4000).map(|i| (i as f64 * dt / t_ramp).min(1.0)).collect();
    assert!((rise_time_s(&x, dt).unwrap().unwrap() - 0.8 * t_ramp).abs() < 1e-9);
    assert!((settling_time_s(&x, dt).unwrap() - 0.98 * t_ramp).abs() < 1e-9);
}

#[test]
fn decaying_sine_settling_time() {
    // x = e^-at sin(wt): returns to zero; the 2 % band is 0.02 of the first peak.
    let (a, w, dt) = (1.5, 2.0 * PI * 2.0, 1e-4);
    let x: Vec<f64> = (0..60_000).map(|i| { let t = i as f64 * dt; (-a * t).exp() * (w * t).sin() }).collect();
    let got = settling_time_s(&x, dt).unwrap();
    // Reference: the last time |x| exceeds the band on a 10x finer grid.
    let band = 0.02 * peak_abs(&x);
    let fine = (0..600_000).map(|i| i as f64 * dt / 10.0).filter(|t| ((-a * t).exp() * (w * t).sin()).abs() > band).last().unwrap();
    assert!((got - fine).abs() < 2e-5, "settling {got} vs {fine}");
    // And it lies within half a period before the envelope enters the band.
    let envelope = -band.ln() / a;
    assert!(got <= envelope && got > envelope - PI / w, "settling {got}, envelope {envelope}");
}

#[test]
fn pulse_rise_time_uses_the_peak() {
    // Half sine pulse of length T = 1 s, then zeros (returns to zero).
    let dt = 1e-4;
    let x: Vec<f64> = (0..30_000).map(|i| { let t = i as f64 * dt; if t < 1.0 { -(PI * t).sin() } else { 0.0 } }).collect();
    let want = (0.9f64.asin() - 0.1f64.asin()) / PI;
    let got = rise_time_s(&x, dt).unwrap().unwrap();
    assert!((got - want).abs() < 1e-5, "rise {got} vs {want}");
    assert_eq!(rise_time_s(&[0.0; 10], dt).unwrap(), None);
    assert_eq!(settling_time_s(&[0.0; 10], dt).unwrap(), 0.0);
    assert!(rise_time_s(&x, -1.0).is_err());
}

#[test]
fn settling_band_reports_never_settled() {
    let x = [0.0, 0.5, 0.9, 1.2, 1.0, 1.05];
    assert_eq!(settling_time_band_s(&x, 0.1, 1.0, 0.01).unwrap(), None);
    let s = settling_time_band_s(&x, 0.1, 1.0, 0.1).unwrap().unwrap();
    // Deviation 0.2 at sample 3, 0 at sample 4: crosses 0.1 half way.
    assert!((s - 0.35).abs() < 1e-12);
}

#[test]
fn amplitude_metrics() {
    let x = sine(3.0, 1000.0, 2.0);
    assert!((rms(&x.iter().map(|v| 2.5 * v).collect::<Vec<_>>()) - 2.5 / 2f64.sqrt()).abs() < 1e-9);
    // VDV of a constant a over T: a T^(1/4).
    let v = vdv(&[0.8; 50_000], 1e-3).unwrap();
    assert!((v - 0.8 * 50f64.powf(0.25)).abs() < 1e-12);
    assert!(vdv(&[1.0], 0.0).is_err());
    let pulse: Vec<f64> = (0..100).map(|i| if (40..60).contains(&i) { -0.3 * (1.0 - ((i - 50) as f64 / 10.0).powi(2)) } else { 0.0 }).collect();
    assert!((peak_abs(&pulse) - 0.3).abs() < 1e-15);
    assert_eq!(peak_abs(&[]), 0.0);
    assert!(peak_abs(&[1.0, f64::NAN]).is_nan());
    assert_eq!(rms(&[]), 0.0);
}

#[test]
fn percent_improvement_is_relative_to_baseline() {
    assert_eq!(percent_improvement(4.0, 3.0), Some(25.0));
    assert_eq!(percent_improvement(4.0, 5.0), Some(-25.0));
    assert_eq!(percent_improvement(0.0, 0.0), None);
    // Rounding noise (roll on a symmetric road) gives no percentage.
    assert_eq!(percent_improvement(5.7e-16, 1.7e-16), None);
    assert_eq!(percent_improvement(-2e-12, -1e-12), Some(50.0));
    assert_eq!(percent_improvement(f64::NAN, 1.0), None);
}

#[test]
fn comfort_classes_follow_annex_c() {
    use ComfortClass::*;
    let cases: [(f64, &[ComfortClass]); 9] = [
        (0.0, &[NotUncomfortable]),
        (0.314, &[NotUncomfortable]),
        (0.315, &[ALittleUncomfortable]),
        (0.55, &[ALittleUncomfortable, FairlyUncomfortable]),
        (0.7, &[FairlyUncomfortable]),
        (0.9, &[FairlyUncomfortable, Uncomfortable]),
        (1.4, &[Uncomfortable, VeryUncomfortable]),
        (2.2, &[VeryUncomfortable, ExtremelyUncomfortable]),
        (3.0, &[ExtremelyUncomfortable]),
    ];
    for (a, want) in cases {
        assert_eq!(comfort_class(a).unwrap(), want, "a_w = {a}");
    }
    assert_eq!(comfort_label(1.4).unwrap(), "uncomfortable / very uncomfortable");
    assert_eq!(comfort_class(-0.1).unwrap_err().to_string(), "a_w_mps2 must be finite and >= 0, got -0.1");
}
