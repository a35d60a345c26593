//! Gaussian elimination with partial pivoting on the rows of a row-major
//! augmented system `[A | B]` (the storage of `lti::augmented`): pivot
//! search in the column, swap of two row slices, subtraction of a multiple
//! of the pivot row from the rows below, then back substitution on the
//! right-hand side part. Every row operation runs along a contiguous row,
//! whole chunks of [`LANES`]; on AVX it is 4-lane intrinsics (the same
//! multiply, then subtract, per entry as the portable reference
//! [`eliminate_portable`]: the same bits, tested).

use super::Path;

/// Lanes of the row operations: rows are padded to a multiple of this, so
/// every row operation is whole 4-wide chunks (no remainder loops).
pub(crate) const LANES: usize = 4;

/// The pivots of an elimination (the diagonal of `U` in `P A = L U`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pivots {
    /// smallest `|u_jj|` (NaN if a pivot is NaN)
    pub min_abs: f64,
    /// largest `|u_jj|`
    pub max_abs: f64,
    /// `ln |det A|` (`-inf` or NaN when a pivot is zero)
    pub log_abs_det: f64,
}

impl Pivots {
    /// Whether `min |u_jj| > tol max |u_jj|` with a finite maximum (a cheap
    /// test that `A` is far from singular).
    pub(crate) fn well_conditioned(&self, tol: f64) -> bool {
        self.max_abs.is_finite() && self.min_abs > tol * self.max_abs
    }
}

/// The elimination of `n` rows of width `w` (right-hand sides from column
/// `rhs0`; both multiples of [`LANES`]) on the detected path: afterwards
/// the right-hand side columns hold `A^-1 B`.
pub(crate) fn eliminate(n: usize, rhs0: usize, w: usize, rows: &mut [f64]) -> Pivots {
    #[cfg(target_arch = "x86_64")]
    if Path::detect() != Path::Portable {
        // SAFETY: every path other than the portable one is detected only
        // on a CPU with AVX.
        return unsafe { eliminate_avx(n, rhs0, w, rows) };
    }
    eliminate_portable(n, rhs0, w, rows)
}

/// The portable reference of [`eliminate`].
pub(crate) fn eliminate_portable(n: usize, rhs0: usize, w: usize, rows: &mut [f64]) -> Pivots {
    eliminate_rows::<false>(n, rhs0, w, rows)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn eliminate_avx(n: usize, rhs0: usize, w: usize, rows: &mut [f64]) -> Pivots {
    eliminate_rows::<true>(n, rhs0, w, rows)
}

/// `dst -= f src` over whole chunks (the lengths are multiples of [`LANES`]).
#[inline(always)]
fn sub_scaled(dst: &mut [f64], src: &[f64], f: f64) {
    for (d, s) in dst.chunks_exact_mut(LANES).zip(src.chunks_exact(LANES)) {
        for (d, s) in d.iter_mut().zip(s) {
            *d -= f * s;
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::LANES;
    use std::arch::x86_64::*;

    /// [`super::sub_scaled`] by 4-lane intrinsics (the same multiply, then
    /// subtract, per entry: the same bits).
    #[inline]
    #[target_feature(enable = "avx")]
    pub(super) fn sub_scaled(dst: &mut [f64], src: &[f64], f: f64) {
        let fv = _mm256_set1_pd(f);
        let len = dst.len().min(src.len()) / LANES * LANES;
        let (d, s) = (dst.as_mut_ptr(), src.as_ptr());
        let mut k = 0;
        while k < len {
            // SAFETY: k + 3 < len <= dst.len(), src.len().
            unsafe {
                let r = _mm256_sub_pd(_mm256_loadu_pd(d.add(k)), _mm256_mul_pd(fv, _mm256_loadu_pd(s.add(k))));
                _mm256_storeu_pd(d.add(k), r);
            }
            k += LANES;
        }
    }
}

/// The row operation of the elimination, AVX or portable.
#[inline(always)]
fn row_op<const AVX: bool>(dst: &mut [f64], src: &[f64], f: f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if AVX {
            // SAFETY: `AVX` is true only inside `eliminate_avx`, which runs
            // only on a CPU with AVX.
            return unsafe { avx::sub_scaled(dst, src, f) };
        }
    }
    sub_scaled(dst, src, f)
}

/// The elimination of [`eliminate`] on `n` rows of width `w`
/// (right-hand sides from column `rhs0`; both multiples of [`LANES`]).
/// `AVX = true` runs AVX instructions: it is instantiated only inside
/// `eliminate_avx`, which runs only after the CPU check. The pivots are
/// inverted once per step (`1 / u_jj`, then products): for a subnormal
/// pivot the reciprocal overflows where a division would not, which only
/// matters for matrices scaled near the underflow range.
#[inline(always)]
fn eliminate_rows<const AVX: bool>(n: usize, rhs0: usize, w: usize, rows: &mut [f64]) -> Pivots {
    let (mut min_abs, mut max_abs, mut log_abs_det) = (f64::INFINITY, 0.0f64, 0.0);
    for j in 0..n {
        let (mut p, mut big) = (j, rows[j * w + j].abs());
        for i in j + 1..n {
            let v = rows[i * w + j].abs();
            if v > big {
                (p, big) = (i, v);
            }
        }
        if p != j {
            let (top, bottom) = rows.split_at_mut(p * w);
            top[j * w..(j + 1) * w].swap_with_slice(&mut bottom[..w]);
        }
        (min_abs, max_abs, log_abs_det) = (min_abs.min(big), max_abs.max(big), log_abs_det + big.ln());
        // from the chunk holding column j + 1: the columns before it in the
        // rows below are multipliers and no longer read
        let j0 = (j + 1) / LANES * LANES;
        let (upper, lower) = rows.split_at_mut((j + 1) * w);
        let prow = &upper[j * w..(j + 1) * w];
        let inv = 1.0 / prow[j];
        for row in lower.chunks_exact_mut(w.max(1)) {
            let f = row[j] * inv;
            if f != 0.0 {
                row_op::<AVX>(&mut row[j0..], &prow[j0..], f);
            }
        }
    }
    // back substitution on the right-hand sides: x_j = (b_j - sum u_jc x_c) / u_jj
    // (none without right-hand sides: only the pivots are wanted)
    if w > rhs0 {
        for j in (0..n).rev() {
            let (upper, lower) = rows.split_at_mut((j + 1) * w);
            let row = &mut upper[j * w..];
            for (c, solved) in lower.chunks_exact(w.max(1)).enumerate() {
                let u = row[j + 1 + c];
                if u != 0.0 {
                    row_op::<AVX>(&mut row[rhs0..], &solved[rhs0..], u);
                }
            }
            let inv = 1.0 / row[j];
            row[rhs0..].iter_mut().for_each(|v| *v *= inv);
        }
    }
    if log_abs_det.is_nan() {
        min_abs = f64::NAN; // a NaN pivot: never well conditioned
    }
    Pivots { min_abs, max_abs, log_abs_det }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dispatched elimination against the portable reference, bit for
    /// bit, on the kernel module's awkward orders with padded rows (as
    /// `Augmented` lays them out) and 0, 1 or `2 n` right-hand sides; the
    /// solution against the residual of the system.
    #[test]
    fn awkward_orders_agree_with_the_portable_reference() {
        let pad = |m: usize| m.div_ceil(LANES) * LANES;
        for n in super::super::AWKWARD_ROWS {
            for k in [0, 1, 2 * n] {
                let (rhs0, w) = (pad(n), pad(n) + pad(k));
                // A scaled cyclic permutation plus O(1) entries: every step
                // pivots, and the matrix stays well conditioned.
                let a = |i: usize, j: usize| (i as f64 * 1.3 + (j * j) as f64 * 0.7).sin() + if (i + 1) % n == j { 2.0 * n as f64 } else { 0.0 };
                let b = |i: usize, j: usize| ((i + 3 * j) % 5) as f64 - 2.0;
                let mut rows = vec![0.0; n * w];
                for i in 0..n {
                    (0..n).for_each(|j| rows[i * w + j] = a(i, j));
                    (0..k).for_each(|j| rows[i * w + rhs0 + j] = b(i, j));
                }
                let mut want = rows.clone();
                let (pg, pw) = (eliminate(n, rhs0, w, &mut rows), eliminate_portable(n, rhs0, w, &mut want));
                assert!(rows.iter().zip(&want).all(|(g, w)| g.to_bits() == w.to_bits()), "n {n} k {k}");
                assert_eq!((pg.min_abs, pg.max_abs, pg.log_abs_det), (pw.min_abs, pw.max_abs, pw.log_abs_det));
                for i in 0..n {
                    for c in 0..k {
                        let ax: f64 = (0..n).map(|j| a(i, j) * want[j * w + rhs0 + c]).sum();
                        assert!((ax - b(i, c)).abs() <= 1e-9 * (1.0 + b(i, c).abs()), "n {n} k {k}: residual ({i}, {c})");
                    }
                }
            }
        }
    }
}
