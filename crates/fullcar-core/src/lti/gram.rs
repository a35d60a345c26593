//! Controllability and observability gramians and their square-root factors.

use super::dense::validate;
use super::lyap::BalancedSchur;
use super::schur::fmt_mode;
use super::StateSpace;
use crate::error::{Error, Result};
use faer::{Mat, MatRef, Side};

/// Which gramian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramKind {
    /// `P`: `A P + P A' + B B' = 0`.
    Controllability,
    /// `Q`: `A' Q + Q A + C' C = 0`.
    Observability,
}

/// The gramian of `(A, M)` where `M = B` (controllability) or `M = C`
/// (observability); `A` must have all poles in `Re < 0`.
pub(crate) fn gram_of(a: MatRef<'_, f64>, m: MatRef<'_, f64>, kind: GramKind) -> Result<Mat<f64>> {
    let schur = stable_schur(a)?;
    gram_with(&schur, a, m, kind)
}

/// The gramian of a discrete-time `(A, M)` (`M = B` or `C`), `A` with all
/// poles inside the unit circle: the Stein equation `A P A' - P + B B' = 0`
/// (controllability) or `A' Q A - Q + C' C = 0` (observability), by
/// [`dlyap`](crate::lti::dlyap()).
pub(crate) fn discrete_gram_of(a: MatRef<'_, f64>, m: MatRef<'_, f64>, kind: GramKind) -> Result<Mat<f64>> {
    if let Some(p) = super::dense::eigenvalues("A", a)?.into_iter().find(|p| p.norm() >= 1.0) {
        return Err(Error::NoSolution(format!(
            "discrete-time gramians need a stable system: pole {} has |z| >= 1",
            fmt_mode(p)
        )));
    }
    let sol = match kind {
        GramKind::Controllability => super::lyap::dlyap(a, (m * m.transpose()).as_ref())?,
        GramKind::Observability => super::lyap::dlyap(a.transpose(), (m.transpose() * m).as_ref())?,
    };
    Ok(sol.x)
}

/// The balanced Schur form of `A` for [`gram_with`], or the error naming a
/// pole with `Re >= 0` (from the Schur diagonal).
pub(crate) fn stable_schur(a: MatRef<'_, f64>) -> Result<BalancedSchur> {
    let schur = BalancedSchur::new(a)?;
    if let Some(p) = schur.eigenvalues().into_iter().find(|p| p.re >= 0.0) {
        return Err(Error::NoSolution(format!(
            "gramians need a stable system: pole {} has Re >= 0",
            fmt_mode(p)
        )));
    }
    Ok(schur)
}

/// [`gram_of`] with the Schur form of `A` (from [`stable_schur`]) given:
/// both gramians share one form.
pub(crate) fn gram_with(schur: &BalancedSchur, a: MatRef<'_, f64>, m: MatRef<'_, f64>, kind: GramKind) -> Result<Mat<f64>> {
    let sol = match kind {
        GramKind::Controllability => schur.continuous(a, (m * m.transpose()).as_ref(), false)?,
        GramKind::Observability => schur.continuous(a, (m.transpose() * m).as_ref(), true)?,
    };
    Ok(sol.x)
}

/// Square-root factors of both gramians of a stable `(A, B, C)` for
/// balancing. With the real Schur form `D^-1 A D = U R U'` they stay in its
/// coordinates: `Fc Fc' = Yc`, `Fo Fo' = Yo` (the gramians' equations in
/// `R`, see [`BalancedSchur::continuous_in_form`]); as `P = D U Yc U' D` and
/// `Q = D^-1 U Yo U' D^-1`, `Lc = D U Fc` and `Lo = D^-1 U Fo` are factors of
/// `P` and `Q`, and `Lo' Lc = Fo' U' U Fc = Fo' Fc`: the Hankel singular
/// values need no transformation back (`hsvd`: two products per gramian
/// fewer; `balred` maps each factor back with one, [`Self::original`]).
/// With the complex fallback form, `Fc`, `Fo` are factors of `P`, `Q`.
pub(crate) struct BalancingFactors {
    pub(crate) fc: Mat<f64>,
    pub(crate) fo: Mat<f64>,
    in_form: bool,
}

impl BalancingFactors {
    /// The factors for `(a, b, c)`, `schur` the balanced Schur form of `a`.
    pub(crate) fn new(schur: &BalancedSchur, a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<Self> {
        let (qc, qo) = (b * b.transpose(), c.transpose() * c);
        match (schur.continuous_in_form(qc.as_ref(), false)?, schur.continuous_in_form(qo.as_ref(), true)?) {
            (Some(yc), Some(yo)) => {
                Ok(BalancingFactors { fc: sqrt_factor(yc.as_ref())?, fo: sqrt_factor(yo.as_ref())?, in_form: true })
            }
            _ => {
                let p = schur.continuous(a, qc.as_ref(), false)?.x;
                let q = schur.continuous(a, qo.as_ref(), true)?.x;
                Ok(BalancingFactors { fc: sqrt_factor(p.as_ref())?, fo: sqrt_factor(q.as_ref())?, in_form: false })
            }
        }
    }

    /// The factors of the discrete-time gramians of a stable `(a, b, c)`
    /// (Stein equations, [`discrete_gram_of`]), in the original coordinates.
    pub(crate) fn discrete(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<Self> {
        let p = discrete_gram_of(a, b, GramKind::Controllability)?;
        let q = discrete_gram_of(a, c, GramKind::Observability)?;
        Ok(BalancingFactors { fc: sqrt_factor(p.as_ref())?, fo: sqrt_factor(q.as_ref())?, in_form: false })
    }

    /// `(Lc, Lo)` with `P = Lc Lc'`, `Q = Lo Lo'` (and `Lo' Lc = Fo' Fc`).
    pub(crate) fn original(self, schur: &BalancedSchur) -> Result<(Mat<f64>, Mat<f64>)> {
        if !self.in_form {
            return Ok((self.fc, self.fo));
        }
        match (schur.from_form(self.fc.as_ref(), false), schur.from_form(self.fo.as_ref(), true)) {
            (Some(lc), Some(lo)) => Ok((lc, lo)),
            _ => Err(Error::Numerical("internal: gramian factors without their real Schur form".into())),
        }
    }
}

/// The controllability gramian `P` (`A P + P A' + B B' = 0`) or the
/// observability gramian `Q` (`A' Q + Q A + C' C = 0`) of a stable
/// continuous-time system, by the Bartels-Stewart method of [`lyap()`](crate::lti::lyap()) (python-control's `gram`
/// with `'c'` / `'o'`). For a discrete-time system (`dt_s = Some(_)`) the
/// Stein equations `A P A' - P + B B' = 0`, `A' Q A - Q + C' C = 0` by
/// [`dlyap()`](crate::lti::dlyap()) (python-control's, SLICOT `SB03MD`
/// with `DICO = 'D'`).
///
/// Errors: a pole with `Re >= 0` (discrete: `|z| >= 1`;
/// [`Error::NoSolution`] naming it), invalid matrices.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{gram, GramKind, StateSpace};
/// // dx/dt = -x + u: P = 1/2
/// let sys = StateSpace::new(mat![[-1.0]], mat![[1.0]], mat![[2.0]], mat![[0.0]]).unwrap();
/// assert!((gram(&sys, GramKind::Controllability).unwrap()[(0, 0)] - 0.5).abs() < 1e-15);
/// assert!((gram(&sys, GramKind::Observability).unwrap()[(0, 0)] - 2.0).abs() < 1e-15);
/// ```
pub fn gram(sys: &StateSpace, kind: GramKind) -> Result<Mat<f64>> {
    validate(sys)?;
    if sys.dt_s.is_some() {
        let m = if kind == GramKind::Controllability { sys.b.as_ref() } else { sys.c.as_ref() };
        return discrete_gram_of(sys.a.as_ref(), m, kind);
    }
    match kind {
        GramKind::Controllability => gram_of(sys.a.as_ref(), sys.b.as_ref(), kind),
        GramKind::Observability => gram_of(sys.a.as_ref(), sys.c.as_ref(), kind),
    }
}

/// A square factor `L` with `W ~= L L'` of a symmetric positive semidefinite
/// `W`, from its symmetric eigendecomposition `W = U diag(l) U'`:
/// `L = U diag(sqrt(max(l, 0)))`. Eigenvalues that rounding made slightly
/// negative are clipped to zero, so `L L'` is the nearest PSD matrix to
/// `W` (sym. part); `L` is not triangular (a "Cholesky-like" factor that
/// also exists for singular `W`).
pub(crate) fn psd_factor(w: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = w.nrows();
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let sym = super::check::symmetrize(w);
    let evd = sym
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| Error::Numerical(format!("eigendecomposition of a gramian: {e:?}")))?;
    let (u, s) = (evd.U(), evd.S());
    Ok(Mat::from_fn(n, n, |i, j| u[(i, j)] * s[j].max(0.0).sqrt()))
}

/// A square factor `L` with `W ~= L L'` of a symmetric PSD `W` (exactly
/// symmetric, as the gramians are: the Cholesky factorisation reads its
/// lower triangle): the Cholesky factor when `W` is numerically positive
/// definite (cheap), else [`psd_factor`] (semidefinite `W`, e.g. an
/// uncontrollable mode).
pub(crate) fn sqrt_factor(w: MatRef<'_, f64>) -> Result<Mat<f64>> {
    match w.llt(Side::Lower) {
        Ok(llt) => Ok(llt.L().to_owned()),
        Err(_) => psd_factor(w),
    }
}

/// The square-root factor `L` (`W ~= L L'`) of the gramian `W` of `kind`,
/// for square-root balancing: see [`gram`] for `W` and the errors. `L` is
/// `U diag(sqrt(max(l, 0)))` from the symmetric eigendecomposition
/// `W = U diag(l) U'`, tiny negative eigenvalues (rounding) clipped to zero.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{gram, gram_factor, GramKind, StateSpace};
/// let sys = StateSpace::new(mat![[-1.0, 1.0], [0.0, -2.0]], mat![[0.0], [1.0]],
///                           mat![[1.0, 0.0]], mat![[0.0]]).unwrap();
/// let p = gram(&sys, GramKind::Controllability).unwrap();
/// let l = gram_factor(&sys, GramKind::Controllability).unwrap();
/// let e = &l * l.transpose() - &p;
/// assert!(e.norm_max() < 1e-14);
/// ```
pub fn gram_factor(sys: &StateSpace, kind: GramKind) -> Result<Mat<f64>> {
    psd_factor(gram(sys, kind)?.as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::{balred, hsvd, BalredMethod, ReductionOrder};
    use faer::mat;

    /// A mode the input cannot reach makes the controllability gramian
    /// singular: the Cholesky factor does not exist and [`sqrt_factor`] falls
    /// back to [`psd_factor`]. Analytic reference: `A = diag(-1, -2)`,
    /// `B = [1; 0]`, `C = [1, 1]` give `P = diag(1/2, 0)`, `G(s) = 1/(s+1)`,
    /// Hankel singular values `[1/2, 0]`.
    #[test]
    fn semidefinite_gramian_uses_the_eigen_factor() {
        let want = mat![[0.5, 0.0], [0.0, 0.0]];
        assert!(want.llt(Side::Lower).is_err(), "the reference must exercise the fallback");
        let l = sqrt_factor(want.as_ref()).unwrap();
        assert!((&l * l.transpose() - &want).norm_max() < 1e-15);
        let sys = StateSpace::new(mat![[-1.0, 0.0], [0.0, -2.0]], mat![[1.0], [0.0]], mat![[1.0, 1.0]], mat![[0.0]]).unwrap();
        let p = gram(&sys, GramKind::Controllability).unwrap();
        assert!((&p - &want).norm_max() < 1e-15, "{p:?}");
        let h = hsvd(&sys).unwrap();
        assert!((h[0] - 0.5).abs() < 1e-14 && h[1].abs() < 1e-7, "{h:?}");
        let r = balred(&sys, ReductionOrder::Order(1), BalredMethod::Truncate).unwrap();
        let (a, bc) = (r.sys.a[(0, 0)], r.sys.b[(0, 0)] * r.sys.c[(0, 0)]);
        assert!((a + 1.0).abs() < 1e-13 && (bc - 1.0).abs() < 1e-13, "a = {a}, bc = {bc}");
    }

    /// [`BalancingFactors`] on a badly scaled system (balancing makes
    /// `D != I`, so a `D` / `D^-1` mix-up shows): the factors mapped back
    /// reproduce both gramians of [`gram`] (the original-coordinate
    /// Bartels-Stewart solution), and the in-form product `Fo' Fc` is
    /// `Lo' Lc`.
    #[test]
    fn balancing_factors_reproduce_both_gramians() {
        let a = mat![[-1.0, 3e3, 0.0], [2e-4, -2.0, 40.0], [0.0, 5e-3, -3.0]];
        let sys = StateSpace::new(a, mat![[1.0, 0.0], [0.0, 2e-2], [3.0, 1.0]], mat![[1.0, 0.0, 5e2]], mat![[0.0, 0.0]]).unwrap();
        let schur = stable_schur(sys.a.as_ref()).unwrap();
        assert!(schur.scaling().iter().any(|&d| d != 1.0), "the case must be balanced: {:?}", schur.scaling());
        let f = BalancingFactors::new(&schur, sys.a.as_ref(), sys.b.as_ref(), sys.c.as_ref()).unwrap();
        assert!(f.in_form);
        let m = f.fo.transpose() * &f.fc;
        let (lc, lo) = f.original(&schur).unwrap();
        for (l, kind) in [(&lc, GramKind::Controllability), (&lo, GramKind::Observability)] {
            let w = gram(&sys, kind).unwrap();
            let err = (l * l.transpose() - &w).norm_l2() / w.norm_l2();
            assert!(err < 1e-12, "{kind:?}: relative error {err:e}");
        }
        let lol = lo.transpose() * &lc;
        assert!((&lol - &m).norm_l2() < 1e-12 * m.norm_l2());
    }

    /// On a definite gramian the Cholesky and the eigen factor both
    /// reproduce it (different factors of the same matrix).
    #[test]
    fn definite_gramian_factors_agree() {
        let sys = StateSpace::new(mat![[-1.0, 1.0], [0.0, -2.0]], mat![[0.0], [1.0]], mat![[1.0, 0.0]], mat![[0.0]]).unwrap();
        // P_22 = 1/4, P_12 = 1/12, P_11 = 1/12 from A P + P A' + B B' = 0 by hand
        let want = mat![[1.0 / 12.0, 1.0 / 12.0], [1.0 / 12.0, 0.25]];
        let p = gram(&sys, GramKind::Controllability).unwrap();
        assert!((&p - &want).norm_max() < 1e-15, "{p:?}");
        for l in [sqrt_factor(p.as_ref()).unwrap(), psd_factor(p.as_ref()).unwrap()] {
            assert!((&l * l.transpose() - &want).norm_max() < 1e-15);
        }
    }

    /// Discrete-time gramians solve the Stein equations: the scalar closed
    /// form `b^2 / (1 - a^2)`, `c^2 / (1 - a^2)`, and on a non-normal 2x2
    /// system the series `sum_k A^k B B' A'^k` summed in the test (the
    /// continuous equation, solved before for a discrete system, is
    /// another matrix); a pole outside the unit circle is refused.
    #[test]
    fn discrete_gramians_solve_the_stein_equations() {
        let sys = StateSpace::new(mat![[0.5]], mat![[1.0]], mat![[2.0]], mat![[0.0]]).unwrap().with_sample_time(Some(0.1)).unwrap();
        assert!((gram(&sys, GramKind::Controllability).unwrap()[(0, 0)] - 4.0 / 3.0).abs() < 1e-14);
        assert!((gram(&sys, GramKind::Observability).unwrap()[(0, 0)] - 16.0 / 3.0).abs() < 1e-14);
        let a = mat![[0.6, 0.8], [0.0, -0.3]];
        let b = mat![[0.0], [1.0]];
        let c = mat![[1.0, 0.5]];
        let sys = StateSpace::new(a.clone(), b.clone(), c.clone(), mat![[0.0]]).unwrap().with_sample_time(Some(0.05)).unwrap();
        let (mut p, mut q) = (Mat::<f64>::zeros(2, 2), Mat::<f64>::zeros(2, 2));
        let mut ak = Mat::<f64>::identity(2, 2);
        for _ in 0..400 {
            let (akb, cak) = (&ak * &b, &c * &ak);
            p += &akb * akb.transpose();
            q += cak.transpose() * &cak;
            ak = &ak * &a;
        }
        let pg = gram(&sys, GramKind::Controllability).unwrap();
        let qg = gram(&sys, GramKind::Observability).unwrap();
        assert!((&pg - &p).norm_max() < 1e-13 * p.norm_max(), "{pg:?} vs {p:?}");
        assert!((&qg - &q).norm_max() < 1e-13 * q.norm_max(), "{qg:?} vs {q:?}");
        let unstable = StateSpace::new(mat![[1.5]], mat![[1.0]], mat![[1.0]], mat![[0.0]]).unwrap().with_sample_time(Some(0.1)).unwrap();
        let err = gram(&unstable, GramKind::Controllability).unwrap_err();
        assert!(err.to_string().contains("|z| >= 1"), "{err}");
    }
}
