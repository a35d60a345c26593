//! Frequency response `G(j w) = C (j w I - A)^-1 B + D` (continuous time),
//! `G(exp(j w dt))` (discrete time).

use super::dense::{to_complex, validate};
use super::StateSpace;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

/// The transfer matrix at one complex point `s`, `C (s I - A)^-1 B + D`.
///
/// `(s I - A)` is factored by complex LU with partial pivoting; it counts as
/// singular (`s` is a pole, [`Error::NoSolution`]) when the smallest pivot
/// is below `16 n eps ||s I - A||_1` or the result is not finite.
pub(crate) fn eval_tf(sys: &StateSpace, s: Complex64) -> Result<Mat<Complex64>> {
    let n = sys.nx();
    let mut g = to_complex(sys.d.as_ref());
    if n == 0 {
        return Ok(g);
    }
    let m = Mat::from_fn(n, n, |i, j| {
        let v = Complex64::new(-sys.a[(i, j)], 0.0);
        if i == j { v + s } else { v }
    });
    let norm = (0..n).map(|j| (0..n).map(|i| m[(i, j)].norm()).sum::<f64>()).fold(0.0, f64::max);
    let lu = m.partial_piv_lu();
    let u = lu.U();
    let pivot = (0..n).map(|i| u[(i, i)].norm()).fold(f64::INFINITY, f64::min);
    let singular = || match sys.dt_s {
        None => Error::NoSolution(format!("s = {s} is a pole of the system (sI - A is singular)")),
        Some(_) => Error::NoSolution(format!("z = {s} is a pole of the system (zI - A is singular)")),
    };
    if pivot <= 16.0 * n as f64 * f64::EPSILON * norm {
        return Err(singular());
    }
    let x = lu.solve(to_complex(sys.b.as_ref()));
    g += to_complex(sys.c.as_ref()) * &x;
    if (0..g.ncols()).any(|j| (0..g.nrows()).any(|i| !(g[(i, j)].re.is_finite() && g[(i, j)].im.is_finite()))) {
        return Err(singular());
    }
    Ok(g)
}

/// The frequency response at each angular frequency `omega_rad_s[k]`
/// (rad/s): `G(j w) = C (j w I - A)^-1 B + D`, an `ny x nu` complex matrix
/// per frequency. One complex LU of `j w I - A` per frequency. A
/// discrete-time system (`dt_s = Some(dt)`) is evaluated on the unit
/// circle, `G(z) = C (z I - A)^-1 B + D` at `z = exp(j w dt)`
/// (python-control's `frequency_response`; frequencies above the Nyquist
/// frequency `pi / dt` alias, as there).
///
/// Errors: a non-finite frequency ([`Error::NonFinite`]), `j w` (or `z`) a
/// pole of the system (the smallest LU pivot below `16 n eps ||s I - A||_1`,
/// [`Error::NoSolution`]).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{freqresp, StateSpace};
/// // G(s) = 1 / (s + 1): G(j) = (1 - j) / 2
/// let sys = StateSpace::new(mat![[-1.0]], mat![[1.0]], mat![[1.0]], mat![[0.0]]).unwrap();
/// let g = freqresp(&sys, &[1.0]).unwrap();
/// assert!((g[0][(0, 0)].re - 0.5).abs() < 1e-15 && (g[0][(0, 0)].im + 0.5).abs() < 1e-15);
/// ```
pub fn freqresp(sys: &StateSpace, omega_rad_s: &[f64]) -> Result<Vec<Mat<Complex64>>> {
    validate(sys)?;
    if let Some(k) = omega_rad_s.iter().position(|w| !w.is_finite()) {
        return Err(Error::NonFinite(format!("omega_rad_s[{k}]")));
    }
    match sys.dt_s {
        None => omega_rad_s.iter().map(|&w| eval_tf(sys, Complex64::new(0.0, w))).collect(),
        Some(dt) => omega_rad_s.iter().map(|&w| eval_tf(sys, Complex64::from_polar(1.0, w * dt))).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    /// `G(z) = b / (z - a)` on the unit circle against the closed form at
    /// `z = exp(j w dt)`: DC gain `b / (1 - a)`, and a second-order
    /// diagonal system summed by hand (the continuous `j w` used for a
    /// discrete system gave -0.105 for a DC gain of 1).
    #[test]
    fn discrete_response_is_on_the_unit_circle() {
        let dt = 0.1_f64;
        let a = (-dt).exp();
        let sys = StateSpace::new(mat![[a]], mat![[1.0 - a]], mat![[1.0]], mat![[0.0]]).unwrap().with_sample_time(Some(dt)).unwrap();
        let g = freqresp(&sys, &[0.0]).unwrap();
        assert!((g[0][(0, 0)] - Complex64::new(1.0, 0.0)).norm() < 1e-14, "{:?}", g[0][(0, 0)]);
        let sys2 = StateSpace::new(mat![[0.9, 0.0], [0.0, -0.5]], mat![[1.0], [2.0]], mat![[1.0, 3.0]], mat![[0.25]])
            .unwrap()
            .with_sample_time(Some(dt))
            .unwrap();
        for w in [0.0, 0.5, 7.0, 31.0] {
            let z = Complex64::new(0.0, w * dt).exp();
            let want = 1.0 / (z - 0.9) + 6.0 / (z + 0.5) + 0.25;
            let got = freqresp(&sys2, &[w]).unwrap()[0][(0, 0)];
            assert!((got - want).norm() < 1e-13 * want.norm(), "w = {w}: {got} vs {want}");
        }
        // z = 1 is a pole of an integrator: named as z
        let int = StateSpace::new(mat![[1.0]], mat![[1.0]], mat![[1.0]], mat![[0.0]]).unwrap().with_sample_time(Some(dt)).unwrap();
        let err = freqresp(&int, &[0.0]).unwrap_err();
        assert!(err.to_string().contains("z = "), "{err}");
    }
}
