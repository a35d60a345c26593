//! Minimal realisation by orthogonal staircase (Kalman decomposition).

use super::dense::{eigenvalues, validate};
use super::StateSpace;
use crate::error::{Error, Result};
use faer::Mat;
use num_complex::Complex64;

/// A minimal realisation and what was removed.
#[derive(Debug, Clone, PartialEq)]
pub struct MinrealResult {
    /// The controllable and observable part (same transfer function).
    pub sys: StateSpace,
    /// The absolute singular-value threshold of the rank decisions.
    pub tol_used: f64,
    /// Eigenvalues of the discarded uncontrollable block.
    pub removed_uncontrollable: Vec<Complex64>,
    /// Eigenvalues of the discarded unobservable block (of the controllable part).
    pub removed_unobservable: Vec<Complex64>,
}

/// `M[rows, :] = U' M[rows, :]` for the rows `off..off + U.nrows()`.
fn rotate_rows(m: &mut Mat<f64>, off: usize, u: &Mat<f64>) {
    let p = u.nrows();
    let blk = u.transpose() * m.as_ref().submatrix(off, 0, p, m.ncols());
    m.as_mut().submatrix_mut(off, 0, p, blk.ncols()).copy_from(&blk);
}

/// `M[:, cols] = M[:, cols] U` for the columns `off..off + U.nrows()`.
fn rotate_cols(m: &mut Mat<f64>, off: usize, u: &Mat<f64>) {
    let p = u.nrows();
    let blk = m.as_ref().submatrix(0, off, m.nrows(), p) * u;
    m.as_mut().submatrix_mut(0, off, blk.nrows(), p).copy_from(&blk);
}

/// Orthogonal controllability staircase of `(A, B, C)` in place: on return
/// the first `nc` states are controllable and `A[nc.., ..nc]`, `B[nc.., :]`
/// are exactly zero. Rank decisions: singular values `> tol`.
pub(crate) fn controllability_staircase(a: &mut Mat<f64>, b: &mut Mat<f64>, c: &mut Mat<f64>, tol: f64) -> Result<usize> {
    let n = a.nrows();
    let mut offset = 0;
    let mut prev: Option<usize> = None;
    while offset < n {
        let p = n - offset;
        let (col0, z) = match prev {
            None => (None, b.as_ref().submatrix(offset, 0, p, b.ncols()).to_owned()),
            Some(pc) => (Some(pc), a.as_ref().submatrix(offset, pc, p, offset - pc).to_owned()),
        };
        if z.ncols() == 0 {
            return Ok(offset);
        }
        let svd = z.svd().map_err(|e| Error::Numerical(format!("SVD in the staircase did not converge: {e:?}")))?;
        let rank = (0..p.min(z.ncols())).filter(|&i| svd.S()[i] > tol).count();
        if rank == 0 {
            zero_block(a, b, col0, offset, z.ncols());
            return Ok(offset);
        }
        let u = svd.U().to_owned();
        rotate_rows(a, offset, &u);
        rotate_cols(a, offset, &u);
        rotate_rows(b, offset, &u);
        rotate_cols(c, offset, &u);
        zero_block(a, b, col0, offset + rank, z.ncols());
        prev = Some(offset);
        offset += rank;
    }
    Ok(n)
}

/// Sets rows `from..` of the current staircase block (of `B` when `col0` is
/// `None`, else of `A[:, col0..col0 + width]`) to exact zeros: those rows are
/// below the rank threshold.
fn zero_block(a: &mut Mat<f64>, b: &mut Mat<f64>, col0: Option<usize>, from: usize, width: usize) {
    let n = a.nrows();
    match col0 {
        None => b.as_mut().submatrix_mut(from, 0, n - from, width).fill(0.0),
        Some(pc) => a.as_mut().submatrix_mut(from, pc, n - from, width).fill(0.0),
    }
}

/// The leading `k x k`, `k x m`, `p x k` blocks.
fn leading(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, k: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    (
        a.as_ref().submatrix(0, 0, k, k).to_owned(),
        b.as_ref().submatrix(0, 0, k, b.ncols()).to_owned(),
        c.as_ref().submatrix(0, 0, c.nrows(), k).to_owned(),
    )
}

/// Minimal realisation: removes the uncontrollable, then the unobservable
/// states by orthogonal staircase transformations (Kalman decomposition;
/// Van Dooren 1981, as SLICOT `TB01PD`). Each staircase step takes an SVD of
/// the current `B` block (or sub-diagonal `A` block), counts singular values
/// `> tol_used` as its rank, rotates the remaining states by the left
/// singular vectors and sets the rows below the rank to zero; the dual
/// staircase on `(A', C', B')` removes the unobservable part.
///
/// `tol` is an absolute threshold on those singular values; the default is
/// `100 n eps max(||A||_F, ||B||_F, ||C||_F)`. The decisions are made step
/// by step, and a weakly controllable step (a small singular value `sigma`)
/// amplifies rounding in the later steps by about `||A|| / sigma`: for a
/// system whose minimal part is itself nearly non-minimal the default may
/// then remove nothing (the result is still a correct realisation, not a
/// minimal one); a larger `tol` (e.g. `1e-9 ||A||`) decides such cases. The removed modes are the
/// eigenvalues of the discarded diagonal blocks. When nothing is removed the
/// input system is returned unchanged (names included); otherwise the
/// states are new orthogonal coordinates named `x0..` (inputs, outputs,
/// `D` and `dt_s` are kept). Works for discrete-time systems alike.
/// Errors: invalid shapes or values, `tol` negative or not finite
/// ([`Error::InvalidParameter`]).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{minreal, StateSpace};
/// // two identical first-order lags in parallel: one state is redundant
/// let sys = StateSpace::new(mat![[-1.0, 0.0], [0.0, -1.0]], mat![[1.0], [1.0]],
///                           mat![[1.0, 1.0]], mat![[0.0]]).unwrap();
/// let m = minreal(&sys, None).unwrap();
/// assert_eq!(m.sys.nx(), 1);
/// assert!((m.removed_uncontrollable[0].re + 1.0).abs() < 1e-12);
/// ```
pub fn minreal(sys: &StateSpace, tol: Option<f64>) -> Result<MinrealResult> {
    validate(sys)?;
    let n = sys.nx();
    let tol_used = match tol {
        Some(t) if !(t.is_finite() && t >= 0.0) => return Err(Error::invalid("tol", "must be finite and >= 0", t)),
        Some(t) => t,
        None => {
            let scale = sys.a.norm_l2().max(sys.b.norm_l2()).max(sys.c.norm_l2());
            100.0 * n as f64 * f64::EPSILON * scale
        }
    };
    let (mut a, mut b, mut c) = (sys.a.clone(), sys.b.clone(), sys.c.clone());
    let nc = controllability_staircase(&mut a, &mut b, &mut c, tol_used)?;
    let removed_uncontrollable = eigenvalues("the uncontrollable block", a.as_ref().submatrix(nc, nc, n - nc, n - nc))?;
    let (a1, b1, c1) = leading(&a, &b, &c, nc);
    let (mut at, mut bt, mut ct) = (a1.transpose().to_owned(), c1.transpose().to_owned(), b1.transpose().to_owned());
    let no = controllability_staircase(&mut at, &mut bt, &mut ct, tol_used)?;
    let removed_unobservable = eigenvalues("the unobservable block", at.as_ref().submatrix(no, no, nc - no, nc - no))?;
    if no == n {
        return Ok(MinrealResult { sys: sys.clone(), tol_used, removed_uncontrollable, removed_unobservable });
    }
    let (a2, c2t, b2t) = leading(&at, &bt, &ct, no);
    let mut out = StateSpace::with_names(
        a2.transpose().to_owned(),
        b2t.transpose().to_owned(),
        c2t.transpose().to_owned(),
        sys.d.clone(),
        (0..no).map(|i| format!("x{i}")).collect(),
        sys.input_names.clone(),
        sys.output_names.clone(),
    )?;
    out.dt_s = sys.dt_s;
    Ok(MinrealResult { sys: out, tol_used, removed_uncontrollable, removed_unobservable })
}
