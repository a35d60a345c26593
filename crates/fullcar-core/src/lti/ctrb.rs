//! Controllability and observability: Kalman matrices, numerical rank and
//! the Popov-Belevitch-Hautus (PBH) eigenvalue tests.

use super::check;
use super::dense::{eigenvalues, singular_values, to_complex};
use crate::error::Result;
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Default relative tolerance of the PBH tests, `sqrt(eps)`.
pub const PBH_DEFAULT_TOL: f64 = 1.4901161193847656e-8;

fn check_pair(a: MatRef<'_, f64>, b: MatRef<'_, f64>, bname: &str) -> Result<usize> {
    let n = check::square("A", a)?;
    check::shape(bname, b, n, b.ncols())?;
    check::finite("A", a)?;
    check::finite(bname, b)?;
    Ok(n)
}

/// The controllability matrix `[B, A B, ..., A^(n-1) B]` (`n x n m`),
/// python-control's `ctrb`. Errors: shapes ([`crate::Error::Dimension`]),
/// non-finite entries ([`crate::Error::NonFinite`]).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::ctrb;
/// let c = ctrb(mat![[0.0, 1.0], [-2.0, -3.0]].as_ref(), mat![[0.0], [1.0]].as_ref()).unwrap();
/// assert_eq!((c[(0, 1)], c[(1, 1)]), (1.0, -3.0));
/// ```
pub fn ctrb(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = check_pair(a, b, "B")?;
    let mut out = Mat::<f64>::zeros(n, 0);
    let mut blk = b.to_owned();
    for _ in 0..n {
        out = faer::concat![[out, blk]];
        blk = a * &blk;
    }
    Ok(out)
}

/// The observability matrix `[C; C A; ...; C A^(n-1)]` (`n p x n`),
/// python-control's `obsv` (the transpose of `ctrb(A', C')`).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::obsv;
/// let o = obsv(mat![[0.0, 1.0], [-2.0, -3.0]].as_ref(), mat![[1.0, 0.0]].as_ref()).unwrap();
/// assert_eq!((o[(1, 0)], o[(1, 1)]), (0.0, 1.0));
/// ```
pub fn obsv(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<Mat<f64>> {
    check::square("A", a)?;
    check::shape("C", c, c.nrows(), a.nrows())?;
    Ok(ctrb(a.transpose(), c.transpose())?.transpose().to_owned())
}

/// Numerical rank by SVD: the number of singular values `> tol_used`, where
/// `tol_used = tol` if given, else `max(rows, cols) * eps * sigma_max`
/// (the NumPy / MATLAB `rank` default). Returns `(rank, tol_used)`.
/// Errors: non-finite entries, an SVD that does not converge.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::numerical_rank;
/// let (r, _) = numerical_rank(mat![[1.0, 2.0], [2.0, 4.0]].as_ref(), None).unwrap();
/// assert_eq!(r, 1);
/// ```
pub fn numerical_rank(m: MatRef<'_, f64>, tol: Option<f64>) -> Result<(usize, f64)> {
    check::finite("M", m)?;
    let s = singular_values("M", m)?;
    let smax = s.first().copied().unwrap_or(0.0);
    let tol_used = tol.unwrap_or(m.nrows().max(m.ncols()) as f64 * f64::EPSILON * smax);
    Ok((s.iter().filter(|&&x| x > tol_used).count(), tol_used))
}

/// PBH test of the pair `(A, B)`: the eigenvalues `lambda` of `A` for which
/// `sigma_min([A - lambda I, B]) <= tol * ||[A, B]||_2`, i.e. that have an
/// uncontrollable direction. `tol` defaults to [`PBH_DEFAULT_TOL`]
/// (`sqrt(eps)`, loose enough for eigenvalues computed to `eps ||A||`).
///
/// Every eigenvalue is tested as computed, so a complex pair is reported as
/// both members and a repeated eigenvalue once per occurrence (the PBH test
/// says which eigenvalues are affected, not how many uncontrollable states
/// there are; [`crate::lti::minreal`] gives the count).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::uncontrollable_modes;
/// // the second state (pole -2) is not reached by the input
/// let m = uncontrollable_modes(mat![[-1.0, 0.0], [0.0, -2.0]].as_ref(), mat![[1.0], [0.0]].as_ref(), None).unwrap();
/// assert_eq!(m.len(), 1);
/// assert!((m[0].re + 2.0).abs() < 1e-12);
/// ```
pub fn uncontrollable_modes(a: MatRef<'_, f64>, b: MatRef<'_, f64>, tol: Option<f64>) -> Result<Vec<Complex64>> {
    let n = check_pair(a, b, "B")?;
    let tol = tol.unwrap_or(PBH_DEFAULT_TOL);
    let ab = faer::concat![[a, b]];
    let scale = singular_values("[A, B]", ab.as_ref())?.first().copied().unwrap_or(0.0);
    let mut abc = to_complex(ab.as_ref());
    let mut out = Vec::new();
    for lambda in eigenvalues("A", a)? {
        for i in 0..n {
            abc[(i, i)] = Complex64::new(a[(i, i)], 0.0) - lambda;
        }
        let s = singular_values("[A - lambda I, B]", abc.as_ref())?;
        if s.last().copied().unwrap_or(0.0) <= tol * scale {
            out.push(lambda);
        }
    }
    Ok(out)
}

/// PBH test of the pair `(A, C)`: the eigenvalues of `A` with an
/// unobservable direction (the uncontrollable modes of `(A', C')`); same
/// conventions and tolerance as [`uncontrollable_modes`].
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::unobservable_modes;
/// let m = unobservable_modes(mat![[-1.0, 0.0], [0.0, -2.0]].as_ref(), mat![[0.0, 1.0]].as_ref(), None).unwrap();
/// assert!(m.len() == 1 && (m[0].re + 1.0).abs() < 1e-12);
/// ```
pub fn unobservable_modes(a: MatRef<'_, f64>, c: MatRef<'_, f64>, tol: Option<f64>) -> Result<Vec<Complex64>> {
    check::square("A", a)?;
    check::shape("C", c, c.nrows(), a.nrows())?;
    uncontrollable_modes(a.transpose(), c.transpose(), tol)
}

/// Continuous-time stabilisability: every uncontrollable mode (PBH, `tol`
/// as in [`uncontrollable_modes`]) has `Re lambda < 0`.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::is_stabilizable;
/// let a = mat![[1.0, 0.0], [0.0, -2.0]];
/// assert!(is_stabilizable(a.as_ref(), mat![[1.0], [0.0]].as_ref(), None).unwrap());
/// assert!(!is_stabilizable(a.as_ref(), mat![[0.0], [1.0]].as_ref(), None).unwrap());
/// ```
pub fn is_stabilizable(a: MatRef<'_, f64>, b: MatRef<'_, f64>, tol: Option<f64>) -> Result<bool> {
    Ok(uncontrollable_modes(a, b, tol)?.iter().all(|l| l.re < 0.0))
}

/// Continuous-time detectability: every unobservable mode has `Re lambda < 0`.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::is_detectable;
/// let a = mat![[1.0, 0.0], [0.0, -2.0]];
/// assert!(is_detectable(a.as_ref(), mat![[1.0, 0.0]].as_ref(), None).unwrap());
/// assert!(!is_detectable(a.as_ref(), mat![[0.0, 1.0]].as_ref(), None).unwrap());
/// ```
pub fn is_detectable(a: MatRef<'_, f64>, c: MatRef<'_, f64>, tol: Option<f64>) -> Result<bool> {
    Ok(unobservable_modes(a, c, tol)?.iter().all(|l| l.re < 0.0))
}
