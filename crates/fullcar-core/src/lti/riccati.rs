//! Shared part of the Riccati solvers [`care`](crate::lti::care()) and
//! [`dare`](crate::lti::dare()): the result type, the status, input validation,
//! the cross-term-free reduction, the PBH tests that name unstabilisable or
//! undetectable modes, and the Newton refinement loop.
//!
//! With a cross term `N` both equations are reduced to the form without it:
//! `A_N = A - B R^-1 N'`, `Q_N = Q - N R^-1 N'`, `G = B R^-1 B'`.

use crate::error::{Error, Result};
use crate::lti::balance::state_scaling;
use crate::lti::check;
use crate::lti::dense::{col_major_vec, mul_add};
use crate::lti::schur::{fmt_mode, to_complex};
use faer::linalg::solvers::{Llt, Solve};
use faer::{Mat, MatRef, Side};
use num_complex::Complex64;

/// How trustworthy a [`RiccatiSolution`] is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RiccatiStatus {
    /// Relative residual <= 1e-10 and condition estimate <= 1e12.
    Solved,
    /// Relative residual in (1e-10, 1e-6]: usable, but check it.
    /// (A residual above 1e-6 is an [`Error::Numerical`] instead.)
    SolvedInaccurate {
        /// The relative residual achieved.
        residual: f64,
    },
    /// Small residual, but the condition estimate exceeds 1e12, so the
    /// relative forward error of `X` may be as large as `condition * 1e-16`.
    IllConditioned {
        /// The condition estimate.
        condition: f64,
    },
}

/// Which algorithm produced the initial solution (before Newton refinement).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RiccatiMethod {
    /// Structure-preserving doubling (SDA): for CARE after a Cayley
    /// transform of the Hamiltonian, for DARE directly.
    Doubling,
    /// Laub's Schur method on the Hamiltonian (CARE fallback).
    Schur,
    /// Hewer's iteration (DARE fallback when doubling is refused).
    Hewer,
}

impl RiccatiMethod {
    /// Lower-case name (`"doubling"`, `"schur"`, `"hewer"`).
    pub fn name(self) -> &'static str {
        match self {
            RiccatiMethod::Doubling => "doubling",
            RiccatiMethod::Schur => "schur",
            RiccatiMethod::Hewer => "hewer",
        }
    }
}

/// The stabilising solution of an algebraic Riccati equation.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// The symmetric positive semidefinite stabilising solution `X`.
    pub x: Mat<f64>,
    /// The state-feedback gain `K` (`u = -K x`), see [`care`](crate::lti::care())
    /// and [`dare`](crate::lti::dare()) for its formula.
    pub k: Mat<f64>,
    /// Eigenvalues of `A - B K`.
    pub closed_loop_poles: Vec<Complex64>,
    /// Relative residual `||Res(X)||_F / (sum of the Frobenius norms of the
    /// terms of Res)`, formula given on each solver.
    pub residual: f64,
    /// Condition estimate (Kenney-Hewer style), formula given on each solver.
    pub condition: f64,
    /// Accuracy verdict.
    pub status: RiccatiStatus,
    /// Number of Newton refinement steps that were kept.
    pub refinement_steps: usize,
    /// The algorithm that produced the solution before refinement.
    pub method: RiccatiMethod,
}

/// Validated inputs plus the cross-term-free reduction.
pub(crate) struct Problem {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub q: Mat<f64>,
    pub r: Mat<f64>,
    pub n: Mat<f64>,
    pub a_n: Mat<f64>,
    pub q_n: Mat<f64>,
    pub g: Mat<f64>,
    /// Symplectic state scaling ([`state_scaling`]) of `(A_N, G, Q_N)`.
    pub d: Vec<f64>,
    r_llt: Llt<f64>,
}

/// Relative symmetry / semidefiniteness tolerance for the inputs.
const INPUT_TOL: f64 = 1e-10;
/// Relative tolerance of the PBH tests (smallest singular value).
const PBH_TOL: f64 = 1e-9;
/// Relative distance to the stability boundary counted as "on" it.
pub(crate) const BOUNDARY_TOL: f64 = 1e-8;

impl Problem {
    pub fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
        n: Option<MatRef<'_, f64>>,
    ) -> Result<Self> {
        let nx = check::square("A", a)?;
        if b.nrows() != nx {
            return Err(Error::Dimension(format!(
                "B must have {nx} rows (the order of A), got {}x{}",
                b.nrows(),
                b.ncols()
            )));
        }
        let nu = b.ncols();
        if nx == 0 || nu == 0 {
            return Err(Error::Dimension(format!(
                "A and B must have at least one state and one input, got A {nx}x{nx}, B {nx}x{nu}"
            )));
        }
        check::shape("Q", q, nx, nx)?;
        check::shape("R", r, nu, nu)?;
        let nm = n.map(|m| m.to_owned()).unwrap_or_else(|| Mat::zeros(nx, nu));
        check::shape("N", nm.as_ref(), nx, nu)?;
        for (name, m) in [("A", a), ("B", b), ("Q", q), ("R", r), ("N", nm.as_ref())] {
            check::finite(name, m)?;
        }
        check::positive_semidefinite("Q", q, INPUT_TOL)?;
        check::positive_definite("R", r, INPUT_TOL)?;
        let joint = Mat::from_fn(nx + nu, nx + nu, |i, j| match (i < nx, j < nx) {
            (true, true) => q[(i, j)],
            (true, false) => nm[(i, j - nx)],
            (false, true) => nm[(j, i - nx)],
            (false, false) => r[(i - nx, j - nx)],
        });
        if n.is_some() {
            check::positive_semidefinite("[[Q, N], [N', R]]", joint.as_ref(), INPUT_TOL)?;
        }
        Self::assemble(a.to_owned(), b.to_owned(), q.to_owned(), r.to_owned(), nm, None)
    }

    /// Builds the derived matrices; `d = None` computes the state scaling.
    fn assemble(
        a: Mat<f64>,
        b: Mat<f64>,
        q: Mat<f64>,
        r: Mat<f64>,
        n: Mat<f64>,
        d: Option<Vec<f64>>,
    ) -> Result<Self> {
        let r_llt = check::symmetrize(r.as_ref())
            .llt(Side::Lower)
            .map_err(|e| Error::NotDefinite(format!("R must be positive definite ({e:?})")))?;
        let rinv_nt = r_llt.solve(n.transpose());
        let rinv_bt = r_llt.solve(b.transpose());
        let a_n = &a - &b * &rinv_nt;
        let q_n = check::symmetrize((&q - &n * &rinv_nt).as_ref());
        let g = check::symmetrize((&b * &rinv_bt).as_ref());
        let d = d.unwrap_or_else(|| state_scaling(a_n.as_ref(), g.as_ref(), q_n.as_ref()));
        Ok(Problem { a, b, q, r, n, a_n, q_n, g, d, r_llt })
    }

    /// The problem in the scaled state `x = D x~` (`D = diag(d)`):
    /// `A~ = D^-1 A D`, `B~ = D^-1 B`, `Q~ = D Q D`, `N~ = D N`; its own
    /// scaling is the identity. The derived matrices are scaled the same
    /// way (`A_N~ = D^-1 A_N D`, `Q_N~ = D Q_N D`, `G~ = D^-1 G D^-1`, `R`
    /// and its factor unchanged): `d` holds powers of 2, so this gives the
    /// same bits as recomputing them from the scaled inputs (barring
    /// under- or overflow), without a second factorisation.
    pub fn scaled(&self) -> Self {
        let (d, nx) = (&self.d, self.a.nrows());
        // m~_ij = m_ij * col_j * row_i
        let scale = |m: &Mat<f64>, rows: &dyn Fn(usize) -> f64, cols: &dyn Fn(usize) -> f64| {
            Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * cols(j) * rows(i))
        };
        let (inv, one) = (|i: usize| 1.0 / d[i], |_| 1.0);
        let dd = |i: usize| d[i];
        Problem {
            a: scale(&self.a, &inv, &dd),
            b: scale(&self.b, &inv, &one),
            q: scale(&self.q, &dd, &dd),
            r: self.r.clone(),
            n: scale(&self.n, &dd, &one),
            a_n: scale(&self.a_n, &inv, &dd),
            q_n: scale(&self.q_n, &dd, &dd),
            g: scale(&self.g, &inv, &inv),
            d: vec![1.0; nx],
            r_llt: self.r_llt.clone(),
        }
    }

    /// `R^-1 m`.
    pub fn r_solve(&self, m: MatRef<'_, f64>) -> Mat<f64> {
        self.r_llt.solve(m)
    }

    /// Fails with a named mode unless `(A, B)` is stabilisable and `(Q_N, A_N)`
    /// has no unobservable mode on the stability boundary (call it on the
    /// [`scaled`](Self::scaled) problem, where the blocks have comparable size). `unstable(l, s)`
    /// says whether eigenvalue `l` is not strictly stable (`s` = `||A||_F`),
    /// `boundary(l, s)` whether it is on the boundary. `unscaled_norm` is
    /// `||A_N||_F` of the problem before scaling: a mode found on the
    /// boundary only against the scaled norm (`boundary(l, unscaled_norm)`
    /// false, e.g. -2 "on the imaginary axis" when R = 1e-300 inflates the
    /// scaled `A_N`) is reported as a badly scaled problem, not as an
    /// undetectable mode.
    pub fn require_well_posed(
        &self,
        unstable: impl Fn(Complex64, f64) -> bool,
        boundary: impl Fn(Complex64, f64) -> bool,
        region: &str,
        unscaled_norm: f64,
    ) -> Result<()> {
        if let Some(l) = uncontrollable_mode(self.a.as_ref(), self.b.as_ref(), &unstable)? {
            return Err(Error::NoSolution(format!(
                "(A, B) is not stabilisable: mode {} is uncontrollable",
                fmt_mode(l)
            )));
        }
        let at = self.a_n.transpose().to_owned();
        if let Some(l) = uncontrollable_mode(at.as_ref(), self.q_n.as_ref(), &boundary)? {
            if !boundary(l, unscaled_norm) {
                return Err(Error::NoSolution(format!(
                    "the problem is too badly scaled to decide detectability: mode {} of A is {region} only to the \
                     tolerance of the scaled problem (||A_N||_F = {:.3e} scaled, {unscaled_norm:.3e} as given); \
                     rescale the weights (e.g. R tiny against B' B)",
                    fmt_mode(l),
                    self.a_n.norm_l2()
                )));
            }
            return Err(Error::NoSolution(format!(
                "(Q, A) has an undetectable mode {} {region}: no stabilising solution exists",
                fmt_mode(l)
            )));
        }
        Ok(())
    }
}

/// Eigenvalues of `m` (empty for an empty matrix).
pub(crate) fn eigenvalues(m: MatRef<'_, f64>) -> Result<Vec<Complex64>> {
    if m.nrows() == 0 {
        return Ok(Vec::new());
    }
    m.eigenvalues().map_err(|e| Error::Numerical(format!("eigenvalues did not converge: {e:?}")))
}

/// [`eigenvalues`] by the crate's own real Francis QR (cheaper on small
/// matrices; conjugate pairs exact, positive imaginary part first), faer's
/// as the fallback.
fn fast_eigenvalues(m: MatRef<'_, f64>) -> Result<Vec<Complex64>> {
    match crate::lti::francis_qr::eigenvalues(m) {
        Some(l) => Ok(l),
        None => eigenvalues(m),
    }
}

/// The first eigenvalue `l` of `a` with `select(l)` for which
/// `[a - l I, b']` loses rank (PBH test), `b` scaled to the norm of `a`.
fn uncontrollable_mode(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    select: &impl Fn(Complex64, f64) -> bool,
) -> Result<Option<Complex64>> {
    let n = a.nrows();
    let na = a.norm_l2();
    let s = if na > 0.0 { na } else { 1.0 };
    let nb = b.norm_l2();
    let bs = if nb > 0.0 { s / nb } else { 1.0 };
    let ac = to_complex(a);
    for l in fast_eigenvalues(a)? {
        if l.im < 0.0 || !select(l, s) {
            continue;
        }
        let m = Mat::from_fn(n, n + b.ncols(), |i, j| {
            if j < n {
                ac[(i, j)] - if i == j { l } else { Complex64::new(0.0, 0.0) }
            } else {
                Complex64::new(b[(i, j - n)] * bs, 0.0)
            }
        });
        let sv = m
            .singular_values()
            .map_err(|e| Error::Numerical(format!("PBH test: SVD did not converge: {e:?}")))?;
        let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
        if smin <= PBH_TOL * s {
            return Ok(Some(l));
        }
    }
    Ok(None)
}

/// One evaluation of a Riccati equation at `X`.
pub(crate) struct Eval {
    /// The gain at `X`.
    pub k: Mat<f64>,
    /// The (symmetrised) residual matrix.
    pub res: Mat<f64>,
    /// The relative residual.
    pub rel: f64,
    /// The relative residual with the actual products in the denominator
    /// (`||A'X||` in place of `||A|| ||X||`; `>= rel`): sharper on badly
    /// scaled problems; the refinement runs on it.
    pub sharp: f64,
}

/// What distinguishes CARE from DARE in the refinement loop.
pub(crate) trait Equation {
    /// The validated problem.
    fn problem(&self) -> &Problem;
    /// Gain and residual at `x`.
    fn evaluate(&self, x: MatRef<'_, f64>) -> Result<Eval>;
    /// The closed-loop operator `L` at `Acl`, prepared (e.g. factored) once
    /// for several [`closed_loop_lyap`](Self::closed_loop_lyap) solves.
    type Lin;
    /// Prepares `L` for `acl`.
    fn prepare(&self, acl: MatRef<'_, f64>) -> Result<Self::Lin>;
    /// Solves the closed-loop equation `L(D) + rhs = 0` with
    /// `L(D) = Acl' D + D Acl` (CARE) resp. `Acl' D Acl - D` (DARE): the
    /// linearisation of the Riccati operator at the current `X`.
    fn closed_loop_lyap(&self, lin: &Self::Lin, rhs: MatRef<'_, f64>) -> Result<Mat<f64>>;
    /// The eigenvalues of `Acl` from the prepared operator, if it has them.
    fn poles(&self, lin: &Self::Lin) -> Option<Vec<Complex64>>;
    /// `s(||X||)` in `condition = ||H||_2 (||Q_N||_F / ||X||_F + s(||X||_F))`.
    fn condition_slope(&self, x_norm: f64) -> f64;
    /// Whether a closed-loop pole is strictly stable.
    fn stable(&self, l: Complex64) -> bool;
}

/// The condition estimate: `||H||_2 (||Q_N||_F / ||X||_F + s(||X||_F))` with
/// `L(H) + I = 0` (see [`Equation`]).
fn condition<E: Equation>(eq: &E, lin: &E::Lin, x: MatRef<'_, f64>) -> Result<f64> {
    let n = x.nrows();
    let h = norm2_sym(eq.closed_loop_lyap(lin, Mat::<f64>::identity(n, n).as_ref())?.as_ref())?;
    let nx = x.norm_l2();
    let qterm = if nx > 0.0 { (eq.problem().q_n.as_ref()).norm_l2() / nx } else { 0.0 };
    Ok(h * (qterm + eq.condition_slope(nx)))
}

/// Most Newton refinement steps.
const MAX_REFINE: usize = 4;
/// Relative residual at which refinement stops (rounding level).
const REFINE_TOL: f64 = 2.0 * f64::EPSILON;
/// The same for the sharp residual ([`Eval::sharp`]), whose rounding level
/// is a few ulps higher (its denominator has no triangle-inequality slack).
const SHARP_TOL: f64 = 8.0 * f64::EPSILON;

/// Refines `x0` (a solution of the `scaled` problem) by Newton steps kept
/// while the (sharp, see [`Eval`]) residual decreases, checks closed-loop stability, maps the
/// result back to the coordinates of `original` and classifies it. The
/// reported residual is that of the original equation; the status uses the
/// worse of the original and the scaled residual, the condition estimate is
/// that of the scaled problem; `method` is recorded in the result.
pub(crate) fn solve<E: Equation>(
    original: &E,
    scaled: &E,
    x0: Mat<f64>,
    method: RiccatiMethod,
) -> Result<RiccatiSolution> {
    let p = scaled.problem();
    let mut x = x0;
    let mut ev = scaled.evaluate(x.as_ref())?;
    let mut steps = 0;
    let mut acl = closed_loop(p, &ev.k);
    // the operator at the current X: used by the next step or, at the end,
    // by the condition estimate (so the last rejected step costs nothing more)
    let mut lin = scaled.prepare(acl.as_ref());
    while steps < MAX_REFINE && (ev.rel > REFINE_TOL || ev.sharp > SHARP_TOL) {
        let Ok(l) = &lin else { break };
        let Ok(d) = scaled.closed_loop_lyap(l, ev.res.as_ref()) else { break };
        let x1 = check::symmetrize((&x + &d).as_ref());
        let ev1 = scaled.evaluate(x1.as_ref())?;
        if ev1.sharp.is_nan() || ev1.sharp >= ev.sharp {
            break;
        }
        (x, ev, steps) = (x1, ev1, steps + 1);
        acl = closed_loop(p, &ev.k);
        lin = scaled.prepare(acl.as_ref());
    }
    let poles = match lin.as_ref().ok().and_then(|l| scaled.poles(l)) {
        Some(p) => p,
        None => fast_eigenvalues(acl.as_ref())?,
    };
    if let Some(l) = poles.iter().find(|l| !scaled.stable(**l)) {
        return Err(Error::NoSolution(format!(
            "no stabilising solution found: closed-loop pole {} is not stable \
             (the Riccati equation is ill-posed or too ill-conditioned)",
            fmt_mode(*l)
        )));
    }
    let condition = lin.and_then(|l| condition(scaled, &l, x.as_ref())).unwrap_or(f64::INFINITY);
    let d = &original.problem().d;
    let x = Mat::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] / (d[i] * d[j]));
    let k = Mat::from_fn(ev.k.nrows(), ev.k.ncols(), |i, j| ev.k[(i, j)] / d[j]);
    let residual = original.evaluate(x.as_ref())?.rel;
    let worst = residual.max(ev.rel);
    if worst.is_nan() || worst > 1e-6 {
        return Err(Error::Numerical(format!(
            "Riccati solution inaccurate: relative residual {worst:e}"
        )));
    }
    let status = if worst > 1e-10 {
        RiccatiStatus::SolvedInaccurate { residual: worst }
    } else if condition.is_nan() || condition > 1e12 {
        RiccatiStatus::IllConditioned { condition }
    } else {
        RiccatiStatus::Solved
    };
    Ok(RiccatiSolution { x, k, closed_loop_poles: poles, residual, condition, status, refinement_steps: steps, method })
}

/// `A - B K` (one product into a copy of `A`).
fn closed_loop(p: &Problem, k: &Mat<f64>) -> Mat<f64> {
    let mut acl = p.a.clone();
    mul_add(acl.as_mut(), p.b.as_ref(), k.as_ref(), -1.0);
    acl
}

/// Largest eigenvalue of a symmetric PSD matrix (its 2-norm), by power
/// iteration with the Rayleigh quotient (relative accuracy about 1e-6,
/// always a lower bound; an estimate is all the condition number needs),
/// the symmetric eigensolver if it does not settle. The start vector comes
/// from [`squared_start`], which makes a few iterations enough even when
/// the largest eigenvalues are close.
pub(crate) fn norm2_sym(h: MatRef<'_, f64>) -> Result<f64> {
    let h = check::symmetrize(h);
    let n = h.nrows();
    let hv = col_major_vec(h.as_ref());
    let col = |m: &Mat<f64>, j: usize| (0..n).map(|i| m[(i, j)]).collect::<Vec<f64>>();
    let mut v = match squared_start(h.as_ref()) {
        Some(m) => col(&m, largest_diagonal(m.as_ref())),
        None => col(&h, largest_diagonal(h.as_ref())),
    };
    let mut w = vec![0.0; n];
    let mut lam = 0.0f64;
    for _ in 0..200 {
        let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(nv > 0.0 && nv.is_finite()) {
            break;
        }
        v.iter_mut().for_each(|x| *x /= nv);
        // w = H v as a sum of columns (contiguous, vectorised)
        w.iter_mut().for_each(|x| *x = 0.0);
        for (hj, vj) in hv.chunks_exact(n).zip(&v) {
            w.iter_mut().zip(hj).for_each(|(wi, hij)| *wi += hij * vj);
        }
        let l1: f64 = v.iter().zip(&w).map(|(a, b)| a * b).sum();
        std::mem::swap(&mut v, &mut w);
        if (l1 - lam).abs() <= 1e-7 * l1.abs() {
            return Ok(l1.abs());
        }
        lam = l1;
    }
    let ev = h
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| Error::Numerical(format!("eigenvalues: {e:?}")))?;
    Ok(ev.iter().fold(0.0f64, |m, v| m.max(v.abs())))
}

/// Number of squarings in [`squared_start`].
const SQUARINGS: usize = 6;

/// `H^(2^SQUARINGS)` of a symmetric PSD `h`, normalised at every step (its
/// columns are dominated by the eigenvectors of the largest eigenvalue: the
/// eigenvalue ratios are raised to the power 64), or `None` if a norm
/// vanishes or is not finite (e.g. `h = 0`).
fn squared_start(h: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let n = h.nrows();
    let normalise = |m: &mut Mat<f64>| {
        let s = m.norm_l2();
        let ok = s > 0.0 && s.is_finite();
        if ok {
            *m *= faer::Scale(1.0 / s);
        }
        ok
    };
    let mut m = h.to_owned();
    let mut sq = Mat::<f64>::zeros(n, n);
    if !normalise(&mut m) {
        return None;
    }
    for _ in 0..SQUARINGS {
        faer::linalg::matmul::matmul(sq.as_mut(), faer::Accum::Replace, m.as_ref(), m.as_ref(), 1.0, faer::Par::Seq);
        if !normalise(&mut sq) {
            return None;
        }
        std::mem::swap(&mut m, &mut sq);
    }
    Some(m)
}

/// Index of the largest diagonal entry (the first of equal ones; its
/// column's Rayleigh quotient is at least `||H||_2 / n` for a PSD `H`).
fn largest_diagonal(h: MatRef<'_, f64>) -> usize {
    (0..h.nrows()).fold(0, |k, i| if h[(i, i)] > h[(k, k)] { i } else { k })
}

/// `num / den`, or `num` when `den` is 0.
pub(crate) fn ratio(num: f64, den: f64) -> f64 {
    if den > 0.0 { num / den } else { num }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    /// `||H||_2` of PSD matrices with known spectra (orthogonal similarity of
    /// a diagonal, so the exact value is the largest diagonal entry): a
    /// lower bound within 1e-6, also with nearly equal largest eigenvalues
    /// and a start column (largest diagonal) far from the top eigenvector.
    #[test]
    fn norm2_sym_against_known_spectra() {
        let n = 14;
        // orthogonal Q from the Householder reflector I - 2 u u' / u'u
        let u: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64 * 0.7).sin()).collect();
        let uu: f64 = u.iter().map(|x| x * x).sum();
        let q = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } - 2.0 * u[i] * u[j] / uu);
        for spectrum in [
            (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect::<Vec<_>>(),
            (0..n).map(|i| if i < 2 { 1.0 - 1e-2 * i as f64 } else { 0.9 }).collect(),
            (0..n).map(|i| if i < 2 { 1.0 - 1e-4 * i as f64 } else { 0.9 }).collect(),
            (0..n).map(|i| if i == n - 1 { 3.0e7 } else { 1e-3 * i as f64 }).collect(),
        ] {
            let d = Mat::from_fn(n, n, |i, j| if i == j { spectrum[i] } else { 0.0 });
            let h = &q * &d * q.transpose();
            let exact = spectrum.iter().copied().fold(0.0, f64::max);
            let est = norm2_sym(h.as_ref()).unwrap();
            // within 1e-6, or within the gap to the second eigenvalue if that is smaller
            let gap = exact - spectrum.iter().copied().filter(|&l| l < exact).fold(0.0, f64::max);
            let tol = (1e-6 * exact).max(0.1 * gap.min(1e-4 * exact));
            assert!(est <= exact * (1.0 + 1e-12) && est >= exact - tol, "{est} vs {exact}");
        }
        assert_eq!(norm2_sym(Mat::<f64>::zeros(3, 3).as_ref()).unwrap(), 0.0);
        assert!((norm2_sym(mat![[2.0, 1.0], [1.0, 2.0]].as_ref()).unwrap() - 3.0).abs() < 1e-6);
    }

    /// The scaled problem's derived matrices are exactly those recomputed
    /// from the scaled inputs (power-of-2 scaling commutes with the products).
    #[test]
    fn scaled_problem_equals_recomputed() {
        let a = mat![[0.0, 1.0, 0.0], [-1e4, -3.0, 2e3], [5.0, 0.0, -1e-2]];
        let b = mat![[0.0, 1.0], [1e3, 0.0], [0.0, 4e-2]];
        let q = mat![[1e6, 0.0, 1.0], [0.0, 1e-2, 0.0], [1.0, 0.0, 3.0]];
        let r = mat![[2.0, 0.5], [0.5, 1.0]];
        let nc = mat![[1.0, 0.0], [0.0, 1e-3], [0.1, 0.0]];
        let p = Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), Some(nc.as_ref())).unwrap();
        assert!(p.d.iter().any(|&x| x != 1.0), "test needs a nontrivial scaling: {:?}", p.d);
        let s = p.scaled();
        let recomputed = Problem::assemble(s.a.clone(), s.b.clone(), s.q.clone(), s.r.clone(), s.n.clone(), Some(vec![1.0; 3])).unwrap();
        assert_eq!(s.a_n, recomputed.a_n);
        assert_eq!(s.q_n, recomputed.q_n);
        assert_eq!(s.g, recomputed.g);
        assert_eq!(s.d, recomputed.d);
        let m = mat![[1.0, 2.0], [3.0, -1.0]];
        assert_eq!(s.r_solve(m.as_ref()), recomputed.r_solve(m.as_ref()));
    }
}
