//! Complex Schur decomposition `A = Z T Z^H` with eigenvalue reordering.
//!
//! `Z` is unitary and `T` upper triangular with the eigenvalues of `A` on its
//! diagonal. faer has no public Schur routine; for a real `A` the Schur
//! vectors come from the real Francis double-shift QR algorithm
//! (crate-internal `francis_qr`, 2x2 blocks triangularised by complex
//! rotations, `T` from the iteration's quasi-triangular factor and the
//! rounding-level subdiagonal left by the rotations checked); for a complex
//! `A`, or should that not converge, from Householder reduction to
//! Hessenberg form and the complex single-shift QR algorithm (crate-internal
//! `hessenberg_qr`). Should that not converge,
//! faer's complex QZ on the pencil `(A, I)` is tried: it gives
//! `Q^H A Z = S`, `Q^H I Z = P` (upper triangular), hence `A Z = Z (P^-1 S)`.
//! On these two paths `T` is then formed as `Z^H A Z` and its strictly lower
//! part (rounding level) is checked and discarded. A non-converged result is
//! reported as [`Error::Numerical`], never returned.
//!
//! [`ComplexSchur::reorder`] moves selected eigenvalues to the leading block
//! by adjacent swaps with complex Givens rotations (LAPACK `ztrexc`), keeping
//! `A = Z T Z^H`; the first `k` columns of `Z` then span the invariant
//! subspace of the selected eigenvalues.
//!
//! ```
//! use faer::mat;
//! use fullcar_core::lti::complex_schur;
//!
//! let a = mat![[1.0, 2.0], [-3.0, -4.0]]; // eigenvalues -1 and -2
//! let mut s = complex_schur(a.as_ref()).unwrap();
//! let k = s.reorder(|l| l.re < -1.5);
//! assert_eq!(k, 1);
//! assert!((s.eigenvalues()[0].re + 2.0).abs() < 1e-12);
//! ```

use crate::error::{Error, Result};
use crate::lti::{check, francis_qr, hessenberg_qr};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::ComputeEigenvectors;
use faer::linalg::gevd::gen_hessenberg::{
    generalized_hessenberg, generalized_hessenberg_scratch, GeneralizedHessenbergParams,
};
use faer::linalg::gevd::qz_cplx::{hessenberg_to_qz, hessenberg_to_qz_scratch};
use faer::linalg::gevd::GeneralizedSchurParams;
use faer::{Auto, Col, Mat, MatRef, Par};
use num_complex::Complex64;

/// A complex Schur form `A = Z T Z^H`.
#[derive(Debug, Clone)]
pub struct ComplexSchur {
    /// Upper triangular factor; its diagonal holds the eigenvalues.
    pub t: Mat<Complex64>,
    /// Unitary factor (Schur vectors in its columns).
    pub z: Mat<Complex64>,
}

/// Complex Schur decomposition of a real square matrix.
///
/// Errors: [`Error::Dimension`] if `a` is not square, [`Error::NonFinite`]
/// for NaN/inf entries, [`Error::Numerical`] if QZ did not converge.
pub fn complex_schur(a: MatRef<'_, f64>) -> Result<ComplexSchur> {
    check::square("A", a)?;
    check::finite("A", a)?;
    match francis_qr::schur(a) {
        Some((t, z, lower)) => {
            let scale = a.norm_l2().max(f64::MIN_POSITIVE);
            if lower.is_nan() || lower > 1e-8 * scale {
                // The 2x2 rotations left too much below the diagonal: try
                // the complex QR (and QZ) path before giving up.
                return complex_schur_cplx(to_complex(a).as_ref())
                    .map_err(|_| not_converged(lower, scale));
            }
            Ok(ComplexSchur { t, z })
        }
        None => complex_schur_cplx(to_complex(a).as_ref()),
    }
}

/// Complex Schur decomposition of a complex square matrix (see [`complex_schur`]).
pub fn complex_schur_cplx(a: MatRef<'_, Complex64>) -> Result<ComplexSchur> {
    if a.nrows() != a.ncols() {
        return Err(Error::Dimension(format!(
            "A must be square, got {}x{}",
            a.nrows(),
            a.ncols()
        )));
    }
    let n = a.nrows();
    for j in 0..n {
        for i in 0..n {
            if !(a[(i, j)].re.is_finite() && a[(i, j)].im.is_finite()) {
                return Err(Error::NonFinite(format!("A[{i}, {j}]")));
            }
        }
    }
    let mut h = a.to_owned();
    let z = match hessenberg_qr::schur_in_place(&mut h) {
        Some(z) => z,
        None => qz(a),
    };
    triangular_factor(a, z)
}

/// `T = Z^H A Z` with its strictly lower part (rounding level) checked and
/// discarded.
fn triangular_factor(a: MatRef<'_, Complex64>, z: Mat<Complex64>) -> Result<ComplexSchur> {
    let n = a.nrows();
    let mut t = z.adjoint() * a * &z;
    let scale = a.norm_l2().max(f64::MIN_POSITIVE);
    let mut lower2 = 0.0f64;
    for j in 0..n {
        for i in j + 1..n {
            lower2 = lower2.max(t[(i, j)].norm_sqr());
            t[(i, j)] = Complex64::new(0.0, 0.0);
        }
    }
    let lower = lower2.sqrt();
    if lower.is_nan() || lower > 1e-8 * scale {
        return Err(not_converged(lower, scale));
    }
    Ok(ComplexSchur { t, z })
}

fn not_converged(lower: f64, scale: f64) -> Error {
    Error::Numerical(format!("complex Schur form did not converge (subdiagonal {lower:e}, ||A|| = {scale:e})"))
}

/// Schur vectors from faer's complex QZ on the pencil `(A, I)` (fallback).
fn qz(a: MatRef<'_, Complex64>) -> Mat<Complex64> {
    let n = a.nrows();
    let mut s = a.to_owned();
    let mut p = Mat::<Complex64>::identity(n, n);
    let mut q = Mat::<Complex64>::identity(n, n);
    let mut z = Mat::<Complex64>::identity(n, n);
    if n > 0 {
        let hp: GeneralizedHessenbergParams = Auto::<Complex64>::auto();
        let qp: GeneralizedSchurParams = Auto::<Complex64>::auto();
        let req = StackReq::any_of(&[
            generalized_hessenberg_scratch::<Complex64>(n, hp),
            hessenberg_to_qz_scratch::<Complex64>(n, Par::Seq, qp),
        ]);
        let mut buf = MemBuffer::new(req);
        let stack = MemStack::new(&mut buf);
        generalized_hessenberg(
            s.as_mut(),
            p.as_mut(),
            Some(q.as_mut()),
            Some(z.as_mut()),
            Par::Seq,
            stack,
            hp,
        );
        let mut alpha = Col::<Complex64>::zeros(n);
        let mut beta = Col::<Complex64>::zeros(n);
        hessenberg_to_qz(
            s.as_mut(),
            p.as_mut(),
            Some(q.as_mut()),
            Some(z.as_mut()),
            alpha.as_mut(),
            beta.as_mut(),
            ComputeEigenvectors::Yes,
            Par::Seq,
            qp,
            stack,
        );
    }
    z
}

impl ComplexSchur {
    /// The eigenvalues, i.e. the diagonal of `T`, in their current order.
    pub fn eigenvalues(&self) -> Vec<Complex64> {
        (0..self.t.nrows()).map(|i| self.t[(i, i)]).collect()
    }

    /// [`eigenvalues`](Self::eigenvalues) of a form computed from a real
    /// matrix, with each adjacent pair that is conjugate to rounding
    /// (`|l1 - conj(l2)| <= 1e-10 |l1|`, as the 2x2 blocks of the real
    /// Schur form leave them) made exactly conjugate, positive imaginary
    /// part first, and the imaginary part of the other eigenvalues kept.
    pub fn real_eigenvalues(&self) -> Vec<Complex64> {
        let mut l = self.eigenvalues();
        let mut k = 0;
        while k + 1 < l.len() {
            let (a, b) = (l[k], l[k + 1]);
            if a.im != 0.0 && (a - b.conj()).norm() <= 1e-10 * a.norm() {
                let (re, im) = (0.5 * (a.re + b.re), 0.5 * (a.im.abs() + b.im.abs()));
                l[k] = Complex64::new(re, im);
                l[k + 1] = Complex64::new(re, -im);
                k += 2;
            } else {
                k += 1;
            }
        }
        l
    }

    /// Reorders the form so that the eigenvalues for which `select` is true
    /// come first (in their original relative order); returns how many were
    /// selected. `A = Z T Z^H` is preserved.
    pub fn reorder(&mut self, select: impl Fn(Complex64) -> bool) -> usize {
        let n = self.t.nrows();
        let chosen: Vec<bool> = self.eigenvalues().into_iter().map(&select).collect();
        let mut ks = 0;
        for (k, &c) in chosen.iter().enumerate() {
            if c {
                for j in (ks..k).rev() {
                    self.swap(j);
                }
                ks += 1;
            }
        }
        debug_assert!(ks <= n);
        ks
    }

    /// Swaps the diagonal entries `j` and `j + 1` by a unitary similarity.
    fn swap(&mut self, j: usize) {
        let (t11, t22) = (self.t[(j, j)], self.t[(j + 1, j + 1)]);
        // (f, g) is an eigenvector of the 2x2 block for t22.
        let (f, g) = (self.t[(j, j + 1)], t22 - t11);
        let r2 = f.norm_sqr() + g.norm_sqr();
        let r = if (1e-280..=1e280).contains(&r2) { r2.sqrt() } else { f.norm().hypot(g.norm()) };
        if r == 0.0 {
            return; // equal eigenvalues, diagonal block: nothing to do.
        }
        let (c1, c2) = (f / r, g / r);
        let n = self.z.nrows();
        // W = [[c1, -conj(c2)], [c2, conj(c1)]] is unitary; T <- W^H T W, Z <- Z W.
        // rows j, j+1 of T vanish left of column j, columns j, j+1 below row j+1
        let (row1, row2) = self.t.as_mut().two_rows_mut(j, j + 1);
        for (x, y) in row1.iter_mut().zip(row2.iter_mut()).skip(j) {
            let (xv, yv) = (*x, *y);
            *x = c1.conj() * xv + c2.conj() * yv;
            *y = c1 * yv - c2 * xv;
        }
        for (m, rows) in [(&mut self.t, j + 2), (&mut self.z, n)] {
            let (k1, k2) = m.as_mut().two_cols_mut(j, j + 1);
            for (x, y) in k1.iter_mut().zip(k2.iter_mut()).take(rows) {
                let (xv, yv) = (*x, *y);
                *x = xv * c1 + yv * c2;
                *y = yv * c1.conj() - xv * c2.conj();
            }
        }
        self.t[(j, j)] = t22;
        self.t[(j + 1, j + 1)] = t11;
        self.t[(j + 1, j)] = Complex64::new(0.0, 0.0);
    }
}

/// A real matrix as a complex one.
pub(crate) fn to_complex(a: MatRef<'_, f64>) -> Mat<Complex64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| Complex64::new(a[(i, j)], 0.0))
}

/// Formats a number compactly: up to 6 decimals, trailing zeros dropped.
pub(crate) fn fmt_num(x: f64) -> String {
    let s = format!("{:.6}", x);
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// Formats an eigenvalue as `re`, or `re +- |im|i` for a conjugate pair.
pub(crate) fn fmt_mode(l: Complex64) -> String {
    if l.im.abs() > 1e-12 * l.norm() {
        format!("{} +- {}i", fmt_num(l.re), fmt_num(l.im.abs()))
    } else {
        fmt_num(l.re)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// All Schur paths (real Francis QR, complex QR and the QZ fallback)
    /// give `Z` unitary with `Z^H A Z` upper triangular.
    #[test]
    fn qr_and_qz_paths_agree_on_structure() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for n in [1, 4, 17, 40] {
            let a = Mat::from_fn(n, n, |_, _| Complex64::new(rng.random_range(-1.0..1.0), 0.0));
            let mut h = a.clone();
            let z_qr = hessenberg_qr::schur_in_place(&mut h).expect("QR converges");
            let re = Mat::from_fn(n, n, |i, j| a[(i, j)].re);
            let (_, z_fr, _) = francis_qr::schur(re.as_ref()).expect("Francis QR converges");
            for z in [z_qr, qz(a.as_ref()), z_fr] {
                let unit = (z.adjoint() * &z - Mat::<Complex64>::identity(n, n)).norm_l2();
                assert!(unit < 1e-13 * n as f64);
                let t = z.adjoint() * &a * &z;
                let lower: f64 = (0..n).flat_map(|j| (j + 1..n).map(move |i| (i, j))).map(|(i, j)| t[(i, j)].norm()).fold(0.0, f64::max);
                assert!(lower < 1e-13 * a.norm_l2(), "n={n}: {lower:e}");
            }
        }
    }
}
