//! Input validation shared by every numerical routine: shapes, finiteness,
//! symmetry and definiteness, checked before any work is done.

use crate::error::{Error, Result};
use faer::{Mat, MatRef, Side};

/// Fails unless every entry of `m` is finite; `name` appears in the error.
pub fn finite(name: &str, m: MatRef<'_, f64>) -> Result<()> {
    if all_finite(m) {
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

/// Whether every entry of `m` is finite. `x - x` is exactly `0` for a
/// finite `x` and NaN for an infinite or NaN one, and NaN survives any sum:
/// four running sums of `x - x` per contiguous column (a loop the compiler
/// vectorises; faer's `is_all_finite` tests entry by entry), else the
/// entry-wise test.
pub(crate) fn all_finite(m: MatRef<'_, f64>) -> bool {
    (0..m.ncols()).all(|j| match m.col(j).try_as_col_major() {
        Some(c) => slice_all_finite(c.as_slice()),
        None => m.col(j).iter().all(|x| x.is_finite()),
    })
}

/// Whether every entry of `s` has `|x| <= bound` (false for NaN and
/// infinities): the simulation loop's divergence test, branch-free.
/// `bound` must be non-negative and not NaN.
///
/// Non-negative floats order as their bit patterns, and NaN's patterns lie
/// above infinity's, so `|x| <= bound` is `bits(|x|) <= bits(bound)`: the
/// difference `bits(bound) - bits(|x|)` is negative exactly for an entry
/// beyond, and the sign of the OR of all differences tells (three integer
/// operations an entry, which the compiler vectorises).
#[inline]
pub(crate) fn slice_all_within(s: &[f64], bound: f64) -> bool {
    debug_assert!(bound >= 0.0, "the bound must be non-negative and not NaN");
    const MAGNITUDE: u64 = !(1 << 63);
    let limit = (bound.to_bits() & MAGNITUDE) as i64;
    let mut beyond = 0i64;
    for x in s {
        beyond |= limit - (x.to_bits() & MAGNITUDE) as i64;
    }
    beyond >= 0
}

/// [`all_finite`] for a slice.
#[inline]
pub(crate) fn slice_all_finite(s: &[f64]) -> bool {
    let chunks = s.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().map(|x| x - x).sum();
    let mut acc = [0.0f64; 4];
    for ch in chunks {
        for (a, x) in acc.iter_mut().zip(ch) {
            *a += x - x;
        }
    }
    acc[0] + acc[1] + acc[2] + acc[3] + tail == 0.0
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

    /// [`all_finite`] against `f64::is_finite` entry by entry: one bad
    /// entry (NaN, +-inf) at every position of column lengths that exercise
    /// the 4-wide sums and their remainder, huge, tiny and signed-zero
    /// finite entries, and a transposed (non-contiguous) view.
    #[test]
    fn all_finite_finds_every_bad_entry() {
        for rows in [1, 3, 4, 5, 8, 14, 49] {
            let base = Mat::from_fn(rows, 3, |i, j| [1e308, -1e308, 5e-324, -0.0, 1.5][(i + j) % 5]);
            assert!(all_finite(base.as_ref()) && all_finite(base.transpose()));
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for (i, j) in (0..rows).flat_map(|i| (0..3).map(move |j| (i, j))) {
                    let mut m = base.clone();
                    m[(i, j)] = bad;
                    assert!(!all_finite(m.as_ref()), "{bad} at ({i}, {j}) of {rows} x 3");
                    assert!(!all_finite(m.transpose()), "{bad} at ({j}, {i}) of the transpose");
                    let e = finite("M", m.as_ref()).unwrap_err();
                    assert!(e.to_string().contains(&format!("M[{i}, {j}]")), "{e}");
                }
            }
        }
        assert!(all_finite(Mat::<f64>::zeros(0, 3).as_ref()) && all_finite(Mat::<f64>::zeros(3, 0).as_ref()));
    }

    /// [`slice_all_within`] against `|x| <= bound` entry by entry: every
    /// position of every length up to 9 (whole chunks and the tail), values
    /// just inside and outside the bound, NaN and infinities.
    #[test]
    fn all_within_finds_every_entry_beyond_the_bound() {
        let bound = 1e9;
        for len in 0..10 {
            let base = vec![-bound; len];
            assert!(slice_all_within(&base, bound));
            for i in 0..len {
                for (bad, expect) in [(bound, true), (-bound, true), (bound * (1.0 + 1e-15), false), (-2e9, false), (f64::NAN, false), (f64::INFINITY, false), (f64::NEG_INFINITY, false)] {
                    let mut s = base.clone();
                    s[i] = bad;
                    assert_eq!(slice_all_within(&s, bound), expect, "{bad} at {i} of {len}");
                }
            }
        }
    }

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
