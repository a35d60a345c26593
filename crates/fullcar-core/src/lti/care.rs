//! Continuous-time algebraic Riccati equation
//!
//! `A'X + XA - (XB + N) R^-1 (B'X + N') + Q = 0`,
//!
//! stabilising solution (all eigenvalues of `A - B K` in the open left half
//! plane) with the gain `K = R^-1 (B'X + N')`.
//!
//! Method: after validation the state is scaled by a diagonal matrix of
//! powers of 2 that balances the Hamiltonian symplectically (see
//! [`balance`](crate::lti::balance)). Fast path: the structure-preserving
//! doubling algorithm (SDA) after a Cayley transform of the Hamiltonian
//! `H = [[A_N, -G], [-Q_N, -A_N']]` (see `cayley_doubling`), refined by
//! Newton-Kleinman steps; its result is kept only if it is clean (status
//! `Solved`, closed-loop poles clear of the imaginary axis), which also
//! proves stabilisability and detectability. Otherwise (refused, not
//! converged, not clean) the robust path runs: PBH tests naming any
//! offending mode, then Laub's Schur method: the complex Schur form of `H`
//! is reordered so that the `n` stable eigenvalues come first, the leading
//! Schur vectors `[U11; U21]` give `X = U21 U11^-1`. Either solution is
//! symmetrised and refined by Newton-Kleinman steps in correction form
//! (`Acl' D + D Acl + Res(X) = 0`, `X <- X + D`), kept only while the residual
//! decreases. [`RiccatiSolution::method`] says which method was used;
//! [`care_schur`] runs the robust path alone.
//!
//! The whole computation (Schur method, refinement, closed-loop check,
//! condition estimate) runs in the scaled coordinates; `X` and `K` are mapped
//! back (`X = D^-1 X~ D^-1`, `K = K~ D^-1`), the reported residual is that of
//! the original equation (the status uses the worse of both).
//!
//! * `residual = ||Res||_F / (||Q||_F + 2 ||A||_F ||X||_F + ||(XB + N) K||_F)`
//! * `condition = ||H_c||_2 (||Q_N||_F + 2 ||A_N||_F ||X||_F + ||G||_F ||X||_F^2) / ||X||_F`
//!   where `Acl' H_c + H_c Acl + I = 0` (Byers / Kenney-Hewer estimate;
//!   `2 ||A_N||_F ||H_c||_2` if `X = 0`).
//!
//! ```
//! use faer::mat;
//! use fullcar_core::lti::care;
//!
//! // Double integrator, Q = I, R = 1: X = [[sqrt3, 1], [1, sqrt3]], K = [1, sqrt3].
//! let a = mat![[0.0, 1.0], [0.0, 0.0]];
//! let b = mat![[0.0], [1.0]];
//! let s = care(a.as_ref(), b.as_ref(), faer::Mat::<f64>::identity(2, 2).as_ref(),
//!              mat![[1.0]].as_ref(), None).unwrap();
//! assert!((s.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
//! assert!(s.residual < 1e-12);
//! ```

use crate::error::{Error, Result};
use crate::lti::balance::hamiltonian;
use crate::lti::check;
use crate::lti::dense::mul_add;
use crate::lti::lyap::BalancedSchur;
use crate::lti::dare::doubling;
use crate::lti::riccati::{
    ratio, solve, Equation, Eval, Problem, RiccatiMethod, RiccatiSolution, RiccatiStatus, BOUNDARY_TOL,
};
use crate::lti::schur::{complex_schur, fmt_mode};
use crate::lti::augmented::Augmented;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Solves the CARE (see the module docs) for the stabilising solution.
///
/// `a` is `n x n`, `b` `n x m`, `q` `n x n` symmetric PSD, `r` `m x m`
/// symmetric PD, `n_cross` (`N`) `n x m` with `[[Q, N], [N', R]]` PSD.
///
/// Errors: [`Error::Dimension`], [`Error::NonFinite`], [`Error::NotDefinite`]
/// for bad inputs; [`Error::NoSolution`] naming the mode when `(A, B)` is not
/// stabilisable or `(Q, A)` has an undetectable mode on the imaginary axis
/// (Hamiltonian eigenvalues on the axis); [`Error::Numerical`] when the
/// residual stays above 1e-6.
pub fn care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    n_cross: Option<MatRef<'_, f64>>,
) -> Result<RiccatiSolution> {
    let (original, scaled) = problems(Problem::new(a, b, q, r, n_cross)?)?;
    if let Some(s) = doubling_path(&original, &scaled) {
        return Ok(s);
    }
    schur_path(&original, &scaled)
}

/// The CARE by the Schur method only (no doubling attempt): the fallback
/// of [`care`], with the same inputs, results and errors. Useful as a
/// second method to cross-check [`care`].
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{care_schur, RiccatiMethod};
///
/// let s = care_schur(mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[3.0]].as_ref(),
///                    mat![[1.0]].as_ref(), None).unwrap();
/// assert!((s.x[(0, 0)] - 3.0).abs() < 1e-12); // x^2 - 2x - 3 = 0
/// assert_eq!(s.method, RiccatiMethod::Schur);
/// ```
pub fn care_schur(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    n_cross: Option<MatRef<'_, f64>>,
) -> Result<RiccatiSolution> {
    let (original, scaled) = problems(Problem::new(a, b, q, r, n_cross)?)?;
    schur_path(&original, &scaled)
}

/// The validated problem and its symplectically scaled twin.
fn problems(p: Problem) -> Result<(Care, Care)> {
    let ps = p.scaled();
    Ok((Care(p), Care(ps)))
}

/// PBH tests, Schur method, refinement: every error of [`care`] comes from here.
fn schur_path(original: &Care, scaled: &Care) -> Result<RiccatiSolution> {
    let unscaled = original.0.a_n.norm_l2();
    scaled.0.require_well_posed(
        |l, s| l.re >= -BOUNDARY_TOL * s,
        |l, s| l.re.abs() <= BOUNDARY_TOL * s,
        "on the imaginary axis",
        unscaled,
    )?;
    let x0 = schur_method(&scaled.0, unscaled)?;
    solve(original, scaled, x0, RiccatiMethod::Schur)
}

/// The fast path: doubling, refinement, and acceptance only of a clean
/// result (status [`Solved`](crate::lti::RiccatiStatus::Solved), every
/// closed-loop pole at least `BOUNDARY_TOL max(||A||, ||H||)` left of the
/// imaginary axis).
/// A stabilising solution with that margin proves what the PBH tests of the
/// Schur path check ((A, B) stabilisable, no undetectable mode on the axis:
/// such a mode would stay an eigenvalue of `A - B K`), so they are skipped.
/// `None` (refused, not converged, not clean) means: take the Schur path.
fn doubling_path(original: &Care, scaled: &Care) -> Option<RiccatiSolution> {
    let p = &scaled.0;
    let x0 = cayley_doubling(p, MAX_DOUBLING).ok()?;
    let s = solve(original, scaled, x0, RiccatiMethod::Doubling).ok()?;
    // the largest of the scales the Schur path's boundary tests use (PBH:
    // ||A||, ||A_N||; Hamiltonian eigenvalues: ||H||), so that no problem
    // that path rejects as on the axis is accepted here
    let (na, nan) = (p.a.norm_l2(), p.a_n.norm_l2());
    let nh = (2.0 * nan * nan + p.g.norm_l2().powi(2) + p.q_n.norm_l2().powi(2)).sqrt();
    let margin = BOUNDARY_TOL * na.max(nh);
    let clean = s.status == RiccatiStatus::Solved && s.closed_loop_poles.iter().all(|l| l.re < -margin);
    clean.then_some(s)
}

struct Care(Problem);

impl Equation for Care {
    fn problem(&self) -> &Problem {
        &self.0
    }

    fn evaluate(&self, x: MatRef<'_, f64>) -> Result<Eval> {
        let p = &self.0;
        let n = x.nrows();
        // products into place; the residual and its symmetric part in one
        // pass (fewer temporaries: each costs an aligned allocation)
        let mut xbn = p.n.clone();
        mul_add(xbn.as_mut(), x, p.b.as_ref(), 1.0);
        let k = p.r_solve(xbn.transpose());
        let mut quad = Mat::<f64>::zeros(n, n);
        mul_add(quad.as_mut(), xbn.as_ref(), k.as_ref(), 1.0);
        let mut at_x = Mat::<f64>::zeros(n, n);
        mul_add(at_x.as_mut(), p.a.transpose(), x, 1.0);
        // Res = A'X + X'A - quad + Q, then (Res + Res') / 2
        let r = |i: usize, j: usize| ((at_x[(i, j)] + at_x[(j, i)]) - quad[(i, j)]) + p.q[(i, j)];
        let res = Mat::from_fn(n, n, |i, j| 0.5 * (r(i, j) + r(j, i)));
        let (nq, nquad, nr) = (p.q.norm_l2(), quad.norm_l2(), res.norm_l2());
        let den = nq + 2.0 * p.a.norm_l2() * x.norm_l2() + nquad;
        let sharp = ratio(nr, nq + 2.0 * at_x.norm_l2() + nquad);
        Ok(Eval { rel: ratio(nr, den), sharp, k, res })
    }

    /// `Acl` and its balanced Schur form (shared by the refinement step and
    /// the condition estimate at the same `X`).
    type Lin = (Mat<f64>, BalancedSchur);

    fn prepare(&self, acl: MatRef<'_, f64>) -> Result<Self::Lin> {
        Ok((acl.to_owned(), BalancedSchur::new(acl)?))
    }

    fn closed_loop_lyap(&self, (acl, schur): &Self::Lin, rhs: MatRef<'_, f64>) -> Result<Mat<f64>> {
        Ok(schur.continuous(acl.as_ref(), rhs, true)?.x)
    }

    fn poles(&self, (_, schur): &Self::Lin) -> Option<Vec<Complex64>> {
        Some(schur.real_eigenvalues())
    }

    fn condition_slope(&self, x_norm: f64) -> f64 {
        2.0 * self.0.a_n.norm_l2() + self.0.g.norm_l2() * x_norm
    }

    fn stable(&self, l: Complex64) -> bool {
        l.re < 0.0
    }
}

/// Laub's Schur method on the Hamiltonian of `p` (already scaled);
/// `unscaled_norm` is `||A_N||_F` before scaling: an eigenvalue within the
/// tolerance `BOUNDARY_TOL ||H||` of the axis but not within
/// `BOUNDARY_TOL unscaled_norm` is on the axis only because `||H||` is huge
/// (e.g. a tiny R), and is reported as a badly scaled problem.
fn schur_method(p: &Problem, unscaled_norm: f64) -> Result<Mat<f64>> {
    let n = p.a.nrows();
    let h = hamiltonian(p.a_n.as_ref(), p.g.as_ref(), p.q_n.as_ref());
    let mut s = complex_schur(h.as_ref())?;
    let tol = BOUNDARY_TOL * h.norm_l2();
    if let Some(l) = s.eigenvalues().into_iter().find(|l| l.re.abs() <= tol) {
        if l.re.abs() > BOUNDARY_TOL * unscaled_norm {
            return Err(Error::NoSolution(format!(
                "the problem is too badly scaled to solve: the Hamiltonian's norm ||H|| = {:.3e} dwarfs its \
                 eigenvalue {} (|Re| below {BOUNDARY_TOL:e} ||H||), so its stable and unstable halves cannot be \
                 told apart; rescale the weights (e.g. R tiny against B' B)",
                h.norm_l2(),
                fmt_mode(l)
            )));
        }
        return Err(Error::NoSolution(format!(
            "the Hamiltonian has eigenvalue {} on the imaginary axis to working precision \
             (|Re| <= {BOUNDARY_TOL:e} ||H|| = {tol:.3e}): (Q, A) has an undetectable mode on the \
             imaginary axis, (A, B) an uncontrollable one, or the problem is too badly scaled \
             (e.g. R tiny against B' X B)",
            fmt_mode(l)
        )));
    }
    let k = s.reorder(|l| l.re < 0.0);
    if k != n {
        return Err(Error::Numerical(format!(
            "the Hamiltonian has {k} stable eigenvalues, expected {n}"
        )));
    }
    let u11 = s.z.as_ref().submatrix(0, 0, n, n);
    let u21 = s.z.as_ref().submatrix(n, 0, n, n);
    let sv = u11
        .singular_values()
        .map_err(|e| Error::Numerical(format!("SVD of U11: {e:?}")))?;
    let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
    if smin.is_nan() || smin <= 1e-13 {
        return Err(Error::NoSolution(format!(
            "numerically no stabilising solution: the stable invariant subspace of the \
             Hamiltonian is (nearly) not a graph, sigma_min(U11) = {smin:e}, so X would be \
             of order 1/sigma_min (extremely ill-conditioned or weakly stabilisable problem)"
        )));
    }
    let xh = u11.adjoint().partial_piv_lu().solve(u21.adjoint().to_owned());
    let x = Mat::from_fn(n, n, |i, j| xh[(j, i)].re); // X = (X^H)^H, real part

    Ok(check::symmetrize(x.as_ref()))
}

/// Most doubling steps of the fast path (each squares the convergence
/// factor; beyond this the closed loop is so close to the imaginary axis
/// that the Schur method is the better tool).
const MAX_DOUBLING: usize = 40;
/// Relative change at which doubling stops: the error after that step is
/// about its square, far below rounding (the residual is checked anyway).
const DOUBLING_TOL: f64 = 1e-9;
/// Smallest accepted `min |u_ii| / max |u_ii|` of the LU factors of the
/// Cayley transform (a cheap singularity test).
const PIVOT_TOL: f64 = 1e-12;

/// SDA for the CARE (Chu, Fan, Lin 2005): with `A_g = A_N - g I` and
/// `V = A_g + G A_g^-T Q_N`, the Cayley transform `(H - g I)^-1 (H + g I)`
/// of the Hamiltonian has the symplectic form of a DARE with
/// `E0 = I + 2g V^-1`, `G0 = 2g A_g^-1 G V^-T`, `H0 = 2g V^-1' Q_N A_g^-1`,
/// whose stabilising solution is that of the CARE; [`doubling`] solves it
/// (convergence factor `max |(l + g) / (l - g)|` over the closed-loop poles
/// `l`, squared each step). The shift `g = |det H|^(1 / 2n)` is the
/// geometric mean of the moduli of the Hamiltonian's eigenvalues, which
/// are the closed-loop poles and their mirror images. Refused (error) when
/// `H`, `A_g` or `V` is numerically singular or doubling does not converge
/// within `max_steps`.
fn cayley_doubling(p: &Problem, max_steps: usize) -> Result<Mat<f64>> {
    let (e0, g0, h0) = cayley(p)?;
    doubling(e0.as_ref(), g0.as_ref(), h0.as_ref(), max_steps, DOUBLING_TOL)
}

/// The Cayley-transformed symplectic triple `(E0, G0, H0)` of [`cayley_doubling`].
fn cayley(p: &Problem) -> Result<(Mat<f64>, Mat<f64>, Mat<f64>)> {
    let n = p.a.nrows();
    let refused = |what: &str| Error::Numerical(format!("CARE doubling refused: {what} is numerically singular"));
    let h = hamiltonian(p.a_n.as_ref(), p.g.as_ref(), p.q_n.as_ref());
    // ln |det H| from the pivots of one elimination (no right-hand side)
    let mut hs = Augmented::new(2 * n, 0);
    hs.set_a(h.as_ref());
    let hp = hs.eliminate();
    if !hp.well_conditioned(PIVOT_TOL) {
        return Err(refused("the Hamiltonian"));
    }
    let gamma = (hp.log_abs_det / (2 * n) as f64).exp();
    if !gamma.is_finite() || gamma <= 0.0 {
        return Err(refused("the Hamiltonian"));
    }
    // [A_g^-1 G, A_g^-1] from [A_g | G I], then V = A_g + G A_g^-T Q_N
    // (G A_g^-T = (A_g^-1 G)')
    let mut sys = Augmented::new(n, 2 * n);
    sys.set_a(p.a_n.as_ref());
    sys.add_to_diagonal(-gamma);
    sys.set_rhs(0, p.g.as_ref());
    sys.set_rhs_identity(n);
    if !sys.eliminate().well_conditioned(PIVOT_TOL) {
        return Err(refused("A_N - gamma I"));
    }
    let (mut agi_g, mut agi) = (Mat::zeros(n, n), Mat::zeros(n, n));
    sys.solution(0, agi_g.as_mut());
    sys.solution(n, agi.as_mut());
    let mut v = agi_g.transpose() * &p.q_n;
    for i in 0..n {
        v[(i, i)] -= gamma;
    }
    v += &p.a_n;
    // [V^-1, V^-1 G A_g^-T] by one elimination; V^-1 G A_g^-T = (A_g^-1 G V^-T)'
    sys.set_a(v.as_ref());
    sys.set_rhs_identity(0);
    sys.set_rhs(n, agi_g.transpose());
    if !sys.eliminate().well_conditioned(PIVOT_TOL) {
        return Err(refused("the Cayley matrix V"));
    }
    let two_g = 2.0 * gamma;
    let vm = sys.rhs(); // [V^-1, V^-1 G A_g^-T]: not overwritten any more
    let e0 = Mat::from_fn(n, n, |i, j| two_g * vm[(i, j)] + if i == j { 1.0 } else { 0.0 });
    let g0 = check::symmetrize(Mat::from_fn(n, n, |i, j| two_g * vm[(j, n + i)]).as_ref());
    // H0 = V^-T Q_N A_g^-1 by two products
    let h0 = vm.submatrix(0, 0, n, n).transpose() * (&p.q_n * &agi);
    let h0 = check::symmetrize(Mat::from_fn(n, n, |i, j| two_g * h0[(i, j)]).as_ref());
    Ok((e0, g0, h0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    /// An iteration cap too small for convergence refuses; the default cap
    /// reaches the Schur-method solution (lightly damped oscillator: the
    /// closed-loop poles are close to the axis relative to the shift).
    #[test]
    fn doubling_iteration_cap_and_agreement_with_schur() {
        let a = mat![[0.0, 1.0], [-100.0, -0.01]];
        let b = mat![[0.0], [1.0]];
        let q = Mat::<f64>::identity(2, 2);
        let p = Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), mat![[1.0]].as_ref(), None).unwrap();
        let p = p.scaled();
        assert!(cayley_doubling(&p, 2).is_err());
        let x = cayley_doubling(&p, MAX_DOUBLING).unwrap();
        let xs = schur_method(&p, a.norm_l2()).unwrap();
        assert!((&x - &xs).norm_l2() <= 1e-10 * xs.norm_l2(), "{x:?} vs {xs:?}");
    }

    /// A tiny R inflates the scaled problem and the Hamiltonian: a stable
    /// mode (-2, or an open-loop eigenvalue 2 of H) then falls within the
    /// boundary tolerance of the scaled norms. That is reported as a badly
    /// scaled problem (it said "undetectable mode -2 on the imaginary
    /// axis"); a genuine undetectable mode on the axis still is one.
    #[test]
    fn a_tiny_r_is_reported_as_bad_scaling_not_as_an_axis_mode() {
        let q = Mat::<f64>::identity(2, 2);
        for (a, b, r) in [
            (mat![[-1.0, 1.0], [0.0, -2.0]], mat![[0.0], [1.0]], 1e-300),
            (mat![[-1.0, 0.0], [0.0, -2.0]], mat![[1.0], [0.0]], 1e-30),
        ] {
            let err = care(a.as_ref(), b.as_ref(), q.as_ref(), mat![[r]].as_ref(), None).unwrap_err().to_string();
            assert!(err.contains("badly scaled") && !err.contains("undetectable mode"), "{err}");
        }
        let err = care(
            mat![[0.0, 0.0], [0.0, -1.0]].as_ref(),
            mat![[1.0], [1.0]].as_ref(),
            mat![[0.0, 0.0], [0.0, 1.0]].as_ref(),
            mat![[1.0]].as_ref(),
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("undetectable mode 0 on the imaginary axis"), "{err}");
    }
}
