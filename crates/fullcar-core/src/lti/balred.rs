//! Balanced truncation / singular-perturbation reduction (square-root
//! method), with the unstable part split off and kept exactly.

use super::dense::{singular_values, validate};
use faer::concat;
use super::gram::{stable_schur, BalancingFactors};
use super::lyap::BalancedSchur;
use super::schur::complex_schur;
use super::StateSpace;
use crate::error::{Error, Result};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::Solve;
use faer::linalg::svd::{self as faer_svd, ComputeSvdVectors};
use faer::{Mat, MatRef, Par};
use num_complex::Complex64;

/// How many states to keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReductionOrder {
    /// Keep `r` states in total (stable reduced states plus all unstable
    /// ones); `n_unstable <= r <= nx`.
    Order(usize),
    /// Keep the stable states whose Hankel singular value is `> t`, plus all
    /// unstable ones.
    HsvThreshold(f64),
}

/// How the discarded balanced states are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BalredMethod {
    /// Balanced truncation: the discarded states are set to zero (exact at
    /// high frequency).
    Truncate,
    /// Singular perturbation of the balanced realisation: the discarded
    /// states are at their quasi-steady state, `dx2/dt = 0` (exact DC gain).
    MatchDc,
}

/// A reduced model and how it relates to the full one.
#[derive(Debug, Clone, PartialEq)]
pub struct BalredResult {
    /// The reduced system; states `xr0..`, input and output names kept.
    pub sys: StateSpace,
    /// Hankel singular values of the stable part, descending.
    pub hsv: Vec<f64>,
    /// Number of states of `sys` (stable reduced plus unstable).
    pub order: usize,
    /// `2 * sum` of the discarded Hankel singular values: an upper bound of
    /// `||G - G_r||_inf` (Enns / Glover); the unstable part adds no error.
    pub error_bound: f64,
    /// `order x nx`: the reduced state is `x_r = T_left x`.
    pub t_left: Mat<f64>,
    /// `nx x order`: the full state is approximately `x ~= T_right x_r`
    /// (for [`BalredMethod::MatchDc`] with the discarded states at their
    /// quasi-steady state for `u = 0`). `T_left T_right = I`.
    pub t_right: Mat<f64>,
    /// Number of poles with `Re >= -STABILITY_MARGIN (1 + |p|)` (discrete
    /// time: `|p| >= 1 - STABILITY_MARGIN (1 + |p|)`), kept exactly.
    pub n_unstable: usize,
}

/// Poles with `Re p >= -STABILITY_MARGIN * (1 + |p|)` count as unstable and
/// are kept exactly (this includes poles on or numerically near the
/// imaginary axis, whose gramians would be unbounded).
pub const STABILITY_MARGIN: f64 = 1e-9;

/// Hankel singular values below `HSV_RANK_TOL * hsv[0]` are treated as zero:
/// their states are never kept (the balancing transform would divide by them).
pub const HSV_RANK_TOL: f64 = 1e-12;

/// Whether pole `p` is stable with the margin: `Re p < -STABILITY_MARGIN
/// (1 + |p|)` in continuous time, `|p| < 1 - STABILITY_MARGIN (1 + |p|)`
/// in discrete time (`discrete`).
fn is_stable(p: Complex64, discrete: bool) -> bool {
    if discrete {
        p.norm() < 1.0 - STABILITY_MARGIN * (1.0 + p.norm())
    } else {
        p.re < -STABILITY_MARGIN * (1.0 + p.norm())
    }
}

/// `x = T z` with `z = [z_s; z_u]` and `T^-1 A T = diag(A_s, A_u)`.
struct Split {
    /// The stable part; `None`: the system itself (`T = I`).
    s: Option<Part>,
    u: Part,
    /// `[V_s, V_u]`, `n x n` (empty when `identity`).
    t: Mat<f64>,
    /// `T^-1` (empty when `identity`).
    t_inv: Mat<f64>,
    /// `T = I` (no unstable part): `s` is the system itself.
    identity: bool,
}

/// `(A, B, C)` of a part of the system (no names: internal).
struct Part {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
}

/// A borrowed `(A, B, C)`.
#[derive(Clone, Copy)]
struct Abc<'a> {
    a: MatRef<'a, f64>,
    b: MatRef<'a, f64>,
    c: MatRef<'a, f64>,
}

impl Split {
    /// The stable part of `sys` (this split's system).
    fn stable<'a>(&'a self, sys: &'a StateSpace) -> Abc<'a> {
        match &self.s {
            Some(p) => Abc { a: p.a.as_ref(), b: p.b.as_ref(), c: p.c.as_ref() },
            None => Abc { a: sys.a.as_ref(), b: sys.b.as_ref(), c: sys.c.as_ref() },
        }
    }
}

/// An orthonormal real basis (`n x k`) of the invariant subspace of the
/// eigenvalues for which `select` holds; `k` is how many there are.
fn real_invariant_basis(a: MatRef<'_, f64>, select: impl Fn(Complex64) -> bool) -> Result<Mat<f64>> {
    let n = a.nrows();
    let mut schur = complex_schur(a)?;
    let k = schur.reorder(select);
    if k == 0 {
        return Ok(Mat::zeros(n, 0));
    }
    // the subspace is closed under conjugation, so its orthogonal projector
    // Z Z^H is real and equals W W' for W = [Re Z, Im Z]: W has exactly k
    // singular values 1 and k zeros, and its left singular vectors are a
    // real orthonormal basis
    let z = &schur.z;
    let w = Mat::from_fn(n, 2 * k, |i, j| if j < k { z[(i, j)].re } else { z[(i, j - k)].im });
    let svd = w.svd().map_err(|e| Error::Numerical(format!("SVD of an invariant subspace basis: {e:?}")))?;
    let s = svd.S();
    let next = if k < n.min(2 * k) { s[k] } else { 0.0 };
    if !(s[k - 1] > 0.5 && next < 1e-6) {
        return Err(Error::Numerical(
            "the stable/unstable split is ill-conditioned (a conjugate pair straddles the stability margin)".into(),
        ));
    }
    Ok(svd.U().submatrix(0, 0, n, k).to_owned())
}

/// The split of `sys` and, when the system is stable (no split needed) and
/// continuous-time, the balanced Schur form of `A`, whose diagonal decided
/// that and which the gramians reuse.
fn split(sys: &StateSpace) -> Result<(Split, Option<BalancedSchur>)> {
    let n = sys.nx();
    let discrete = sys.dt_s.is_some();
    let stable = move |p: Complex64| is_stable(p, discrete);
    let schur = BalancedSchur::new(sys.a.as_ref())?;
    let poles = schur.eigenvalues();
    if poles.iter().copied().all(stable) {
        let u = Part { a: Mat::zeros(0, 0), b: Mat::zeros(0, sys.nu()), c: Mat::zeros(sys.ny(), 0) };
        let schur = if discrete { None } else { Some(schur) };
        return Ok((Split { s: None, u, t: Mat::zeros(0, 0), t_inv: Mat::zeros(0, 0), identity: true }, schur));
    }
    let n_stable = poles.into_iter().filter(|&p| stable(p)).count();
    let (ns, t, t_inv) = if n_stable == n || n_stable == 0 {
        (n_stable, Mat::<f64>::identity(n, n), Mat::<f64>::identity(n, n))
    } else {
        let vs = real_invariant_basis(sys.a.as_ref(), stable)?;
        let ns = vs.ncols();
        let vu = real_invariant_basis(sys.a.as_ref(), |p| !stable(p))?;
        if vu.ncols() != n - ns {
            return Err(Error::Numerical("stable and unstable subspaces do not add up to the state space".into()));
        }
        let t = concat![[vs, vu]];
        let sv = t.singular_values().map_err(|e| Error::Numerical(format!("SVD of the split transform: {e:?}")))?;
        if !(sv[n - 1] > 1e-10 * sv[0]) {
            return Err(Error::Numerical(format!(
                "stable and unstable invariant subspaces are nearly parallel (condition {:e})",
                sv[0] / sv[n - 1]
            )));
        }
        let t_inv = t.full_piv_lu().solve(Mat::<f64>::identity(n, n));
        (ns, t, t_inv)
    };
    let part = |r0: usize, k: usize| -> Part {
        let ti = t_inv.as_ref().submatrix(r0, 0, k, n);
        let tc = t.as_ref().submatrix(0, r0, n, k);
        Part { a: ti * &sys.a * tc, b: ti * &sys.b, c: &sys.c * tc }
    };
    Ok((Split { s: Some(part(0, ns)), u: part(ns, n - ns), t, t_inv, identity: false }, None))
}

/// Square-root balancing data of a stable system: `Lo' Lc = U diag(hsv) V'`.
struct Balancing {
    lc: Mat<f64>,
    lo: Mat<f64>,
    u: Mat<f64>,
    v: Mat<f64>,
    hsv: Vec<f64>,
}

/// `schur`: the balanced Schur form of `s.a` if already computed; without
/// `vectors` only the HSVs are computed (`lc`, `lo`, `u`, `v` empty).
/// `discrete`: the gramians are those of the Stein equations (`schur` is
/// not used).
fn balancing(s: Abc<'_>, schur: Option<BalancedSchur>, vectors: bool, discrete: bool) -> Result<Balancing> {
    let n = s.a.nrows();
    if n == 0 {
        let z = Mat::zeros(0, 0);
        return Ok(Balancing { lc: z.clone(), lo: z.clone(), u: z.clone(), v: z, hsv: Vec::new() });
    }
    let (f, schur) = if discrete {
        (BalancingFactors::discrete(s.a, s.b, s.c)?, None)
    } else {
        let schur = match schur {
            Some(f) => f,
            None => stable_schur(s.a)?,
        };
        (BalancingFactors::new(&schur, s.a, s.b, s.c)?, Some(schur))
    };
    let m = f.fo.transpose() * &f.fc; // = Lo' Lc
    let (hsv, uv) = svd(m.as_ref(), vectors)?;
    let Some((u, v)) = uv else {
        let z = Mat::zeros(0, 0);
        return Ok(Balancing { lc: z.clone(), lo: z.clone(), u: z.clone(), v: z, hsv });
    };
    let (lc, lo) = match &schur {
        Some(schur) => f.original(schur)?,
        None => (f.fc, f.fo),
    };
    Ok(Balancing { lc, lo, u, v, hsv })
}

/// `M = U diag(s) V'` of the square `m` (`n >= 1`), `s` descending; `U`,
/// `V` only with `vectors`. faer's SVD, as every dense decomposition here
/// (one dense-algebra dependency; nalgebra's SVD is not used even where it
/// would be faster: BENCHMARKS.md, Tried and did not pay).
fn svd(m: MatRef<'_, f64>, vectors: bool) -> Result<(Vec<f64>, Option<(Mat<f64>, Mat<f64>)>)> {
    if !vectors {
        return Ok((singular_values("Lo' Lc", m)?, None));
    }
    // faer's `Mat::svd` without its copies: the factors are written into
    // the matrices returned (the same routine, parameters and scratch)
    let n = m.nrows();
    let (mut u, mut v, mut s) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n), Diag::<f64>::zeros(n));
    let full = ComputeSvdVectors::Full;
    let mut buf = MemBuffer::new(faer_svd::svd_scratch::<f64>(n, n, full, full, Par::Seq, Default::default()));
    faer_svd::svd(m, s.as_mut(), Some(u.as_mut()), Some(v.as_mut()), Par::Seq, MemStack::new(&mut buf), Default::default())
        .map_err(|e| Error::Numerical(format!("SVD of Lo' Lc: {e:?}")))?;
    Ok((s.column_vector().iter().copied().collect(), Some((u, v))))
}

/// The Hankel singular values of the stable part, descending.
///
/// python-control's `hsvd` rejects unstable systems; here the poles with
/// `Re p >= -STABILITY_MARGIN (1 + |p|)` are split off exactly (stable /
/// unstable invariant subspaces from a reordered complex Schur form) and
/// the HSVs of the stable part are returned (`nx - n_unstable` values).
/// Square-root method: `hsv = svd(Lo' Lc)` with `P = Lc Lc'`, `Q = Lo Lo'`.
/// A discrete-time system (`dt_s = Some(_)`) uses its discrete gramians
/// (Stein equations, see [`gram`](crate::lti::gram())) and counts poles with
/// `|z| >= 1 - STABILITY_MARGIN (1 + |z|)` as unstable (python-control's
/// `hsvd` refuses discrete systems).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{hsvd, StateSpace};
/// // G = 1/(s+1): P = Q = 1/2, hsv = 1/2; the unstable pole +3 is not counted
/// let sys = StateSpace::new(mat![[-1.0, 0.0], [0.0, 3.0]], mat![[1.0], [1.0]],
///                           mat![[1.0, 1.0]], mat![[0.0]]).unwrap();
/// let h = hsvd(&sys).unwrap();
/// assert_eq!(h.len(), 1);
/// assert!((h[0] - 0.5).abs() < 1e-14);
/// ```
pub fn hsvd(sys: &StateSpace) -> Result<Vec<f64>> {
    validate(sys)?;
    let (sp, schur) = split(sys)?;
    Ok(balancing(sp.stable(sys), schur, false, sys.dt_s.is_some())?.hsv)
}

/// Model reduction by balancing (square-root method, Tombs & Postlethwaite
/// 1987; Laub et al. 1987).
///
/// 1. The unstable part (poles with `Re p >= -STABILITY_MARGIN (1 + |p|)`) is
///    split off exactly by a block-diagonalising transform `T = [V_s, V_u]`
///    built from real orthonormal bases of the stable and unstable invariant
///    subspaces (two reordered complex Schur forms) and kept unchanged.
/// 2. For the stable part, `P = Lc Lc'`, `Q = Lo Lo'`: both gramians are
///    solved in the coordinates of one real Schur form `D^-1 A D = U R U'`
///    and factored there (Cholesky, or the eigen factor of
///    [`crate::lti::gram_factor`] where a gramian is only semidefinite),
///    `Yc = Fc Fc'`, `Yo = Fo Fo'`; then `Lc = D U Fc`, `Lo = D^-1 U Fo` and
///    `Lo' Lc = Fo' Fc = U diag(hsv) V'`; the balancing projections are
///    `T_l = S^-1/2 U' Lo'`, `T_r = Lc V S^-1/2`.
/// 3. [`BalredMethod::Truncate`] keeps the first `r_s` balanced states;
///    [`BalredMethod::MatchDc`] balances the whole minimal part (HSVs above
///    `HSV_RANK_TOL hsv[0]`) and eliminates the others by singular
///    perturbation: `Ar = A11 - A12 A22^-1 A21`, `Br = B1 - A12 A22^-1 B2`,
///    `Cr = C1 - C2 A22^-1 A21`, `Dr = D - C2 A22^-1 B2`.
///
/// The reduced state is `[stable reduced; unstable]`, named `xr0..`;
/// `t_left` / `t_right` compose the split and the balancing. If the stable
/// part has fewer HSVs above `HSV_RANK_TOL hsv[0]` than requested, fewer
/// states are kept (`order` says how many). `error_bound = 2 sum` of the
/// discarded HSVs.
///
/// A discrete-time system (`dt_s = Some(_)`) is reduced through its
/// discrete gramians (Stein equations; unstable: `|z| >= 1 - STABILITY_MARGIN
/// (1 + |z|)`), the same error bound holding; `MatchDc` then sets the
/// discarded states to their steady state `x2 = A22 x2 + A21 x1 + B2 u`
/// (exact gain at `z = 1`): `Ar = A11 + A12 (I - A22)^-1 A21` and so on. The
/// reduced system keeps `dt_s`.
///
/// Errors: `Order(r)` with `r > nx` or `r < n_unstable`, a negative or
/// non-finite threshold ([`Error::InvalidParameter`]); an ill-conditioned stable/unstable split ([`Error::Numerical`]);
/// invalid matrices.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{balred, BalredMethod, ReductionOrder, StateSpace};
/// let sys = StateSpace::new(mat![[-1.0, 0.0], [0.0, -50.0]], mat![[1.0], [0.5]],
///                           mat![[1.0, 1.0]], mat![[0.0]]).unwrap();
/// let r = balred(&sys, ReductionOrder::Order(1), BalredMethod::MatchDc).unwrap();
/// assert_eq!(r.sys.nx(), 1);
/// // DC gain 1 + 0.01 preserved
/// let dc = -r.sys.c[(0, 0)] * r.sys.b[(0, 0)] / r.sys.a[(0, 0)] + r.sys.d[(0, 0)];
/// assert!((dc - 1.01).abs() < 1e-12);
/// ```
pub fn balred(sys: &StateSpace, spec: ReductionOrder, method: BalredMethod) -> Result<BalredResult> {
    validate(sys)?;
    let discrete = sys.dt_s.is_some();
    let n = sys.nx();
    if let ReductionOrder::Order(r) = spec {
        if r > n {
            return Err(Error::invalid("order", format!("must be <= nx = {n}"), r as f64));
        }
    }
    let (sp, schur) = split(sys)?;
    let s = sp.stable(sys);
    let (ns, n_unstable) = (s.a.nrows(), sp.u.a.nrows());
    let bal = balancing(s, schur, true, discrete)?;
    let hsv = bal.hsv.clone();
    let rank = hsv.iter().filter(|&&h| h > HSV_RANK_TOL * hsv[0]).count();
    let wanted = match spec {
        ReductionOrder::Order(r) => {
            if r < n_unstable {
                return Err(Error::invalid(
                    "order",
                    format!("must be >= the number of unstable poles ({n_unstable}), which are kept exactly"),
                    r as f64,
                ));
            }
            r - n_unstable
        }
        ReductionOrder::HsvThreshold(t) => {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::invalid("hsv_threshold", "must be finite and >= 0", t));
            }
            hsv.iter().filter(|&&h| h > t).count()
        }
    };
    let rs = wanted.min(rank);
    let error_bound = 2.0 * hsv[rs..].iter().sum::<f64>();
    // balancing projections of the first k balanced states
    let proj = |k: usize| -> (Mat<f64>, Mat<f64>) {
        // T_l = S^-1/2 U_k' Lo', T_r = Lc V_k S^-1/2
        let ul = bal.u.as_ref().submatrix(0, 0, ns, k).transpose() * bal.lo.transpose();
        let lv = &bal.lc * bal.v.as_ref().submatrix(0, 0, ns, k);
        let w: Vec<f64> = hsv[..k].iter().map(|h| 1.0 / h.sqrt()).collect();
        let tl = Mat::from_fn(k, ns, |i, j| ul[(i, j)] * w[i]);
        let tr = Mat::from_fn(ns, k, |i, j| lv[(i, j)] * w[j]);
        (tl, tr)
    };
    let (tl, tr, ar, br, cr, dr) = match method {
        BalredMethod::Truncate => {
            let (tl, tr) = proj(rs);
            let (ar, br, cr) = (&tl * s.a * &tr, &tl * s.b, s.c * &tr);
            (tl, tr, ar, br, cr, sys.d.clone())
        }
        BalredMethod::MatchDc => {
            let (tl, tr) = proj(rank);
            let (ab, bb, cb) = (&tl * s.a * &tr, &tl * s.b, s.c * &tr);
            let k2 = rank - rs;
            let a12 = ab.as_ref().submatrix(0, rs, rs, k2);
            let a22 = ab.as_ref().submatrix(rs, rs, k2, k2);
            let c2 = cb.as_ref().submatrix(0, rs, cb.nrows(), k2);
            let rhs = concat![[ab.as_ref().submatrix(rs, 0, k2, rs), bb.as_ref().submatrix(rs, 0, k2, bb.ncols())]];
            // steady state of the discarded states: continuous
            // 0 = A22 x2 + A21 x1 + B2 u, x2 = -A22^-1 (A21 x1 + B2 u);
            // discrete x2 = A22 x2 + A21 x1 + B2 u, x2 = (I - A22)^-1 (...)
            let (m22, sign, what) = if discrete {
                (Mat::<f64>::identity(k2, k2) - a22, 1.0, "I - A22")
            } else {
                (a22.to_owned(), -1.0, "A22")
            };
            let x = if k2 == 0 { Mat::zeros(0, rhs.ncols()) } else { m22.partial_piv_lu().solve(&rhs) };
            if !x.as_ref().is_all_finite() {
                return Err(Error::Numerical(format!("{what} of the balanced realisation is singular")));
            }
            let (xa, xb) = (x.as_ref().submatrix(0, 0, k2, rs), x.as_ref().submatrix(0, rs, k2, bb.ncols()));
            let ar = ab.as_ref().submatrix(0, 0, rs, rs) + sign * (a12 * xa);
            let br = bb.as_ref().submatrix(0, 0, rs, bb.ncols()) + sign * (a12 * xb);
            let cr = cb.as_ref().submatrix(0, 0, cb.nrows(), rs) + sign * (c2 * xa);
            let dr = &sys.d + sign * (c2 * xb);
            let tl1 = tl.as_ref().submatrix(0, 0, rs, ns).to_owned();
            let tr1 = tr.as_ref().submatrix(0, 0, ns, rs) + sign * (tr.as_ref().submatrix(0, rs, ns, k2) * xa);
            (tl1, tr1, ar, br, cr, dr)
        }
    };
    let order = rs + n_unstable;
    let (t_left, t_right) = if sp.identity {
        (tl, tr)
    } else {
        let t_inv_s = sp.t_inv.as_ref().submatrix(0, 0, ns, n);
        let t_inv_u = sp.t_inv.as_ref().submatrix(ns, 0, n_unstable, n);
        let t_left = concat![[&tl * t_inv_s], [t_inv_u]];
        let t_right = concat![[sp.t.as_ref().submatrix(0, 0, n, ns) * &tr, sp.t.as_ref().submatrix(0, ns, n, n_unstable)]];
        (t_left, t_right)
    };
    // [stable reduced; unstable] (no unstable part: the stable one as it is)
    let (ar, br, cr) = if n_unstable == 0 {
        (ar, br, cr)
    } else {
        let (ua, ra) = (&sp.u.a, &ar);
        let a = concat![[ra, Mat::<f64>::zeros(ra.nrows(), ua.ncols())], [Mat::<f64>::zeros(ua.nrows(), ra.ncols()), ua]];
        (a, concat![[br], [&sp.u.b]], concat![[cr, &sp.u.c]])
    };
    let reduced = StateSpace::with_names(
        ar,
        br,
        cr,
        dr,
        (0..order).map(|i| format!("xr{i}")).collect(),
        sys.input_names.clone(),
        sys.output_names.clone(),
    )?
    .with_sample_time(sys.dt_s)?;
    Ok(BalredResult { sys: reduced, hsv, order, error_bound, t_left, t_right, n_unstable })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    /// `G(z) = C (z I - A)^-1 B + D` of a 1-input 1-output system, by a
    /// dense complex solve written here.
    fn tf(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>, d: f64, z: Complex64) -> Complex64 {
        let n = a.nrows();
        let m = Mat::from_fn(n, n, |i, j| if i == j { z - a[(i, j)] } else { Complex64::new(-a[(i, j)], 0.0) });
        let rhs = Mat::from_fn(n, 1, |i, _| Complex64::new(b[(i, 0)], 0.0));
        let x = m.partial_piv_lu().solve(&rhs);
        (0..n).map(|i| x[(i, 0)] * c[(0, i)]).sum::<Complex64>() + d
    }

    /// Discrete HSVs from the discrete gramians: for a diagonal 2-state
    /// system, `P`, `Q` summed as series here and `hsv^2` the eigenvalues of
    /// `P Q` (2x2 closed form); balanced truncation to one state then meets
    /// the bound `|G - G_r| <= 2 hsv[1]` on the unit circle and keeps `dt`,
    /// `matchdc` keeps the gain at `z = 1` exactly. (The continuous
    /// equations, used before for a discrete system, give other values.)
    #[test]
    fn discrete_systems_are_balanced_through_their_discrete_gramians() {
        let (a, b, c) = (mat![[0.9, 0.0], [0.0, 0.3]], mat![[1.0], [1.0]], mat![[0.5, 2.0]]);
        let sys = StateSpace::new(a.clone(), b.clone(), c.clone(), mat![[0.1]]).unwrap().with_sample_time(Some(0.2)).unwrap();
        let l = [0.9, 0.3];
        let p = Mat::from_fn(2, 2, |i, j| b[(i, 0)] * b[(j, 0)] / (1.0 - l[i] * l[j]));
        let q = Mat::from_fn(2, 2, |i, j| c[(0, i)] * c[(0, j)] / (1.0 - l[i] * l[j]));
        let pq = &p * &q;
        let (tr, det) = (pq[(0, 0)] + pq[(1, 1)], pq[(0, 0)] * pq[(1, 1)] - pq[(0, 1)] * pq[(1, 0)]);
        let disc = (tr * tr / 4.0 - det).sqrt();
        let want = [(tr / 2.0 + disc).sqrt(), (tr / 2.0 - disc).sqrt()];
        let h = hsvd(&sys).unwrap();
        assert_eq!(h.len(), 2);
        for k in 0..2 {
            assert!((h[k] - want[k]).abs() < 1e-13 * want[0], "hsv {h:?} vs {want:?}");
        }
        let t = balred(&sys, ReductionOrder::Order(1), BalredMethod::Truncate).unwrap();
        assert_eq!(t.sys.dt_s, Some(0.2));
        assert!((t.error_bound - 2.0 * want[1]).abs() < 1e-13);
        for k in 0..64 {
            let z = Complex64::from_polar(1.0, std::f64::consts::PI * k as f64 / 63.0);
            let (g, gr) = (tf(a.as_ref(), b.as_ref(), c.as_ref(), 0.1, z), tf(t.sys.a.as_ref(), t.sys.b.as_ref(), t.sys.c.as_ref(), t.sys.d[(0, 0)], z));
            assert!((g - gr).norm() <= 2.0 * want[1] * (1.0 + 1e-12), "z = {z}: error {} above the bound", (g - gr).norm());
        }
        let m = balred(&sys, ReductionOrder::Order(1), BalredMethod::MatchDc).unwrap();
        assert_eq!(m.sys.dt_s, Some(0.2));
        let one = Complex64::new(1.0, 0.0);
        let dc = 0.5 / 0.1 + 2.0 / 0.7 + 0.1;
        let dcr = tf(m.sys.a.as_ref(), m.sys.b.as_ref(), m.sys.c.as_ref(), m.sys.d[(0, 0)], one);
        assert!((dcr - dc).norm() < 1e-12 * dc, "{dcr} vs {dc}");
        // an unstable discrete pole (|z| = 1.5) is kept exactly: one HSV
        let u = StateSpace::new(mat![[0.5, 0.0], [0.0, 1.5]], mat![[1.0], [1.0]], mat![[1.0, 1.0]], mat![[0.0]])
            .unwrap()
            .with_sample_time(Some(0.1))
            .unwrap();
        let h = hsvd(&u).unwrap();
        assert_eq!(h.len(), 1);
        assert!((h[0] - 1.0 / 0.75).abs() < 1e-13, "{h:?}");
    }
}
