//! Gaussian elimination with partial pivoting on a row-major augmented
//! system `[A | B]`, for the small dense solves of the Riccati solvers.
//!
//! `A X = B` (`A` `n x n`, `B` `n x k`) is solved by eliminating on whole
//! rows of `[A | B]` (each row one contiguous slice of `n + k` entries):
//! pivot search in the column, swap of two row slices, subtraction of a
//! multiple of the pivot row from the rows below, then back substitution on
//! the right-hand side part. Every inner loop runs along a row, so on the
//! 14 x 14 systems with 28 right-hand sides of the CARE doubling the loops
//! are long and vectorise (the row operation is a kernel of
//! `super::kernel::elimination`, AVX when the CPU has it).
//!
//! Why not faer's `partial_piv_lu` here: on systems this small its
//! recursive factorisation and triangular solves, with a dispatching
//! `matmul` call per column, spend most of their work on that machinery
//! rather than on the arithmetic, which plain elimination along contiguous
//! rows does with almost no overhead (BENCHMARKS.md, Tried and did not
//! pay). Its cost is `O(n^2 (n + k))` without blocking: faer remains the
//! tool for large matrices.
//!
//! Contract: a zero pivot is not an error here: the solution then has
//! non-finite entries (as faer's solves give), and callers check
//! [`Pivots::well_conditioned`] or the finiteness of the result.
//!
//! ```ignore
//! let mut s = Augmented::new(n, k);
//! s.set_a(a);
//! s.set_rhs(0, b);
//! let piv = s.eliminate();
//! s.solution(0, x.as_mut()); // X = A^-1 B
//! ```

use super::kernel::elimination::{self, LANES};
pub(crate) use super::kernel::elimination::Pivots;
use faer::{MatMut, MatRef};

fn padded(m: usize) -> usize {
    m.div_ceil(LANES) * LANES
}

/// The row-major augmented system `[A | B]` of an `n x n` `A` and `k`
/// right-hand sides. Each row holds `A`'s row in columns `0..n` and `B`'s
/// in `rhs0..rhs0 + k` (both blocks padded with zeros to whole chunks).
pub(crate) struct Augmented {
    n: usize,
    k: usize,
    /// first column of the right-hand sides
    rhs0: usize,
    /// row length
    width: usize,
    rows: Vec<f64>,
}

impl Augmented {
    /// A zero system for `n x n` matrices with `k` right-hand sides.
    pub(crate) fn new(n: usize, k: usize) -> Self {
        let rhs0 = padded(n);
        let width = rhs0 + padded(k);
        Augmented { n, k, rhs0, width, rows: vec![0.0; n * width] }
    }

    /// `A` (`n x n`) as a row-major view into the rows.
    pub(crate) fn a_mut(&mut self) -> MatMut<'_, f64> {
        let (n, w) = (self.n, self.width);
        row_major_mut(&mut self.rows, n, n, w)
    }

    /// The right-hand sides (`n x k`) as a row-major view into the rows:
    /// after [`eliminate`](Self::eliminate), the solution `A^-1 B`.
    pub(crate) fn rhs_mut(&mut self) -> MatMut<'_, f64> {
        let (n, k, w, r0) = (self.n, self.k, self.width, self.rhs0);
        let len = if n == 0 { 0 } else { (n - 1) * w + k };
        row_major_mut(&mut self.rows[r0..r0 + len], n, k, w)
    }

    /// [`rhs_mut`](Self::rhs_mut), read-only.
    pub(crate) fn rhs(&self) -> MatRef<'_, f64> {
        let (n, k, w, r0) = (self.n, self.k, self.width, self.rhs0);
        let len = if n == 0 { 0 } else { (n - 1) * w + k };
        MatRef::from_row_major_slice_with_stride(&self.rows[r0..r0 + len], n, k, w)
    }

    /// Sets `A` (`n x n`).
    pub(crate) fn set_a(&mut self, a: MatRef<'_, f64>) {
        assert!(a.nrows() == self.n && a.ncols() == self.n, "augmented system: A is not n x n");
        self.a_mut().copy_from(a);
    }

    /// Sets right-hand side columns `col0..col0 + b.ncols()` to `b` (`n` rows).
    pub(crate) fn set_rhs(&mut self, col0: usize, b: MatRef<'_, f64>) {
        assert!(b.nrows() == self.n && col0 + b.ncols() <= self.k, "augmented system: block does not fit");
        self.rhs_mut().submatrix_mut(0, col0, b.nrows(), b.ncols()).copy_from(b);
    }

    /// Sets right-hand side columns `col0..col0 + n` to the identity.
    pub(crate) fn set_rhs_identity(&mut self, col0: usize) {
        let n = self.n;
        assert!(col0 + n <= self.k, "augmented system: block does not fit");
        let mut b = self.rhs_mut().submatrix_mut(0, col0, n, n);
        b.fill(0.0);
        for i in 0..n {
            b[(i, i)] = 1.0;
        }
    }

    /// Adds `s` to the diagonal of `A`.
    pub(crate) fn add_to_diagonal(&mut self, s: f64) {
        for i in 0..self.n {
            self.rows[i * self.width + i] += s;
        }
    }

    /// Eliminates: afterwards the right-hand side columns hold `A^-1 B`
    /// (the `A` columns hold `U` on and above the diagonal, rounding
    /// left-overs below it: not meaningful).
    /// Set `A` and `B` again before the next elimination.
    pub(crate) fn eliminate(&mut self) -> Pivots {
        elimination::eliminate(self.n, self.rhs0, self.width, &mut self.rows)
    }

    /// Copies the solution columns `col0..col0 + dst.ncols()` into `dst`.
    pub(crate) fn solution(&self, col0: usize, mut dst: MatMut<'_, f64>) {
        assert!(dst.nrows() == self.n && col0 + dst.ncols() <= self.k, "augmented system: block does not fit");
        let (r, c) = (dst.nrows(), dst.ncols());
        dst.copy_from(self.rhs().submatrix(0, col0, r, c));
    }
}

/// A row-major view with row stride `w`. (faer 0.24.4's
/// `MatMut::from_row_major_slice_with_stride_mut` builds its view with the
/// strides swapped, a column-major view that reaches past the slice; the
/// column-major constructor, transposed, is the correct one.)
fn row_major_mut(slice: &mut [f64], nrows: usize, ncols: usize, w: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_with_stride_mut(slice, ncols, nrows, w).transpose_mut()
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::Mat;

    fn rel(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
        (a - b).norm_l2() / b.norm_l2()
    }

    fn solve(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> (Mat<f64>, Pivots) {
        let (n, k) = (a.nrows(), b.ncols());
        let mut s = Augmented::new(n, k);
        s.set_a(a);
        s.set_rhs(0, b);
        let piv = s.eliminate();
        let mut x = Mat::zeros(n, k);
        s.solution(0, x.as_mut());
        (x, piv)
    }

    /// Matrices that need pivoting (small diagonal, large off-diagonal
    /// entries), against faer's LU and against the residual of the system,
    /// for plain and transposed (row-major) inputs; the portable loop
    /// against the AVX one.
    #[test]
    fn solves_agree_with_faer_and_have_small_residuals() {
        for n in [1usize, 2, 3, 5, 14, 28, 40] {
            for shift in [0.0, 0.5, 7.0] {
                let a = Mat::from_fn(n, n, |i, j| {
                    let v = ((i * 7 + j * 13 + 3) % 11) as f64 - 5.0 + (i as f64 - j as f64).sin();
                    if i == j { v * 1e-3 + shift } else { v }
                });
                let b = Mat::from_fn(n, 2 * n + 1, |i, j| ((i + 3 * j) % 5) as f64 - 2.0 + 0.1 * j as f64);
                let fa = a.partial_piv_lu();
                let (x, piv) = solve(a.as_ref(), b.as_ref());
                assert!((&a * &x - &b).norm_l2() <= 1e-13 * a.norm_l2() * x.norm_l2(), "n {n} shift {shift}");
                assert!(rel(&x, &fa.solve(&b)) <= 1e-10, "n {n} shift {shift}");
                let (xt, _) = solve(a.transpose(), b.as_ref());
                assert!(rel(&xt, &fa.solve_transpose(&b)) <= 1e-10);
                let u = fa.U();
                let det: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
                assert!((piv.log_abs_det - det).abs() <= 1e-10 * (1.0 + det.abs()));
                assert!(piv.well_conditioned(1e-14));
                // the portable loop gives the same bits as the dispatched one
                let mut s = Augmented::new(n, b.ncols());
                s.set_a(a.as_ref());
                s.set_rhs(0, b.as_ref());
                elimination::eliminate_portable(n, s.rhs0, s.width, &mut s.rows);
                let mut xp = Mat::zeros(n, b.ncols());
                s.solution(0, xp.as_mut());
                assert_eq!(xp, x);
            }
        }
    }

    /// A permutation matrix (every step pivots) is solved exactly; the
    /// identity block and diagonal shift do what they say.
    #[test]
    fn permutation_identity_and_shift() {
        let n = 6;
        let a = Mat::from_fn(n, n, |i, j| if (i + 2) % n == j { 1.0 } else { 0.0 });
        let b = Mat::from_fn(n, 2, |i, j| (i * 10 + j) as f64);
        assert_eq!(&a * solve(a.as_ref(), b.as_ref()).0, b);
        // [2I - I | I]: X = I
        let mut s = Augmented::new(n, n);
        s.set_a(Mat::<f64>::identity(n, n).as_ref());
        s.add_to_diagonal(1.0);
        s.set_rhs_identity(0);
        s.eliminate();
        let mut x = Mat::zeros(n, n);
        s.solution(0, x.as_mut());
        assert_eq!(x, Mat::<f64>::identity(n, n) * faer::Scale(0.5));
    }

    /// Without right-hand sides only the pivots come out (what `care` uses
    /// for `ln |det H|`); an empty system has no pivots and solves to an
    /// empty matrix.
    #[test]
    fn no_right_hand_sides_and_empty_systems() {
        let a = Mat::from_fn(4, 4, |i, j| if i == j { [2.0, -3.0, 0.5, 4.0][i] } else if j == i + 1 { 7.0 } else { 0.0 });
        let mut s = Augmented::new(4, 0);
        s.set_a(a.transpose()); // lower triangular: |det| = 12 whatever the pivoting
        let piv = s.eliminate();
        assert!((piv.log_abs_det - 12f64.ln()).abs() < 1e-14, "{piv:?}");
        assert_eq!(s.rhs().ncols(), 0);
        let mut e = Augmented::new(0, 3);
        let piv = e.eliminate();
        assert_eq!(piv.log_abs_det, 0.0);
        let mut x = Mat::<f64>::zeros(0, 3);
        e.solution(0, x.as_mut());
        let mut none = Augmented::new(0, 0);
        none.eliminate();
    }

    /// A singular matrix fails the pivot test; a zero matrix gives
    /// non-finite solutions and a non-finite `ln |det|`.
    #[test]
    fn singular_matrix_is_flagged() {
        let n = 5;
        let a = Mat::from_fn(n, n, |i, j| (i + j) as f64); // rank 2
        let (_, piv) = solve(a.as_ref(), Mat::<f64>::identity(n, n).as_ref());
        assert!(!piv.well_conditioned(1e-12));
        let (x, piv) = solve(Mat::<f64>::zeros(3, 3).as_ref(), Mat::<f64>::identity(3, 3).as_ref());
        assert!(!piv.well_conditioned(1e-12));
        assert!(!piv.log_abs_det.is_finite());
        assert!(!x.is_all_finite());
    }
}
