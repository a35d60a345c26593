//! Small dense helpers shared by the LTI routines (sequential products,
//! norms, eigenvalues and singular values with typed errors). Crate-private.

use crate::error::{Error, Result};
use faer::{Mat, MatMut, MatRef};
use num_complex::Complex64;

/// `dst = lhs rhs` (sequential, into place).
pub(crate) fn mul(dst: MatMut<'_, f64>, lhs: MatRef<'_, f64>, rhs: MatRef<'_, f64>) {
    faer::linalg::matmul::matmul(dst, faer::Accum::Replace, lhs, rhs, 1.0, faer::Par::Seq);
}

/// `dst += alpha lhs rhs` (sequential, into place).
pub(crate) fn mul_add(dst: MatMut<'_, f64>, lhs: MatRef<'_, f64>, rhs: MatRef<'_, f64>, alpha: f64) {
    faer::linalg::matmul::matmul(dst, faer::Accum::Add, lhs, rhs, alpha, faer::Par::Seq);
}

/// The entries of `m` column by column in one vector (column-major, no
/// per-entry index division).
pub(crate) fn col_major_vec<T: Copy>(m: MatRef<'_, T>) -> Vec<T> {
    let mut v = Vec::with_capacity(m.nrows() * m.ncols());
    for j in 0..m.ncols() {
        v.extend(m.col(j).iter().copied());
    }
    v
}

/// Induced 1-norm (largest absolute column sum).
pub(crate) fn norm1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols()).map(|j| m.col(j).norm_l1()).fold(0.0, f64::max)
}

pub(crate) use super::schur::to_complex;

/// Eigenvalues of a square real matrix (empty for order 0); `what` names it in errors.
pub(crate) fn eigenvalues(what: &str, a: MatRef<'_, f64>) -> Result<Vec<Complex64>> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    a.eigenvalues()
        .map_err(|e| Error::Numerical(format!("eigenvalues of {what} did not converge: {e:?}")))
}

/// Singular values (nonincreasing) with a typed error; empty matrices have none.
pub(crate) fn singular_values<T>(what: &str, m: MatRef<'_, T>) -> Result<Vec<f64>>
where
    T: faer::traits::ComplexField<Real = f64>,
{
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(Vec::new());
    }
    m.singular_values().map_err(|e| Error::Numerical(format!("SVD of {what} did not converge: {e:?}")))
}

/// Re-checks a system whose public fields may have been edited: conforming
/// shapes and finite entries.
pub(crate) fn validate(sys: &super::StateSpace) -> Result<()> {
    let n = super::check::square("A", sys.a.as_ref())?;
    let (nu, ny) = (sys.b.ncols(), sys.c.nrows());
    super::check::shape("B", sys.b.as_ref(), n, nu)?;
    super::check::shape("C", sys.c.as_ref(), ny, n)?;
    super::check::shape("D", sys.d.as_ref(), ny, nu)?;
    for (name, m) in [("A", &sys.a), ("B", &sys.b), ("C", &sys.c), ("D", &sys.d)] {
        super::check::finite(name, m.as_ref())?;
    }
    super::statespace::check_sample_time(sys.dt_s)
}

/// Rejects a discrete-time system.
pub(crate) fn continuous(sys: &super::StateSpace) -> Result<()> {
    match sys.dt_s {
        Some(dt) => Err(Error::invalid("sys.dt_s", "must be None (a continuous-time system)", dt)),
        None => Ok(()),
    }
}

/// The rows `rows` of `m`, in that order.
pub(crate) fn select_rows(m: MatRef<'_, f64>, rows: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), m.ncols(), |i, j| m[(rows[i], j)])
}
