//! Lyapunov equations by the Bartels-Stewart method on the complex Schur form.
//!
//! * [`lyap`] solves the continuous equation `A X + X A' + Q = 0`,
//! * [`dlyap`] solves the discrete (Stein) equation `A X A' - X + Q = 0`,
//!
//! (python-control conventions). With `A = U T U^H` ([`complex_schur`]) and
//! `Y = U^H X U`, `C = U^H Q U` the equations become triangular,
//! `T Y + Y T^H = -C` resp. `T Y T^H - Y = -C`, and are solved column by
//! column from the last one. The solution is real and symmetric for real
//! symmetric `Q`; the result is symmetrised.
//!
//! The continuous equation is singular when two eigenvalues of `A` satisfy
//! `lambda_i + lambda_j = 0`, the discrete one when `lambda_i lambda_j = 1`;
//! both are reported as [`Error::NoSolution`] naming the eigenvalues.
//!
//! ```
//! use faer::mat;
//! use fullcar_core::lti::lyap;
//!
//! let a = mat![[-1.0, 0.0], [0.0, -2.0]];
//! let q = mat![[2.0, 0.0], [0.0, 4.0]];
//! let s = lyap(a.as_ref(), q.as_ref()).unwrap();
//! assert!((s.x[(0, 0)] - 1.0).abs() < 1e-14 && (s.x[(1, 1)] - 1.0).abs() < 1e-14);
//! assert!(s.residual < 1e-14);
//! ```

use crate::error::{Error, Result};
use crate::lti::check;
use crate::lti::schur::{complex_schur, fmt_mode, to_complex};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Solution of a Lyapunov equation.
#[derive(Debug, Clone)]
pub struct LyapSolution {
    /// The symmetric solution `X`.
    pub x: Mat<f64>,
    /// Relative residual: `||A X + X A' + Q||_F / (2 ||A||_F ||X||_F + ||Q||_F)`
    /// for [`lyap`], `||A X A' - X + Q||_F / ((||A||_F^2 + 1) ||X||_F + ||Q||_F)`
    /// for [`dlyap`] (0 when the denominator is 0).
    pub residual: f64,
}

/// Which equation is solved.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Continuous,
    Discrete,
}

/// Tolerance (relative) below which a pivot of the triangular recurrence is
/// treated as zero, i.e. the equation as singular.
const SINGULAR_TOL: f64 = 1e3 * f64::EPSILON;

/// Solves `A X + X A' + Q = 0` for symmetric `Q`.
///
/// Errors: [`Error::Dimension`] (shapes), [`Error::NonFinite`],
/// [`Error::NotDefinite`] (`Q` not symmetric), [`Error::NoSolution`]
/// (`lambda_i + lambda_j ~ 0` for eigenvalues of `A`, or residual too large).
pub fn lyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<LyapSolution> {
    solve(a, q, Kind::Continuous)
}

/// Solves `A X A' - X + Q = 0` for symmetric `Q`.
///
/// Errors as [`lyap`], singular when `lambda_i lambda_j ~ 1`.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::dlyap;
///
/// let a = mat![[0.5]];
/// let q = mat![[0.75]];
/// let s = dlyap(a.as_ref(), q.as_ref()).unwrap(); // x = q / (1 - a^2) = 1
/// assert!((s.x[(0, 0)] - 1.0).abs() < 1e-14);
/// ```
pub fn dlyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<LyapSolution> {
    solve(a, q, Kind::Discrete)
}

fn solve(a: MatRef<'_, f64>, q: MatRef<'_, f64>, kind: Kind) -> Result<LyapSolution> {
    let n = check::square("A", a)?;
    check::shape("Q", q, n, n)?;
    check::finite("A", a)?;
    check::finite("Q", q)?;
    check::symmetric("Q", q, 1e-10)?;
    let schur = complex_schur(a)?;
    let (t, u) = (&schur.t, &schur.z);
    let c = u.adjoint() * to_complex(q) * u;
    let y = triangular_solve(t.as_ref(), c.as_ref(), kind, a.norm_l2())?;
    let xc = u * &y * u.adjoint();
    let x = check::symmetrize(Mat::from_fn(n, n, |i, j| xc[(i, j)].re).as_ref());
    let residual = residual(a, q, x.as_ref(), kind);
    if residual.is_nan() || residual > 1e-8 {
        return Err(Error::NoSolution(format!(
            "the {} Lyapunov equation is numerically singular (relative residual {residual:e})",
            if kind == Kind::Continuous { "continuous" } else { "discrete" }
        )));
    }
    Ok(LyapSolution { x, residual })
}

/// Solves `T Y + Y T^H = -C` (continuous) or `T Y T^H - Y = -C` (discrete)
/// for upper triangular `T`. Column `j` satisfies
/// `(alpha T + beta I) y_j = rhs_j` with `d = conj(t_jj)` and
/// continuous: `alpha = 1, beta = d, rhs = -c_j - s`,
/// discrete: `alpha = d, beta = -1, rhs = -c_j - T s`,
/// where `s = sum_{k > j} conj(t_jk) y_k`.
fn triangular_solve(
    t: MatRef<'_, Complex64>,
    c: MatRef<'_, Complex64>,
    kind: Kind,
    norm_a: f64,
) -> Result<Mat<Complex64>> {
    let n = t.nrows();
    let one = Complex64::new(1.0, 0.0);
    let scale = match kind {
        Kind::Continuous => 2.0 * norm_a,
        Kind::Discrete => 1.0 + norm_a * norm_a,
    };
    let mut y = Mat::<Complex64>::zeros(n, n);
    for j in (0..n).rev() {
        let d = t[(j, j)].conj();
        let mut s = vec![Complex64::new(0.0, 0.0); n];
        for k in j + 1..n {
            let w = t[(j, k)].conj();
            for (i, si) in s.iter_mut().enumerate() {
                *si += w * y[(i, k)];
            }
        }
        let (alpha, beta) = match kind {
            Kind::Continuous => (one, d),
            Kind::Discrete => {
                s = (0..n).map(|i| (i..n).map(|k| t[(i, k)] * s[k]).sum()).collect();
                (d, -one)
            }
        };
        for i in (0..n).rev() {
            let mut r = -c[(i, j)] - s[i];
            for k in i + 1..n {
                r -= alpha * t[(i, k)] * y[(k, j)];
            }
            let pivot = alpha * t[(i, i)] + beta;
            if pivot.norm().is_nan() || pivot.norm() <= SINGULAR_TOL * scale {
                return Err(singular(t[(i, i)], d, kind));
            }
            y[(i, j)] = r / pivot;
        }
    }
    Ok(y)
}

fn singular(li: Complex64, lj: Complex64, kind: Kind) -> Error {
    let (eq, rel) = match kind {
        Kind::Continuous => ("A X + X A' + Q = 0", "lambda_i + lambda_j ~ 0"),
        Kind::Discrete => ("A X A' - X + Q = 0", "lambda_i * lambda_j ~ 1"),
    };
    Error::NoSolution(format!(
        "the Lyapunov equation {eq} is singular: eigenvalues {} and {} of A satisfy {rel}",
        fmt_mode(li),
        fmt_mode(lj)
    ))
}

/// The relative residual documented on [`LyapSolution::residual`].
fn residual(a: MatRef<'_, f64>, q: MatRef<'_, f64>, x: MatRef<'_, f64>, kind: Kind) -> f64 {
    let (na, nx, nq) = (a.norm_l2(), x.norm_l2(), q.norm_l2());
    let (r, den) = match kind {
        Kind::Continuous => (a * x + x * a.transpose() + q, 2.0 * na * nx + nq),
        Kind::Discrete => (a * x * a.transpose() - x + q, (na * na + 1.0) * nx + nq),
    };
    let num = r.norm_l2();
    if den > 0.0 { num / den } else { num }
}
