//! The stability region of classic RK4, used to refuse unstable steps.

use num_complex::Complex64;

/// `|R(z)| <= 1` with `R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24`.
pub fn rk4_stable(z: Complex64) -> bool {
    let r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
    r.norm() <= 1.0 + 1e-12
}

/// The largest step for which every eigenvalue `lambda` gives
/// `|R(lambda dt)| <= 1` (eigenvalues with non-negative real part are
/// ignored: no step makes them decay). `None` if no eigenvalue limits it.
///
/// ```
/// use fullcar_core::sim::rk4_largest_stable_dt;
/// use num_complex::Complex64;
/// // Real axis: RK4 is stable for -2.785 <= lambda dt <= 0.
/// let dt = rk4_largest_stable_dt(&[Complex64::new(-100.0, 0.0)]).unwrap();
/// assert!((dt - 0.02785).abs() < 1e-4);
/// ```
pub fn rk4_largest_stable_dt(eigenvalues: &[Complex64]) -> Option<f64> {
    let mut best: Option<f64> = None;
    for &l in eigenvalues {
        if l.re >= 0.0 || l.norm() == 0.0 {
            continue;
        }
        // Scan outward along the ray lambda * h, then bisect the first exit.
        let h_max = 3.0 / l.norm();
        let n = 300;
        let mut lo = 0.0;
        let mut hi = None;
        for i in 1..=n {
            let h = h_max * i as f64 / n as f64;
            if rk4_stable(l * h) {
                lo = h;
            } else {
                hi = Some(h);
                break;
            }
        }
        let h = match hi {
            None => lo,
            Some(mut hi) => {
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if rk4_stable(l * mid) { lo = mid } else { hi = mid }
                }
                lo
            }
        };
        best = Some(best.map_or(h, |b: f64| b.min(h)));
    }
    best
}
