//! Lyapunov equations by the Bartels-Stewart method on a Schur form.
//!
//! * [`lyap`] solves the continuous equation `A X + X A' + Q = 0`,
//! * [`dlyap`] solves the discrete (Stein) equation `A X A' - X + Q = 0`,
//!
//! (python-control conventions). `A` is first balanced by a diagonal
//! similarity `D^-1 A D` (powers of 2, [`balance`]); with `Q`
//! transformed to `D^-1 Q D^-1` the equation keeps its form and `X = D X~ D`.
//! Continuous: with the real Schur form `A = Q R Q'` (`R` quasi-triangular,
//! 1x1 and 2x2 diagonal blocks) and `Y = Q' X Q`, `C = Q' Q~ Q`, the equation
//! `R Y + Y R' = -C` is solved block column by block column from the last
//! one in real arithmetic (crate-internal `quasi_lyap`; the complex Schur form is the
//! fallback should the real iteration not converge). Discrete: with
//! `A = U T U^H` ([`complex_schur`]), `Y = U^H X U`, `C = U^H Q U`,
//! `T Y T^H - Y = -C` is solved column by column from the last one. The
//! solution is real and symmetric for real symmetric `Q`; the result is
//! symmetrised.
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
use crate::lti::balance::balance;
use crate::lti::check;
use crate::lti::riccati::ratio;
use crate::lti::schur::{complex_schur, complex_schur_cplx, fmt_mode, to_complex, ComplexSchur};
use crate::lti::{francis_qr, quasi_lyap};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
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

/// Solves the Sylvester equation `A X + X B = C` (scipy's
/// `solve_sylvester` convention) for `A` `m x m`, `B` `n x n`, `C` `m x n`.
///
/// With `A = U T1 U^H` and `B' = W T2 W^H` the equation becomes
/// `T1 Y + Y T2^H = U^H C W`, `X = U Y W^H`. The residual reported is
/// `||A X + X B - C||_F / ((||A||_F + ||B||_F) ||X||_F + ||C||_F)`.
/// Singular when `lambda_i(A) + lambda_j(B) = 0` ([`Error::NoSolution`]).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::sylvester;
///
/// let s = sylvester(mat![[1.0]].as_ref(), mat![[2.0, 0.0], [0.0, 3.0]].as_ref(),
///                   mat![[3.0, 8.0]].as_ref()).unwrap();
/// assert!((s.x[(0, 0)] - 1.0).abs() < 1e-15 && (s.x[(0, 1)] - 2.0).abs() < 1e-15);
/// ```
pub fn sylvester(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<LyapSolution> {
    let m = check::square("A", a)?;
    let n = check::square("B", b)?;
    check::shape("C", c, m, n)?;
    for (name, x) in [("A", a), ("B", b), ("C", c)] {
        check::finite(name, x)?;
    }
    let (sa, sb) = (complex_schur(a)?, complex_schur(b.transpose())?);
    let rhs = -(sa.z.adjoint() * to_complex(c) * &sb.z);
    let scale = a.norm_l2() + b.norm_l2();
    let y = triangular_solve(sa.t.as_ref(), sb.t.as_ref(), rhs.as_ref(), Kind::Continuous, scale)
        .map_err(|(li, lj)| {
            Error::NoSolution(format!(
                "the Sylvester equation A X + X B = C is singular: eigenvalue {} of A and {} of B \
                 satisfy lambda_i + lambda_j ~ 0",
                fmt_mode(li),
                fmt_mode(lj)
            ))
        })?;
    let xc = &sa.z * &y * sb.z.adjoint();
    let x = Mat::from_fn(m, n, |i, j| xc[(i, j)].re);
    let num = (a * &x + &x * b - c).norm_l2();
    let residual = ratio(num, scale * x.norm_l2() + c.norm_l2());
    if residual.is_nan() || residual > 1e-8 {
        return Err(Error::NoSolution(format!(
            "the Sylvester equation A X + X B = C is numerically singular (relative residual {residual:e})"
        )));
    }
    Ok(LyapSolution { x, residual })
}

fn solve(a: MatRef<'_, f64>, q: MatRef<'_, f64>, kind: Kind) -> Result<LyapSolution> {
    let n = check::square("A", a)?;
    check::shape("Q", q, n, n)?;
    check::finite("A", a)?;
    check::finite("Q", q)?;
    check::symmetric("Q", q, 1e-10)?;
    match kind {
        Kind::Continuous => BalancedSchur::new(a)?.continuous(a, q, false),
        Kind::Discrete => {
            let (d, ab) = balanced(a);
            let schur = complex_schur(ab.as_ref())?;
            let norm = ab.norm_l2();
            let (t, u) = (&schur.t, &schur.z);
            let qb = Mat::from_fn(n, n, |i, j| 0.5 * (q[(i, j)] + q[(j, i)]) / (d[i] * d[j]));
            let c = u.adjoint() * to_complex(qb.as_ref()) * u;
            let y = solve_triangular(t.as_ref(), c.as_ref(), kind, 1.0 + norm * norm)?;
            let xc = u * &y * u.adjoint();
            let x = check::symmetrize(Mat::from_fn(n, n, |i, j| xc[(i, j)].re * d[i] * d[j]).as_ref());
            checked(a, q, x, kind)
        }
    }
}

/// Parlett-Reinsch balancing `D^-1 A D` of `a` ([`balance`]): `(d, D^-1 A D)`.
fn balanced(a: MatRef<'_, f64>) -> (Vec<f64>, Mat<f64>) {
    let d = balance(a);
    let ab = Mat::from_fn(a.nrows(), a.nrows(), |i, j| a[(i, j)] * d[j] / d[i]);
    (d, ab)
}

/// The solution with its residual, or the error if the residual is too large.
fn checked(a: MatRef<'_, f64>, q: MatRef<'_, f64>, x: Mat<f64>, kind: Kind) -> Result<LyapSolution> {
    let residual = acceptable(residual(a, q, x.as_ref(), kind), kind)?;
    Ok(LyapSolution { x, residual })
}

/// `residual` if it is at most `1e-8`, else the error of a numerically
/// singular equation.
fn acceptable(residual: f64, kind: Kind) -> Result<f64> {
    if residual.is_nan() || residual > 1e-8 {
        return Err(Error::NoSolution(format!(
            "the {} Lyapunov equation is numerically singular (relative residual {residual:e})",
            if kind == Kind::Continuous { "continuous" } else { "discrete" }
        )));
    }
    Ok(residual)
}

/// The balanced Schur form `D^-1 A D = Q R Q'` of a (finite, square) `A`
/// for continuous Lyapunov equations, computed once and shared by several
/// equations in `A` or `A'` (the two gramians, the closed-loop equations of
/// a Riccati solver). `A'` needs no second form: `D A' D^-1 = Q R' Q'`.
/// `R` is the real quasi-triangular form ([`francis_qr::real_schur`]),
/// solved in real arithmetic ([`quasi_lyap`]); should the real iteration
/// not converge, the complex Schur form `U T U^H` ([`complex_schur_cplx`])
/// is used instead.
pub(crate) struct BalancedSchur {
    d: Vec<f64>,
    /// `||D^-1 A D||_F`.
    norm: f64,
    form: Form,
}

enum Form {
    /// Column-major quasi-triangular `R`, its diagonal blocks, orthogonal `Q`.
    Real { r: Vec<f64>, blocks: Vec<(usize, usize)>, q: Mat<f64> },
    Complex(ComplexSchur),
}

impl BalancedSchur {
    /// Balances `a` ([`balance`]) and computes the Schur form.
    pub(crate) fn new(a: MatRef<'_, f64>) -> Result<Self> {
        let n = check::square("A", a)?;
        check::finite("A", a)?;
        let (d, ab) = balanced(a);
        let norm = ab.norm_l2();
        let real = francis_qr::real_schur(ab.as_ref())
            .and_then(|(r, qv)| quasi_lyap::diagonal_blocks(n, &r).map(|blocks| (r, blocks, qv)));
        let form = match real {
            Some((r, blocks, qv)) => Form::Real { r, blocks, q: MatRef::from_column_major_slice(&qv, n, n).to_owned() },
            None => Form::Complex(complex_schur_cplx(to_complex(ab.as_ref()).as_ref())?),
        };
        Ok(BalancedSchur { d, norm, form })
    }

    /// The balancing scaling `D` (tests).
    #[cfg(test)]
    pub(crate) fn scaling(&self) -> &[f64] {
        &self.d
    }

    /// The eigenvalues of `A` (from the diagonal blocks of the form).
    pub(crate) fn eigenvalues(&self) -> Vec<Complex64> {
        match &self.form {
            Form::Real { r, .. } => francis_qr::quasi_eigenvalues(self.d.len(), r),
            Form::Complex(s) => s.eigenvalues(),
        }
    }

    /// The eigenvalues with conjugate pairs exactly conjugate, positive
    /// imaginary part first (the 2x2 blocks of the real form give them so;
    /// the complex fallback form: [`ComplexSchur::real_eigenvalues`]).
    pub(crate) fn real_eigenvalues(&self) -> Vec<Complex64> {
        match &self.form {
            Form::Real { r, .. } => francis_qr::quasi_eigenvalues(self.d.len(), r),
            Form::Complex(s) => s.real_eigenvalues(),
        }
    }

    /// Solves `A X + X A' + Q = 0` (`transposed = false`) or
    /// `A' X + X A + Q = 0` (`transposed = true`) for the `a` this form was
    /// computed from, `Q` symmetric (not re-checked).
    pub(crate) fn continuous(&self, a: MatRef<'_, f64>, q: MatRef<'_, f64>, transposed: bool) -> Result<LyapSolution> {
        let n = a.nrows();
        let w = |i: usize, j: usize| self.weight(i, j, transposed);
        let qb = self.scaled(q, transposed);
        let x = match &self.form {
            Form::Real { q: u, .. } => {
                let (y, _) = self.real_in_form(qb.as_ref(), transposed)?;
                // X = W U Y U' W, W = D (D^-1 transposed): column-major work
                // buffers (products into them: no temporaries)
                let (mut t1, mut cv) = (vec![0.0f64; n * n], vec![0.0f64; n * n]);
                mm(&mut t1, u.as_ref(), MatRef::from_column_major_slice(&y, n, n));
                mm(&mut cv, MatRef::from_column_major_slice(&t1, n, n), u.transpose());
                // symmetric part, scaled back
                Mat::from_fn(n, n, |i, j| 0.5 * (cv[j * n + i] + cv[i * n + j]) * w(i, j))
            }
            Form::Complex(schur) => {
                let rev = |i: usize| n - 1 - i;
                let scale = 2.0 * self.norm;
                let (t, u) = (&schur.t, &schur.z);
                let c = u.adjoint() * to_complex(qb.as_ref()) * u;
                let y = if transposed {
                    let tf = Mat::from_fn(n, n, |i, j| t[(rev(j), rev(i))].conj());
                    let cf = Mat::from_fn(n, n, |i, j| c[(rev(i), rev(j))]);
                    let yf = solve_triangular(tf.as_ref(), cf.as_ref(), Kind::Continuous, scale)?;
                    Mat::from_fn(n, n, |i, j| yf[(rev(i), rev(j))])
                } else {
                    solve_triangular(t.as_ref(), c.as_ref(), Kind::Continuous, scale)?
                };
                let xc = u * &y * u.adjoint();
                check::symmetrize(Mat::from_fn(n, n, |i, j| xc[(i, j)].re * w(i, j)).as_ref())
            }
        };
        checked(if transposed { a.transpose() } else { a }, q, x, Kind::Continuous)
    }

    /// The equation of [`Self::continuous`] left in this form's coordinates,
    /// for square-root balancing (whose product `Lo' Lc` is the same in any
    /// orthogonal coordinates): `Y` (symmetrised) with `X = W U Y U' W`,
    /// `W = D` (`transposed = false`) or `D^-1` ([`Self::from_form`] maps a
    /// factor of `Y` to one of `X`); the residual of `R Y + Y R' + C = 0`
    /// (`R' Y + Y R + C` transposed), `C = U' W^-1 Q W^-1 U`, relative to
    /// `2 ||R|| ||Y|| + ||C||`, is checked: above `1e-8` it is an error. This
    /// checks the solve in the form's coordinates, not the form itself (the
    /// Francis iteration is backward stable and its convergence checked
    /// where it runs): it is not the original-coordinate residual of
    /// [`Self::continuous`]. `None` for the complex fallback form (use
    /// [`Self::continuous`]).
    pub(crate) fn continuous_in_form(&self, q: MatRef<'_, f64>, transposed: bool) -> Result<Option<Mat<f64>>> {
        let Form::Real { r, .. } = &self.form else {
            return Ok(None);
        };
        let n = self.d.len();
        let (y, c) = self.real_in_form(self.scaled(q, transposed).as_ref(), transposed)?;
        let y = Mat::from_fn(n, n, |i, j| 0.5 * (y[j * n + i] + y[i * n + j]));
        // Y symmetric: Y R' = (R Y)'
        let rm = MatRef::from_column_major_slice(r, n, n);
        let mut p = vec![0.0f64; n * n];
        mm(&mut p, if transposed { rm.transpose() } else { rm }, y.as_ref());
        let res = Mat::from_fn(n, n, |i, j| p[j * n + i] + p[i * n + j] + c[j * n + i]);
        let cm = MatRef::from_column_major_slice(&c, n, n);
        acceptable(ratio(res.norm_l2(), 2.0 * self.norm * y.norm_l2() + cm.norm_l2()), Kind::Continuous)?;
        Ok(Some(y))
    }

    /// `W U F` for a factor `F` of a [`Self::continuous_in_form`] solution
    /// (`Y = F F'` gives `X = (W U F)(W U F)'`); `None` for the complex form.
    pub(crate) fn from_form(&self, f: MatRef<'_, f64>, transposed: bool) -> Option<Mat<f64>> {
        let Form::Real { q: u, .. } = &self.form else {
            return None;
        };
        let (n, k) = (self.d.len(), f.ncols());
        let mut uf = vec![0.0f64; n * k];
        mm(&mut uf, u.as_ref(), f);
        Some(Mat::from_fn(n, k, |i, j| {
            let (v, di) = (uf[j * n + i], self.d[i]);
            if transposed { v / di } else { v * di }
        }))
    }

    /// The symmetric part of `Q`, as the balanced equation sees it:
    /// `D^-1 Q D^-1` (`transposed = false`) or `D Q D`.
    fn scaled(&self, q: MatRef<'_, f64>, transposed: bool) -> Mat<f64> {
        let n = self.d.len();
        Mat::from_fn(n, n, |i, j| 0.5 * (q[(i, j)] + q[(j, i)]) / self.weight(i, j, transposed))
    }

    /// Entry `(i, j)` of the scaling between `X` and the balanced
    /// equation's solution: `d_i d_j` (`transposed = false`), `1 / (d_i d_j)`.
    fn weight(&self, i: usize, j: usize, transposed: bool) -> f64 {
        let (di, dj) = (self.d[i], self.d[j]);
        if transposed { 1.0 / (di * dj) } else { di * dj }
    }

    /// `(Y, C)` column-major for the real form: `C = U' Qb U` and `Y` of
    /// `R Y + Y R' + C = 0` (`R' Y + Y R + C = 0` transposed) for the scaled
    /// `qb` of [`Self::scaled`]. (Only called on [`Form::Real`].)
    fn real_in_form(&self, qb: MatRef<'_, f64>, transposed: bool) -> Result<(Vec<f64>, Vec<f64>)> {
        let Form::Real { r, blocks, q: u } = &self.form else {
            return Err(Error::Numerical("internal: the real Schur form was expected".into()));
        };
        let n = self.d.len();
        let rev = |i: usize| n - 1 - i;
        let (mut t1, mut cv) = (vec![0.0f64; n * n], vec![0.0f64; n * n]);
        mm(&mut t1, u.transpose(), qb);
        mm(&mut cv, MatRef::from_column_major_slice(&t1, n, n), u.as_ref());
        let tol = SINGULAR_TOL * 2.0 * self.norm;
        let singular_pair = |(li, lj)| singular(li, lj, Kind::Continuous);
        // A' X + X A + Q = 0: with the reversal J, J R' J is upper
        // quasi-triangular and the equation for J Y J has the first form
        let y = if transposed {
            // J M J (reversal of rows and columns) reverses the column-major vector;
            // column j of J R' J is row rev(j) of R, reversed
            let mut rf: Vec<f64> = Vec::with_capacity(n * n);
            for j in 0..n {
                rf.extend((0..n).map(|i| r[rev(j) + rev(i) * n]));
            }
            let bf: Vec<(usize, usize)> = blocks.iter().rev().map(|&(k0, s)| (n - k0 - s, s)).collect();
            let mut cf = cv.clone();
            cf.reverse();
            let mut yf = quasi_lyap::solve(n, &rf, &bf, &cf, tol).map_err(singular_pair)?;
            yf.reverse();
            yf
        } else {
            quasi_lyap::solve(n, r, blocks, &cv, tol).map_err(singular_pair)?
        };
        Ok((y, cv))
    }
}

/// `dst = l r`, `dst` column-major with `l.nrows() x r.ncols()` entries.
fn mm(dst: &mut [f64], l: MatRef<'_, f64>, r: MatRef<'_, f64>) {
    let (m, k) = (l.nrows(), r.ncols());
    matmul(MatMut::from_column_major_slice_mut(dst, m, k), Accum::Replace, l, r, 1.0, Par::Seq);
}

/// `T Y + Y T^H = -C` (continuous, Hermitian `C`) or `T Y T^H - Y = -C`.
fn solve_triangular(t: MatRef<'_, Complex64>, c: MatRef<'_, Complex64>, kind: Kind, scale: f64) -> Result<Mat<Complex64>> {
    match kind {
        Kind::Continuous => hermitian_solve(t, c, scale),
        Kind::Discrete => triangular_solve(t, t, c, kind, scale),
    }
    .map_err(|(li, lj)| singular(li, lj, kind))
}

/// [`triangular_solve`] for `T Y + Y T^H = -C` with Hermitian `C` (only its
/// upper triangle is read): `Y` is Hermitian, so column `j` is solved for
/// rows `0..=j` only, rows below taken from the columns already solved
/// (`y_ij = conj(y_ji)`); half the work.
fn hermitian_solve(
    t: MatRef<'_, Complex64>,
    c: MatRef<'_, Complex64>,
    scale: f64,
) -> std::result::Result<Mat<Complex64>, (Complex64, Complex64)> {
    let n = t.nrows();
    let zero = Complex64::new(0.0, 0.0);
    let tv: Vec<Complex64> = crate::lti::dense::col_major_vec(t);
    let mut y = vec![zero; n * n];
    let mut r = vec![zero; n];
    let tol = SINGULAR_TOL * scale;
    for j in (0..n).rev() {
        let d = tv[j + j * n].conj();
        let rj = &mut r[..=j];
        for (i, ri) in rj.iter_mut().enumerate() {
            *ri = -c[(i, j)];
        }
        for k in j + 1..n {
            // -sum_k conj(t_jk) y_k (rows 0..=j) and the known rows y_kj = conj(y_jk)
            let w = tv[j + k * n].conj();
            let ykj = y[j + k * n].conj();
            y[k + j * n] = ykj;
            let (yk, tk) = (&y[k * n..k * n + j + 1], &tv[k * n..k * n + j + 1]);
            for ((ri, yik), tik) in rj.iter_mut().zip(yk).zip(tk) {
                *ri -= w * yik + tik * ykj;
            }
        }
        for i in (0..=j).rev() {
            let pivot = tv[i + i * n] + d;
            if pivot_too_small(pivot, tol) {
                return Err((tv[i + i * n], d));
            }
            let yi = r[i] / pivot;
            y[i + j * n] = yi;
            r[..i].iter_mut().zip(&tv[i * n..i * n + i]).for_each(|(rk, tki)| *rk -= tki * yi);
        }
    }
    Ok(Mat::from_fn(n, n, |i, j| y[i + j * n]))
}

/// Solves `T1 Y + Y T2^H = -C` (continuous) or `T1 Y T2^H - Y = -C`
/// (discrete) for upper triangular `T1` (`m x m`), `T2` (`n x n`). Column `j`
/// satisfies `(alpha T1 + beta I) y_j = rhs_j` with `d = conj(t2_jj)` and
/// continuous: `alpha = 1, beta = d, rhs = -c_j - s`,
/// discrete: `alpha = d, beta = -1, rhs = -c_j - T1 s`,
/// where `s = sum_{k > j} conj(t2_jk) y_k`. `scale` sets the singularity
/// threshold of the pivots; a zero pivot returns the pair `(t1_ii, d)`.
fn triangular_solve(
    t1: MatRef<'_, Complex64>,
    t2: MatRef<'_, Complex64>,
    c: MatRef<'_, Complex64>,
    kind: Kind,
    scale: f64,
) -> std::result::Result<Mat<Complex64>, (Complex64, Complex64)> {
    let (m, n) = (t1.nrows(), t2.nrows());
    let zero = Complex64::new(0.0, 0.0);
    let one = Complex64::new(1.0, 0.0);
    // column-major copies: the recurrences below run down contiguous columns
    let t1v: Vec<Complex64> = (0..m * m).map(|k| t1[(k % m, k / m)]).collect();
    let col = |k: usize| &t1v[k * m..(k + 1) * m];
    let mut y = vec![zero; m * n];
    let (mut s, mut r) = (vec![zero; m], vec![zero; m]);
    let tol = SINGULAR_TOL * scale;
    for j in (0..n).rev() {
        let d = t2[(j, j)].conj();
        s.iter_mut().for_each(|si| *si = zero);
        for k in j + 1..n {
            let w = t2[(j, k)].conj();
            s.iter_mut().zip(&y[k * m..(k + 1) * m]).for_each(|(si, yk)| *si += w * yk);
        }
        let (alpha, beta) = match kind {
            Kind::Continuous => (one, d),
            Kind::Discrete => {
                // s <- T1 s
                r.iter_mut().for_each(|ri| *ri = zero);
                for (k, sk) in s.iter().enumerate() {
                    r[..=k].iter_mut().zip(col(k)).for_each(|(ri, tik)| *ri += tik * sk);
                }
                std::mem::swap(&mut s, &mut r);
                (d, -one)
            }
        };
        for (i, ri) in r.iter_mut().enumerate() {
            *ri = -c[(i, j)] - s[i];
        }
        for i in (0..m).rev() {
            let pivot = alpha * t1v[i + i * m] + beta;
            if pivot_too_small(pivot, tol) {
                return Err((t1v[i + i * m], d));
            }
            let yi = r[i] / pivot;
            y[i + j * m] = yi;
            let f = alpha * yi;
            r[..i].iter_mut().zip(col(i)).for_each(|(rk, tki)| *rk -= tki * f);
        }
    }
    Ok(Mat::from_fn(m, n, |i, j| y[i + j * m]))
}

/// Whether `|pivot| <= tol` (or `pivot` is NaN): by the squared modulus
/// where that cannot under- or overflow, else by the modulus itself.
#[inline(always)]
fn pivot_too_small(pivot: Complex64, tol: f64) -> bool {
    let p2 = pivot.norm_sqr();
    if (1e-280..=1e280).contains(&p2) {
        p2 <= tol * tol
    } else {
        !(pivot.norm() > tol)
    }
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

/// The relative residual documented on [`LyapSolution::residual`] (`x` symmetric).
fn residual(a: MatRef<'_, f64>, q: MatRef<'_, f64>, x: MatRef<'_, f64>, kind: Kind) -> f64 {
    let (na, nx, nq) = (a.norm_l2(), x.norm_l2(), q.norm_l2());
    let (r, den) = match kind {
        // X is symmetric: X A' = (A X)'
        Kind::Continuous => {
            let ax = a * x;
            let r = Mat::from_fn(q.nrows(), q.ncols(), |i, j| ax[(i, j)] + ax[(j, i)] + q[(i, j)]);
            (r, 2.0 * na * nx + nq)
        }
        Kind::Discrete => (a * x * a.transpose() - x + q, (na * na + 1.0) * nx + nq),
    };
    ratio(r.norm_l2(), den)
}
