//! Frequency response `G(j w) = C (j w I - A)^-1 B + D`.

use super::dense::{continuous, to_complex, validate};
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
    let singular = || Error::NoSolution(format!("s = {s} is a pole of the system (sI - A is singular)"));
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
/// per frequency. One complex LU of `j w I - A` per frequency.
///
/// Errors: a non-finite frequency ([`Error::NonFinite`]), a discrete-time
/// system ([`Error::InvalidParameter`]), `j w` a pole of the system (the
/// smallest LU pivot below `16 n eps ||j w I - A||_1`, [`Error::NoSolution`]).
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
    continuous(sys)?;
    validate(sys)?;
    if let Some(k) = omega_rad_s.iter().position(|w| !w.is_finite()) {
        return Err(Error::NonFinite(format!("omega_rad_s[{k}]")));
    }
    omega_rad_s.iter().map(|&w| eval_tf(sys, Complex64::new(0.0, w))).collect()
}
