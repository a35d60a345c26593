//! Discrete-time algebraic Riccati equation
//!
//! `A'XA - X - (A'XB + N)(R + B'XB)^-1 (B'XA + N') + Q = 0`,
//!
//! stabilising solution (all eigenvalues of `A - B K` strictly inside the unit
//! circle) with the gain `K = (R + B'XB)^-1 (B'XA + N')`.
//!
//! Method: after validation and PBH tests, the structure-preserving doubling
//! algorithm (SDA, Chu-Fan-Lin) on the cross-term-free form
//! `X = A_N' X (I + G X)^-1 A_N + Q_N`:
//! `A+ = A W^-1 A`, `G+ = G + A W^-1 G A'`, `H+ = H + A' H W^-1 A` with
//! `W = I + G H`, starting from `(A_N, G, Q_N)`; `H` converges quadratically
//! to `X`. SDA needs no inverse of `A` (singular `A` is fine). The result is
//! refined by Newton (Hewer) steps in correction form
//! (`Acl' D Acl - D + Res(X) = 0`, `X <- X + D`) kept while the residual
//! decreases.
//!
//! As for [`care`](crate::lti::care()), everything runs in the balanced state
//! coordinates of [`balance`](crate::lti::balance) and is mapped back; the
//! residual reported is that of the original equation.
//!
//! * `residual = ||Res||_F / (||Q||_F + (||A||_F^2 + 1) ||X||_F + ||(A'XB + N) K||_F)`
//! * `condition = ||H_d||_2 (||Q_N||_F + ||A_N||_F^2 ||X||_F (1 + ||G||_F ||X||_F)) / ||X||_F`
//!   where `Acl' H_d Acl - H_d + I = 0` (`||A_N||_F^2 ||H_d||_2` if `X = 0`).
//!
//! ```
//! use faer::mat;
//! use fullcar_core::lti::dare;
//!
//! // Scalar: a = 2, b = 1, q = 1, r = 1: x^2 - 4x - 1 = 0, x = 2 + sqrt 5.
//! let s = dare(mat![[2.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref(),
//!              mat![[1.0]].as_ref(), None).unwrap();
//! assert!((s.x[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
//! ```

use crate::error::{Error, Result};
use crate::lti::check;
use crate::lti::dense::mul;
use crate::lti::lyap::dlyap;
use crate::lti::riccati::{
    eigenvalues, ratio, solve, Equation, Eval, Problem, RiccatiMethod, RiccatiSolution, BOUNDARY_TOL,
};
use crate::lti::augmented::Augmented;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Solves the DARE (see the module docs) for the stabilising solution.
///
/// Shapes and requirements as [`care`](crate::lti::care()). Errors:
/// [`Error::NoSolution`] naming the mode when `(A, B)` is not stabilisable
/// (uncontrollable mode with `|lambda| >= 1`) or `(Q, A)` has an undetectable
/// mode on the unit circle, or when doubling does not converge;
/// [`Error::Numerical`] when the residual stays above 1e-6.
pub fn dare(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    n_cross: Option<MatRef<'_, f64>>,
) -> Result<RiccatiSolution> {
    let p = Problem::new(a, b, q, r, n_cross)?;
    let ps = p.scaled();
    let s1 = |s: f64| BOUNDARY_TOL * s.max(1.0);
    ps.require_well_posed(
        |l, s| l.norm() >= 1.0 - s1(s),
        |l, s| (l.norm() - 1.0).abs() <= s1(s),
        "on the unit circle",
        p.a_n.norm_l2(),
    )?;
    let (x0, method) = match doubling(ps.a_n.as_ref(), ps.g.as_ref(), ps.q_n.as_ref(), MAX_DOUBLING, DOUBLING_TOL) {
        Ok(x) if stabilising(&ps, x.as_ref())? => (x, RiccatiMethod::Doubling),
        _ => (hewer(&ps)?, RiccatiMethod::Hewer),
    };
    solve(&Dare(p), &Dare(ps), x0, method)
}

struct Dare(Problem);

impl Equation for Dare {
    fn problem(&self) -> &Problem {
        &self.0
    }

    fn evaluate(&self, x: MatRef<'_, f64>) -> Result<Eval> {
        let p = &self.0;
        let xb = x * &p.b;
        let s = &p.r + p.b.transpose() * &xb;
        let axbn = p.a.transpose() * &xb + &p.n;
        let k = s.partial_piv_lu().solve(axbn.transpose());
        let quad = &axbn * &k;
        let res = check::symmetrize((p.a.transpose() * x * &p.a - x - &quad + &p.q).as_ref());
        let na = p.a.norm_l2();
        let den = p.q.norm_l2() + (na * na + 1.0) * x.norm_l2() + quad.norm_l2();
        if !res.norm_l2().is_finite() {
            return Err(Error::Numerical("DARE residual is not finite".into()));
        }
        let rel = ratio(res.norm_l2(), den);
        Ok(Eval { rel, sharp: rel, k, res })
    }

    type Lin = Mat<f64>;

    fn prepare(&self, acl: MatRef<'_, f64>) -> Result<Self::Lin> {
        Ok(acl.to_owned())
    }

    fn closed_loop_lyap(&self, acl: &Self::Lin, rhs: MatRef<'_, f64>) -> Result<Mat<f64>> {
        Ok(dlyap(acl.transpose(), rhs)?.x)
    }

    fn poles(&self, _: &Self::Lin) -> Option<Vec<Complex64>> {
        None
    }

    fn condition_slope(&self, x_norm: f64) -> f64 {
        self.0.a_n.norm_l2().powi(2) * (1.0 + self.0.g.norm_l2() * x_norm)
    }

    fn stable(&self, l: Complex64) -> bool {
        l.norm() < 1.0
    }
}

/// Most doubling steps (each squares the convergence factor).
const MAX_DOUBLING: usize = 80;
/// Relative change of `H` at which doubling stops.
const DOUBLING_TOL: f64 = 1e-15;

/// Whether `K(X)` of the reduced problem stabilises `A_N`.
fn stabilising(p: &Problem, x: MatRef<'_, f64>) -> Result<bool> {
    let acl = &p.a_n - &p.b * reduced_gain(p, x);
    Ok(eigenvalues(acl.as_ref())?.iter().all(|l| l.norm() < 1.0))
}

/// `K = (R + B'XB)^-1 B'X A_N`, the gain of the cross-term-free problem.
fn reduced_gain(p: &Problem, x: MatRef<'_, f64>) -> Mat<f64> {
    let bx = p.b.transpose() * x;
    (&p.r + &bx * &p.b).partial_piv_lu().solve(&bx * &p.a_n)
}

/// Most Hewer iterations of the fallback.
const MAX_HEWER: usize = 100;

/// Fallback when `(Q_N, A_N)` has undetectable modes outside the unit circle
/// (doubling then converges to a non-stabilising solution): Hewer's
/// iteration `Acl' X Acl - X + Q_N + K'RK = 0`, `K <- K(X)`, which converges
/// monotonically to the stabilising solution from a stabilising gain; the
/// initial gain is that of the detectable problem with `Q_N + ||Q_N|| I + I`.
fn hewer(p: &Problem) -> Result<Mat<f64>> {
    let n = p.a.nrows();
    let shift = Mat::<f64>::identity(n, n) * faer::Scale(1.0 + p.q_n.norm_l2());
    let x_start = doubling(p.a_n.as_ref(), p.g.as_ref(), (&p.q_n + shift).as_ref(), MAX_DOUBLING, DOUBLING_TOL)?;
    let mut k = reduced_gain(p, x_start.as_ref());
    let mut x = x_start;
    for _ in 0..MAX_HEWER {
        let acl = &p.a_n - &p.b * &k;
        let rhs = check::symmetrize((&p.q_n + k.transpose() * &p.r * &k).as_ref());
        let x1 = dlyap(acl.transpose(), rhs.as_ref())?.x;
        let change = ratio((&x1 - &x).norm_l2(), x1.norm_l2());
        x = x1;
        k = reduced_gain(p, x.as_ref());
        if change <= 1e-14 {
            break;
        }
    }
    Ok(x)
}

/// SDA iteration from `(A, G, H)`, at most `max_steps` doublings, stopped
/// once the relative change of `H` is at most `tol` (convergence is
/// quadratic: the error after a step is about the square of its change);
/// returns `X = lim H_k` (also used by [`care`](crate::lti::care()) after
/// its Cayley transform).
pub(crate) fn doubling(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    h: MatRef<'_, f64>,
    max_steps: usize,
    tol: f64,
) -> Result<Mat<f64>> {
    let n = a.nrows();
    let (mut a, mut g, mut h) = (a.to_owned(), g.to_owned(), h.to_owned());
    // work matrices, reused by every step (products into place)
    let (mut t, mut dh, mut dg, mut a1) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
    let mut sys = Augmented::new(n, 2 * n);
    let mut change = f64::INFINITY;
    for _ in 0..max_steps {
        // W = I + G H; [W^-1 A, W^-1 G] by one elimination on [W | A G]
        mul(sys.a_mut(), g.as_ref(), h.as_ref());
        sys.add_to_diagonal(1.0);
        sys.set_rhs(0, a.as_ref());
        sys.set_rhs(n, g.as_ref());
        sys.eliminate();
        let x = sys.rhs();
        let (wa, wg) = (x.submatrix(0, 0, n, n), x.submatrix(0, n, n, n));
        // H+ = H + A' H W^-1 A first: once it has converged, G+ and A+
        // (not used any more) are not computed
        mul(t.as_mut(), h.as_ref(), wa);
        mul(dh.as_mut(), a.transpose(), t.as_ref());
        add_symmetrized(&mut h, &dh);
        change = ratio(dh.norm_l2(), h.norm_l2());
        if !change.is_finite() {
            break;
        }
        if change <= tol {
            return Ok(h);
        }
        // G+ = G + A W^-1 G A', A+ = A W^-1 A
        mul(t.as_mut(), wg, a.transpose());
        mul(dg.as_mut(), a.as_ref(), t.as_ref());
        mul(a1.as_mut(), a.as_ref(), wa);
        std::mem::swap(&mut a, &mut a1);
        add_symmetrized(&mut g, &dg);
        if a.norm_l2() == 0.0 {
            return Ok(h);
        }
    }
    if change <= 1e-8 {
        return Ok(h); // slow final convergence: Newton refinement finishes it
    }
    Err(Error::NoSolution(format!(
        "structure-preserving doubling did not converge (last relative change {change:e}): \
         the symplectic pencil has eigenvalues on or near the unit circle"
    )))
}

/// `m += (d + d') / 2`.
fn add_symmetrized(m: &mut Mat<f64>, d: &Mat<f64>) {
    let n = m.nrows();
    // entry (i, j) and (j, i) get the same increment (d_ij + d_ji = d_ji + d_ij)
    for j in 0..n {
        for i in 0..=j {
            let s = 0.5 * (d[(i, j)] + d[(j, i)]);
            m[(i, j)] += s;
            if i != j {
                m[(j, i)] += s;
            }
        }
    }
}
