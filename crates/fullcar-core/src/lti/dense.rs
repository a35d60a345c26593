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

/// Frobenius norm by a plain sum of squares (faer's `norm_l2` rescales to
/// avoid overflow, which small well-scaled matrices do not need); falls
/// back to `norm_l2` when the sum overflows or underflows. Four running
/// sums over each contiguous column: four independent chains of adds
/// instead of one dependent chain.
pub(crate) fn fro<T>(m: MatRef<'_, T>) -> f64
where
    T: faer::traits::ComplexField<Real = f64> + Copy + Abs2,
{
    let mut acc = [0.0f64; 4];
    for j in 0..m.ncols() {
        match m.col(j).try_as_col_major() {
            Some(c) => {
                let mut quads = c.as_slice().chunks_exact(4);
                for q in &mut quads {
                    acc.iter_mut().zip(q).for_each(|(a, x)| *a += x.abs2());
                }
                acc.iter_mut().zip(quads.remainder()).for_each(|(a, x)| *a += x.abs2());
            }
            None => m.col(j).iter().for_each(|x| acc[0] += x.abs2()),
        }
    }
    let s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    if (1e-280..=1e280).contains(&s) {
        s.sqrt()
    } else if s == 0.0 && (0..m.ncols()).all(|j| m.col(j).iter().all(|x| x.is_zero())) {
        0.0 // (a zero sum of nonzero entries is an underflow: the scaled norm below)
    } else {
        m.norm_l2()
    }
}

/// `|x|^2` for the real and complex scalars of [`fro`].
pub(crate) trait Abs2 {
    fn abs2(self) -> f64;
    /// Exactly zero (not: a square that underflows).
    fn is_zero(self) -> bool;
}

impl Abs2 for f64 {
    fn abs2(self) -> f64 {
        self * self
    }
    fn is_zero(self) -> bool {
        self == 0.0
    }
}

impl Abs2 for Complex64 {
    fn abs2(self) -> f64 {
        self.norm_sqr()
    }
    fn is_zero(self) -> bool {
        self.re == 0.0 && self.im == 0.0
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// [`fro`] against the definition (a square root of the sum of squares
    /// in `f64`, entry by entry, to 1e-15 relative: the four sums only
    /// reorder the additions) on contiguous and strided views, every column
    /// length modulo 4, complex entries, and the scaled fallback at both
    /// ends of the range.
    #[test]
    fn fro_is_the_root_of_the_sum_of_squares() {
        let want = |m: MatRef<'_, f64>| (0..m.ncols()).flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)] * m[(i, j)])).sum::<f64>().sqrt();
        for (rows, cols) in [(1, 1), (2, 3), (3, 2), (4, 4), (5, 7), (14, 14), (0, 3)] {
            let m = Mat::from_fn(rows, cols, |i, j| ((i * 7 + j * 3) % 11) as f64 - 4.5);
            for v in [m.as_ref(), m.transpose()] {
                let (got, w) = (fro(v), want(v));
                assert!((got - w).abs() <= 1e-15 * w, "{rows} x {cols}: {got} vs {w}");
            }
        }
        let c = Mat::from_fn(3, 5, |i, j| Complex64::new(i as f64 + 1.0, j as f64 - 2.0));
        let w = (0..5).flat_map(|j| (0..3).map(move |i| (i as f64 + 1.0).powi(2) + (j as f64 - 2.0).powi(2))).sum::<f64>().sqrt();
        assert!((fro(c.as_ref()) - w).abs() <= 1e-15 * w);
        for scale in [1e200, 1e-200] {
            let m = Mat::from_fn(5, 5, |i, j| scale * (1.0 + (i + j) as f64));
            let w = scale * want(Mat::from_fn(5, 5, |i, j| 1.0 + (i + j) as f64).as_ref());
            assert!((fro(m.as_ref()) - w).abs() <= 1e-14 * w, "scale {scale}");
        }
        assert_eq!(fro(Mat::<f64>::zeros(4, 3).as_ref()), 0.0);
    }
}
