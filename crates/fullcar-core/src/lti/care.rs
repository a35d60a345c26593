//! Continuous-time algebraic Riccati equation
//!
//! `A'X + XA - (XB + N) R^-1 (B'X + N') + Q = 0`,
//!
//! stabilising solution (all eigenvalues of `A - B K` in the open left half
//! plane) with the gain `K = R^-1 (B'X + N')`.
//!
//! Method: after validation and PBH tests, the state is scaled by a diagonal
//! matrix of powers of 2 that balances the Hamiltonian symplectically
//! (see [`balance`](crate::lti::balance)); the Schur
//! method (Laub) is applied to the Hamiltonian
//! `H = [[A_N, -G], [-Q_N, -A_N']]`: its complex Schur form is reordered so
//! that the `n` stable eigenvalues come first, the leading Schur vectors
//! `[U11; U21]` give `X = U21 U11^-1`. The solution is transformed back,
//! symmetrised and refined by Newton-Kleinman steps in correction form
//! (`Acl' D + D Acl + Res(X) = 0`, `X <- X + D`), kept only while the residual
//! decreases.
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
use crate::lti::dense::fro;
use crate::lti::lyap::BalancedSchur;
use crate::lti::riccati::{
    ratio, solve, Equation, Eval, Problem, RiccatiSolution, BOUNDARY_TOL,
};
use crate::lti::schur::{complex_schur, fmt_mode};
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
    let p = Problem::new(a, b, q, r, n_cross)?;
    let ps = p.scaled()?;
    ps.require_well_posed(
        |l, s| l.re >= -BOUNDARY_TOL * s,
        |l, s| l.re.abs() <= BOUNDARY_TOL * s,
        "on the imaginary axis",
    )?;
    let x0 = schur_method(&ps)?;
    solve(&Care(p), &Care(ps), x0)
}

struct Care(Problem);

impl Equation for Care {
    fn problem(&self) -> &Problem {
        &self.0
    }

    fn evaluate(&self, x: MatRef<'_, f64>) -> Result<Eval> {
        let p = &self.0;
        let xbn = x * &p.b + &p.n;
        let k = p.r_solve(xbn.transpose());
        let quad = &xbn * &k;
        let at_x = p.a.transpose() * x;
        let res = check::symmetrize((&at_x + at_x.transpose() - &quad + &p.q).as_ref());
        let den = fro(p.q.as_ref()) + 2.0 * fro(p.a.as_ref()) * fro(x) + fro(quad.as_ref());
        Ok(Eval { rel: ratio(fro(res.as_ref()), den), k, res })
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

    fn condition_slope(&self, x_norm: f64) -> f64 {
        2.0 * fro(self.0.a_n.as_ref()) + fro(self.0.g.as_ref()) * x_norm
    }

    fn stable(&self, l: Complex64) -> bool {
        l.re < 0.0
    }
}

/// Laub's Schur method on the Hamiltonian of `p` (already scaled).
fn schur_method(p: &Problem) -> Result<Mat<f64>> {
    let n = p.a.nrows();
    let h = hamiltonian(p.a_n.as_ref(), p.g.as_ref(), p.q_n.as_ref());
    let mut s = complex_schur(h.as_ref())?;
    let tol = BOUNDARY_TOL * fro(h.as_ref());
    if let Some(l) = s.eigenvalues().into_iter().find(|l| l.re.abs() <= tol) {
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
