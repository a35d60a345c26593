//! Lyapunov equations by the Bartels-Stewart method on the complex Schur form.
//!
//! * [`lyap`] solves the continuous equation `A X + X A' + Q = 0`,
//! * [`dlyap`] solves the discrete (Stein) equation `A X A' - X + Q = 0`,
//!
//! (python-control conventions). `A` is first balanced by a diagonal
//! similarity `D^-1 A D` (powers of 2, [`balance`]); with `Q`
//! transformed to `D^-1 Q D^-1` the equation keeps its form and `X = D X~ D`.
//! With `A = U T U^H` ([`complex_schur`]) and
//! `Y = U^H X U`, `C = U^H Q U` the equations become triangular,
//! `T Y + Y T^H = -C` resp. `T Y T^H - Y = -C`, and are solved column by
//! column from the last one. The solution is real and symmetric for real
//! symmetric `Q`; the result is symmetrised.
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
use crate::lti::dense::fro;
use crate::lti::riccati::ratio;
use crate::lti::schur::{complex_schur, fmt_mode, to_complex, ComplexSchur};
use faer::{Mat, MatRef};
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
    BalancedSchur::new(a)?.solve(a, q, kind, false)
}

/// The balanced complex Schur form `D^-1 A D = U T U^H` of a (finite,
/// square) `A`, computed once and shared by several Lyapunov equations in
/// `A` or `A'` (the two gramians, the closed-loop equations of a Riccati
/// solver). `A'` needs no second form: `D A' D^-1 = U T^H U^H`.
pub(crate) struct BalancedSchur {
    d: Vec<f64>,
    /// `||D^-1 A D||_F`.
    norm: f64,
    schur: ComplexSchur,
}

impl BalancedSchur {
    /// Balances `a` ([`balance`]) and computes the complex Schur form.
    pub(crate) fn new(a: MatRef<'_, f64>) -> Result<Self> {
        let n = a.nrows();
        let d = balance(a);
        let ab = Mat::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
        let schur = complex_schur(ab.as_ref())?;
        Ok(BalancedSchur { d, norm: fro(ab.as_ref()), schur })
    }

    /// The eigenvalues of `A` (diagonal of `T`).
    pub(crate) fn eigenvalues(&self) -> Vec<Complex64> {
        self.schur.eigenvalues()
    }

    /// The eigenvalues with conjugate pairs made exact
    /// ([`ComplexSchur::real_eigenvalues`]).
    pub(crate) fn real_eigenvalues(&self) -> Vec<Complex64> {
        self.schur.real_eigenvalues()
    }

    /// Solves `A X + X A' + Q = 0` (`transposed = false`) or
    /// `A' X + X A + Q = 0` (`transposed = true`) for the `a` this form was
    /// computed from, `Q` symmetric (not re-checked), continuous kind only.
    pub(crate) fn continuous(&self, a: MatRef<'_, f64>, q: MatRef<'_, f64>, transposed: bool) -> Result<LyapSolution> {
        self.solve(a, q, Kind::Continuous, transposed)
    }

    /// See [`continuous`](Self::continuous); `transposed` only for the continuous kind.
    fn solve(&self, a: MatRef<'_, f64>, q: MatRef<'_, f64>, kind: Kind, transposed: bool) -> Result<LyapSolution> {
        let n = a.nrows();
        let (d, t, u) = (&self.d, &self.schur.t, &self.schur.z);
        let scale = match kind {
            Kind::Continuous => 2.0 * self.norm,
            Kind::Discrete => 1.0 + self.norm * self.norm,
        };
        // A X + X A' + Q = 0: X = D Y D, Q~ = D^-1 Q D^-1, equation in T, T^H.
        // A' X + X A + Q = 0: X = D^-1 Y D^-1, Q~ = D Q D, equation in T^H, T;
        // with the reversal J, J T^H J is upper triangular and the equation
        // for J W J (W = U^H Y U) has the first form.
        let w = |i: usize, j: usize| if transposed { 1.0 / (d[i] * d[j]) } else { d[i] * d[j] };
        // the symmetric part of Q (the solution is then Hermitian, computed by halves)
        let qb = Mat::from_fn(n, n, |i, j| 0.5 * (q[(i, j)] + q[(j, i)]) / w(i, j));
        let c = u.adjoint() * to_complex(qb.as_ref()) * u;
        let y = if transposed {
            let r = |i: usize| n - 1 - i;
            let tf = Mat::from_fn(n, n, |i, j| t[(r(j), r(i))].conj());
            let cf = Mat::from_fn(n, n, |i, j| c[(r(i), r(j))]);
            let yf = solve_triangular(tf.as_ref(), cf.as_ref(), kind, scale)?;
            Mat::from_fn(n, n, |i, j| yf[(r(i), r(j))])
        } else {
            solve_triangular(t.as_ref(), c.as_ref(), kind, scale)?
        };
        let xc = u * &y * u.adjoint();
        let x = check::symmetrize(Mat::from_fn(n, n, |i, j| xc[(i, j)].re * w(i, j)).as_ref());
        let at = if transposed { a.transpose() } else { a };
        let residual = residual(at, q, x.as_ref(), kind);
        if residual.is_nan() || residual > 1e-8 {
            return Err(Error::NoSolution(format!(
                "the {} Lyapunov equation is numerically singular (relative residual {residual:e})",
                if kind == Kind::Continuous { "continuous" } else { "discrete" }
            )));
        }
        Ok(LyapSolution { x, residual })
    }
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
    let tv: Vec<Complex64> = (0..n * n).map(|k| t[(k % n, k / n)]).collect();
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
            let p2 = pivot.norm_sqr();
            let small = if (1e-280..=1e280).contains(&p2) { p2 <= tol * tol } else { !(pivot.norm() > tol) };
            if small {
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
            let p2 = pivot.norm_sqr();
            let small = if (1e-280..=1e280).contains(&p2) { p2 <= tol * tol } else { !(pivot.norm() > tol) };
            if small {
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

/// The relative residual documented on [`LyapSolution::residual`].
fn residual(a: MatRef<'_, f64>, q: MatRef<'_, f64>, x: MatRef<'_, f64>, kind: Kind) -> f64 {
    let (na, nx, nq) = (fro(a), fro(x), fro(q));
    let (r, den) = match kind {
        Kind::Continuous => (a * x + x * a.transpose() + q, 2.0 * na * nx + nq),
        Kind::Discrete => (a * x * a.transpose() - x + q, (na * na + 1.0) * nx + nq),
    };
    ratio(fro(r.as_ref()), den)
}
