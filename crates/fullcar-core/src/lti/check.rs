//! Input validation shared by every numerical routine: shapes, finiteness,
//! symmetry and definiteness, checked before any work is done.

use crate::error::{Error, Result};
use faer::{Mat, MatRef, Side};

/// Fails unless every entry of `m` is finite; `name` appears in the error.
pub fn finite(name: &str, m: MatRef<'_, f64>) -> Result<()> {
    if m.is_all_finite() {
        return Ok(());
    }
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(Error::NonFinite(format!("{name}[{i}, {j}]")));
            }
        }
    }
    Ok(())
}

/// Fails unless `m` is `rows x cols`.
pub fn shape(name: &str, m: MatRef<'_, f64>, rows: usize, cols: usize) -> Result<()> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(Error::Dimension(format!(
            "{name} must be {rows}x{cols}, got {}x{}",
            m.nrows(),
            m.ncols()
        )));
    }
    Ok(())
}

/// Fails unless `m` is square; returns its order.
pub fn square(name: &str, m: MatRef<'_, f64>) -> Result<usize> {
    if m.nrows() != m.ncols() {
        return Err(Error::Dimension(format!(
            "{name} must be square, got {}x{}",
            m.nrows(),
            m.ncols()
        )));
    }
    Ok(m.nrows())
}

/// Largest absolute entry (0 for an empty matrix).
pub fn max_abs(m: MatRef<'_, f64>) -> f64 {
    let mut v = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

/// Fails unless `m` is symmetric to `tol` relative to its largest entry.
pub fn symmetric(name: &str, m: MatRef<'_, f64>, tol: f64) -> Result<()> {
    let n = square(name, m)?;
    let scale = max_abs(m).max(f64::MIN_POSITIVE);
    for j in 0..n {
        for i in 0..j {
            let d = (m[(i, j)] - m[(j, i)]).abs();
            if d > tol * scale {
                return Err(Error::NotDefinite(format!(
                    "{name} must be symmetric: {name}[{i}, {j}] = {} but {name}[{j}, {i}] = {}",
                    m[(i, j)],
                    m[(j, i)]
                )));
            }
        }
    }
    Ok(())
}

/// The symmetric part `(m + m') / 2`.
pub fn symmetrize(m: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

/// Smallest eigenvalue of the symmetric part of `m`.
pub fn min_eigenvalue(name: &str, m: MatRef<'_, f64>) -> Result<f64> {
    let s = symmetrize(m);
    let ev = s
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| Error::Numerical(format!("eigenvalues of {name}: {e:?}")))?;
    Ok(ev.first().copied().unwrap_or(0.0))
}

/// Whether the Cholesky factorisation of `sym(m) + shift I` exists: a cheap
/// sufficient test (up to rounding, `lmin(m) > -shift`) tried before the
/// eigenvalues, which are only computed when it fails (and name `lmin`).
fn cholesky_ok(m: MatRef<'_, f64>, shift: f64) -> bool {
    let mut s = symmetrize(m);
    for i in 0..s.nrows() {
        s[(i, i)] += shift;
    }
    s.llt(Side::Lower).is_ok()
}

/// Fails unless `m` is symmetric positive semidefinite (eigenvalues >= -tol * ||m||).
pub fn positive_semidefinite(name: &str, m: MatRef<'_, f64>, tol: f64) -> Result<()> {
    symmetric(name, m, tol)?;
    let scale = max_abs(m).max(f64::MIN_POSITIVE);
    if cholesky_ok(m, 0.5 * tol * scale) {
        return Ok(()); // lmin > -tol * scale / 2 - rounding
    }
    let lmin = min_eigenvalue(name, m)?;
    if lmin < -tol * scale {
        return Err(Error::NotDefinite(format!(
            "{name} must be positive semidefinite: smallest eigenvalue is {lmin:e}"
        )));
    }
    Ok(())
}

/// Fails unless `m` is symmetric positive definite (eigenvalues > tol * ||m||).
pub fn positive_definite(name: &str, m: MatRef<'_, f64>, tol: f64) -> Result<()> {
    symmetric(name, m, tol)?;
    let scale = max_abs(m).max(f64::MIN_POSITIVE);
    if cholesky_ok(m, -2.0 * tol * scale) {
        return Ok(()); // lmin > 2 tol * scale - rounding
    }
    let lmin = min_eigenvalue(name, m)?;
    if lmin <= tol * scale {
        return Err(Error::NotDefinite(format!(
            "{name} must be positive definite: smallest eigenvalue is {lmin:e}"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Cholesky shortcut and the eigenvalue test give the documented
    /// verdict on both sides of the tolerance (`tol = 1e-10`, `||m|| = 1`):
    /// diagonal matrices, so the smallest eigenvalue is known exactly.
    #[test]
    fn definiteness_verdicts_at_the_tolerance() {
        let d = |x: f64| Mat::from_fn(2, 2, |i, j| if i != j { 0.0 } else if i == 0 { 1.0 } else { x });
        let tol = 1e-10;
        // semidefinite: lmin >= -tol (the shortcut covers lmin > -tol/2, the eigenvalues the rest)
        for x in [0.0, -0.3e-10, -0.7e-10, -0.99e-10] {
            assert!(positive_semidefinite("Q", d(x).as_ref(), tol).is_ok(), "{x}");
        }
        for x in [-1.01e-10, -1e-6] {
            let e = positive_semidefinite("Q", d(x).as_ref(), tol).unwrap_err();
            assert!(e.to_string().contains("smallest eigenvalue"), "{e}");
        }
        // definite: lmin > tol (the shortcut covers lmin > 2 tol)
        for x in [3e-10, 1.5e-10, 1.01e-10] {
            assert!(positive_definite("R", d(x).as_ref(), tol).is_ok(), "{x}");
        }
        for x in [0.99e-10, 0.5e-10, 0.0, -1.0] {
            assert!(positive_definite("R", d(x).as_ref(), tol).is_err(), "{x}");
        }
    }
}
