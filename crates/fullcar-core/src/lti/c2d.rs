//! The matrix exponential and zero-order-hold discretisation.
//!
//! [`expm`] is the scaling-and-squaring algorithm with Pade approximants of
//! degree 3, 5, 7, 9 or 13 of N. J. Higham, "The scaling and squaring method
//! for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4),
//! 2005 (Algorithm 2.3, the 1-norm version without norm estimation),
//! written here on faer; nalgebra's exponential is not used.

use super::augmented::Augmented;
use super::check;
use super::dense::{continuous, mul, norm1, validate};
use super::StateSpace;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatMut, MatRef, Scale};

/// Pade coefficients `b_0..b_m` for m = 3, 5, 7, 9 (Higham 2005, Table 2.3
/// gives the thresholds `theta_m`, these are the classical numerators).
const PADE3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const PADE5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const PADE7: [f64; 8] = [17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0];
const PADE9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const PADE13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
/// `theta_m` of Higham 2005, Table 2.3 (double precision).
const THETA: [(f64, &[f64]); 4] = [
    (1.495585217958292e-2, &PADE3),
    (2.53939833006323e-1, &PADE5),
    (9.504178996162932e-1, &PADE7),
    (2.097847961257068e0, &PADE9),
];
const THETA13: f64 = 5.371920351148152e0;

/// The matrix exponential `e^A` of a square matrix.
///
/// Scaling and squaring with a diagonal Pade approximant (Higham 2005): the
/// lowest degree `m` in {3, 5, 7, 9} with `||A||_1 <= theta_m` is used
/// without scaling, otherwise `A` is scaled by `2^-s` so that
/// `||A / 2^s||_1 <= theta_13`, the degree-13 approximant is evaluated and
/// squared `s` times. Errors: non-square or non-finite `A`
/// ([`Error::Dimension`], [`Error::NonFinite`]), a non-finite result (overflow).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::expm;
/// // rotation generator: e^{[[0, t], [-t, 0]]} = [[cos t, sin t], [-sin t, cos t]]
/// let t = 0.7_f64;
/// let e = expm(mat![[0.0, t], [-t, 0.0]].as_ref()).unwrap();
/// assert!((e[(0, 0)] - t.cos()).abs() < 1e-15);
/// assert!((e[(0, 1)] - t.sin()).abs() < 1e-15);
/// ```
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = check::square("A", a)?;
    check::finite("A", a)?;
    let eye = Mat::<f64>::identity(n, n);
    if n == 0 {
        return Ok(eye);
    }
    let norm = norm1(a);
    let a2 = a * a;
    for (theta, b) in THETA {
        if norm <= theta {
            // U = A * sum_k b_{2k+1} A^{2k},  V = sum_k b_{2k} A^{2k}
            // even and odd parts accumulated in place (no temporary per term)
            let mut odd = Mat::<f64>::zeros(n, n);
            let mut even = Mat::<f64>::zeros(n, n);
            let (mut pow, mut next) = (eye.clone(), Mat::<f64>::zeros(n, n));
            let last = b.len() / 2 - 1;
            for k in 0..=last {
                add_scaled(&mut even, b[2 * k], &pow);
                add_scaled(&mut odd, b[2 * k + 1], &pow);
                if k < last {
                    mul(next.as_mut(), pow.as_ref(), a2.as_ref());
                    std::mem::swap(&mut pow, &mut next);
                }
            }
            let u = a * &odd;
            return pade_quotient(&u, &even, 0);
        }
    }
    let s = squarings(norm)?;
    let scale = 2f64.powi(-s);
    let a1 = Scale(scale) * a;
    let a2 = Scale(scale * scale) * &a2;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let b = &PADE13;
    let inner_u = Scale(b[13]) * &a6 + Scale(b[11]) * &a4 + Scale(b[9]) * &a2;
    let u = &a1
        * (&a6 * &inner_u + Scale(b[7]) * &a6 + Scale(b[5]) * &a4 + Scale(b[3]) * &a2 + Scale(b[1]) * &eye);
    let inner_v = Scale(b[12]) * &a6 + Scale(b[10]) * &a4 + Scale(b[8]) * &a2;
    let v = &a6 * &inner_v + Scale(b[6]) * &a6 + Scale(b[4]) * &a4 + Scale(b[2]) * &a2 + Scale(b[0]) * &eye;
    pade_quotient(&u, &v, s)
}

/// `dst += k src`, column by column.
fn add_scaled(dst: &mut Mat<f64>, k: f64, src: &Mat<f64>) {
    for j in 0..dst.ncols() {
        let s = src.col_as_slice(j);
        axpy(dst.col_as_slice_mut(j), k, s);
    }
}

/// `r = (V - U)^-1 (V + U)`, squared `s` times.
fn pade_quotient(u: &Mat<f64>, v: &Mat<f64>, s: i32) -> Result<Mat<f64>> {
    let p = v + u;
    let q = v - u;
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = &r * &r;
    }
    check::finite("expm result", r.as_ref()).map_err(|_| overflow())?;
    Ok(r)
}

/// Zero-order-hold discretisation with sample time `dt_s`.
///
/// `[[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] dt)`, `Cd = C`, `Dd = D`: the
/// exact discrete-time model when the input is held constant between samples.
/// Names are kept and `dt_s` of the result is `Some(dt_s)`. Errors:
/// `dt_s` not finite and > 0 or `sys` already discrete
/// ([`Error::InvalidParameter`]), and those of [`expm`].
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{c2d, StateSpace};
/// // integrator dx/dt = -x + u: Ad = e^{-dt}, Bd = 1 - e^{-dt}
/// let sys = StateSpace::new(mat![[-1.0]], mat![[1.0]], mat![[1.0]], mat![[0.0]]).unwrap();
/// let d = c2d(&sys, 0.1).unwrap();
/// assert!((d.a[(0, 0)] - (-0.1f64).exp()).abs() < 1e-15);
/// assert!((d.b[(0, 0)] - (1.0 - (-0.1f64).exp())).abs() < 1e-15);
/// assert_eq!(d.dt_s, Some(0.1));
/// ```
pub fn c2d(sys: &StateSpace, dt_s: f64) -> Result<StateSpace> {
    let (ad, bd) = c2d_state(sys, dt_s)?;
    let mut out = sys.clone();
    (out.a, out.b, out.dt_s) = (ad, bd, Some(dt_s));
    Ok(out)
}

/// [`c2d`] of the state equation alone: `(Ad, Bd)` from `A` (`n x n`) and
/// `B` (`n x m`), for callers that keep `C` and `D` themselves (the Python
/// binding: no copies of the output matrices).
///
/// Errors: `dt_s` not finite and > 0 ([`Error::InvalidParameter`]), shapes
/// ([`Error::Dimension`]), non-finite entries ([`Error::NonFinite`]), and
/// those of [`expm`].
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::c2d_ab;
/// let (ad, bd) = c2d_ab(mat![[-1.0]].as_ref(), mat![[1.0]].as_ref(), 0.1).unwrap();
/// assert!((ad[(0, 0)] - (-0.1f64).exp()).abs() < 1e-15);
/// assert!((bd[(0, 0)] - (1.0 - (-0.1f64).exp())).abs() < 1e-15);
/// ```
pub fn c2d_ab(a: MatRef<'_, f64>, b: MatRef<'_, f64>, dt_s: f64) -> Result<(Mat<f64>, Mat<f64>)> {
    check_dt(dt_s)?;
    let n = check::square("A", a)?;
    check::shape("B", b, n, b.ncols())?;
    check::finite("A", a)?;
    check::finite("B", b)?;
    zoh(a, b, dt_s)
}

/// [`c2d`]'s `(Ad, Bd)` alone, without copying the outputs and names (the
/// simulation's discretisation); the same checks and errors.
pub(crate) fn c2d_state(sys: &StateSpace, dt_s: f64) -> Result<(Mat<f64>, Mat<f64>)> {
    check_dt(dt_s)?;
    continuous(sys)?;
    validate(sys)?;
    zoh(sys.a.as_ref(), sys.b.as_ref(), dt_s)
}

/// `(Ad, Bd)` of already validated `A`, `B`, `dt_s`: [`expm`]'s algorithm
/// (the same degree, scaling and squarings) on `M = [[A, B], [0, 0]] dt`,
/// carried on `M`'s top `n` rows only.
///
/// Every power of `M` and every product of the Pade sums keeps `M`'s zero
/// bottom rows, so a product is `X_1 Y` on the top rows (`X_1` the left
/// `n x n` block): `n^2 (n + m)` multiply-adds instead of `(n + m)^3`. The
/// identity terms of the sums are kept apart: `U = b_1 M + M U'`,
/// `V = b_0 I + V'` with `U'`, `V'` zero below. `V - U` is then block upper
/// triangular with `b_0 I` in its bottom-right block, so
/// `R = (V - U)^-1 (V + U)` is `[[Q^-1 P_11, Q^-1 (2 U_12)], [0, I]]`
/// (`Q = b_0 I + V'_11 - U_11`: one `n x n` elimination with `n + m`
/// right-hand sides), and a squaring `[[R_11, R_12], [0, I]]^2` is
/// `[R_11 R_11, R_11 R_12 + R_12]`.
fn zoh(a: MatRef<'_, f64>, b: MatRef<'_, f64>, dt_s: f64) -> Result<(Mat<f64>, Mat<f64>)> {
    let (n, m) = (a.nrows(), b.ncols());
    let w = n + m;
    if n == 0 {
        return Ok((Mat::zeros(0, 0), Mat::zeros(0, m)));
    }
    // Every `n x w` top-rows matrix lives in one zeroed buffer, column-major.
    let len = n * w;
    let mut buf = vec![0.0; 8 * len];
    let (t, rest) = buf.split_at_mut(len);
    let (t2, rest) = rest.split_at_mut(len);
    let (t4, rest) = rest.split_at_mut(len);
    let (t6, rest) = rest.split_at_mut(len);
    let (inner, rest) = rest.split_at_mut(len);
    let (u, rest) = rest.split_at_mut(len);
    let (v, r) = rest.split_at_mut(len);
    // The top rows of M.
    for j in 0..w {
        let src = if j < n { a.col(j) } else { b.col(j - n) };
        t[j * n..(j + 1) * n].iter_mut().zip(src.iter()).for_each(|(x, v)| *x = v * dt_s);
    }
    if !check::slice_all_finite(t) {
        return Err(Error::invalid("dt_s", "makes A dt or B dt overflow", dt_s));
    }
    // ||M||_1: M's column sums are its top rows' (the bottom rows are zero).
    let norm = norm1(MatRef::from_column_major_slice(t, n, w));
    top_mul(t2, t, t, n);
    let (s, b0) = match THETA.iter().find(|(theta, _)| norm <= *theta) {
        Some(&(_, b)) => {
            // U' = sum_{k >= 1} b_{2k+1} M^{2k} (in `inner`), V' = sum_{k
            // >= 1} b_{2k} M^{2k} (in `v`), the powers in `t4` (and `t6`).
            let last = b.len() / 2 - 1;
            t4.copy_from_slice(t2);
            for k in 1..=last {
                axpy(v, b[2 * k], t4);
                axpy(inner, b[2 * k + 1], t4);
                if k < last {
                    top_mul(t6, t4, t2, n);
                    t4.copy_from_slice(t6);
                }
            }
            // U = b_1 M + M U'
            top_mul(u, t, inner, n);
            axpy(u, b[1], t);
            (0, b[0])
        }
        None => {
            let s = squarings(norm)?;
            let scale = 2f64.powi(-s);
            t.iter_mut().for_each(|x| *x *= scale);
            t2.iter_mut().for_each(|x| *x *= scale * scale);
            top_mul(t4, t2, t2, n);
            top_mul(t6, t4, t2, n);
            let b = &PADE13;
            // dst = M^6 (b_hi0 M^6 + b_hi1 M^4 + b_hi2 M^2) + b_lo0 M^6 + b_lo1 M^4 + b_lo2 M^2
            let sum = |dst: &mut [f64], inner: &mut [f64], hi: [usize; 3], lo: [usize; 3]| {
                inner.fill(0.0);
                for (k, p) in [(hi[0], &*t6), (hi[1], &*t4), (hi[2], &*t2)] {
                    axpy(inner, b[k], p);
                }
                top_mul(dst, t6, inner, n);
                for (k, p) in [(lo[0], &*t6), (lo[1], &*t4), (lo[2], &*t2)] {
                    axpy(dst, b[k], p);
                }
            };
            // U = M (b_1 I + U'), V = b_0 I + V'
            sum(r, inner, [13, 11, 9], [7, 5, 3]);
            top_mul(u, t, r, n);
            axpy(u, b[1], t);
            sum(v, inner, [12, 10, 8], [6, 4, 2]);
            (s, b[0])
        }
    };
    top_pade_quotient(u, v, b0, n, r);
    for _ in 0..s {
        // [[R_11, R_12], [0, I]]^2 = [R_11 R, 0] + [0, R_12]
        top_mul(inner, r, r, n);
        inner[n * n..].iter_mut().zip(&r[n * n..]).for_each(|(d, x)| *d += x);
        r.copy_from_slice(inner);
    }
    if !check::slice_all_finite(r) {
        return Err(overflow());
    }
    let r = MatRef::from_column_major_slice(r, n, w);
    Ok((r.subcols(0, n).to_owned(), r.subcols(n, m).to_owned()))
}

/// `dst += k src`.
fn axpy(dst: &mut [f64], k: f64, src: &[f64]) {
    dst.iter_mut().zip(src).for_each(|(d, x)| *d += k * x);
}

/// `dst = X_1 Y`: the top rows (`n x w`, column-major) of the product of
/// two matrices with zero bottom rows given by their top rows `x`, `y`.
fn top_mul(dst: &mut [f64], x: &[f64], y: &[f64], n: usize) {
    let w = y.len() / n;
    let x1 = MatRef::from_column_major_slice(&x[..n * n], n, n);
    mul(MatMut::from_column_major_slice_mut(dst, n, w), x1, MatRef::from_column_major_slice(y, n, w));
}

/// `r`: the top rows of `(V - U)^-1 (V + U)` (its bottom rows are
/// `[0, I]`), `V = b0 I + v`; see [`zoh`].
fn top_pade_quotient(u: &[f64], v: &[f64], b0: f64, n: usize, r: &mut [f64]) {
    let w = u.len() / n;
    let mut sys = Augmented::new(n, w);
    let (u, v) = (MatRef::from_column_major_slice(u, n, w), MatRef::from_column_major_slice(v, n, w));
    {
        let mut q = sys.a_mut();
        for j in 0..n {
            for i in 0..n {
                q[(i, j)] = v[(i, j)] - u[(i, j)];
            }
        }
    }
    sys.add_to_diagonal(b0);
    {
        let mut rhs = sys.rhs_mut();
        for j in 0..w {
            for i in 0..n {
                rhs[(i, j)] = if j < n { v[(i, j)] + u[(i, j)] } else { 2.0 * u[(i, j)] };
            }
        }
        for i in 0..n {
            rhs[(i, i)] += b0;
        }
    }
    sys.eliminate();
    sys.solution(0, MatMut::from_column_major_slice_mut(r, n, w));
}

/// The squarings `s` of the degree-13 branch: the least `s >= 0` with
/// `||A||_1 / 2^s <= theta_13`. A norm that is not finite (finite entries
/// whose column sum overflows) is an overflow: no scaling reaches it.
fn squarings(norm: f64) -> Result<i32> {
    if !norm.is_finite() {
        return Err(overflow());
    }
    Ok(if norm > THETA13 { (norm / THETA13).log2().ceil().max(0.0) as i32 } else { 0 })
}

/// The error of an exponential that overflows.
fn overflow() -> Error {
    Error::Numerical("matrix exponential overflowed (||A|| too large)".into())
}

/// The sample time must be finite and positive.
fn check_dt(dt_s: f64) -> Result<()> {
    if dt_s.is_finite() && dt_s > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid("dt_s", "must be finite and > 0", dt_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The top-rows ZOH equals `expm` of the whole block matrix on every
    /// branch (each Pade degree, degree 13 with and without scaling), for
    /// shapes from 1 x 0 to the car's 22 x 8.
    #[test]
    fn top_rows_zoh_is_expm_of_the_block_matrix() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut branches = std::collections::BTreeSet::new();
        for (n, m) in [(1, 0), (1, 1), (2, 3), (5, 2), (14, 8), (22, 8), (7, 0)] {
            let a = Mat::from_fn(n, n, |i, j| rnd() - if i == j { 1.5 } else { 0.0 });
            let b = Mat::from_fn(n, m, |_, _| rnd());
            for target_norm in [5e-3, 0.1, 0.5, 1.5, 4.0, 30.0, 400.0] {
                let big = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
                    (true, true) => a[(i, j)],
                    (true, false) => b[(i, j - n)],
                    _ => 0.0,
                });
                let dt = target_norm / norm1(big.as_ref());
                let e = expm((Scale(dt) * &big).as_ref()).unwrap();
                let (ad, bd) = zoh(a.as_ref(), b.as_ref(), dt).unwrap();
                assert!(ad.as_ref().is_all_finite(), "{n}x{m}, ||M||_1 = {target_norm}: {ad:?}");
                let (ea, eb) = (e.as_ref().submatrix(0, 0, n, n), e.as_ref().submatrix(0, n, n, m));
                let diff = (&ad - ea).norm_l2() + (&bd - eb).norm_l2();
                let err = if diff == 0.0 { 0.0 } else { diff / e.norm_l2() };
                // exp's relative condition number grows with ||M||: each of the
                // two evaluations compared is off by up to about ||M|| eps, so
                // they may differ by twice that (e^-400 of the 1x1 block: 1.3e-13
                // seen, 800 eps = 1.8e-13); the tolerance grows with it past 100
                let tol = 1e-13f64.max(1e-15 * target_norm);
                assert!(err < tol, "{n}x{m}, ||M||_1 = {target_norm}: relative difference {err:e}");
                branches.insert(THETA.iter().position(|(theta, _)| target_norm <= *theta).unwrap_or(4 + usize::from(target_norm > THETA13)));
            }
        }
        assert_eq!(branches.len(), 6, "every branch: {branches:?}");
        // No states: empty Ad, Bd with the inputs' columns.
        let (ad, bd) = zoh(Mat::<f64>::zeros(0, 0).as_ref(), Mat::<f64>::zeros(0, 3).as_ref(), 0.1).unwrap();
        assert_eq!((ad.nrows(), ad.ncols(), bd.nrows(), bd.ncols()), (0, 0, 0, 3));
    }

    /// A step so long that `A dt` overflows, or finite entries whose column
    /// sum does, is an error at once (not 2^31 squarings of NaN).
    #[test]
    fn overflowing_inputs_are_errors_not_endless_squarings() {
        assert!(squarings(f64::INFINITY).is_err());
        assert_eq!(squarings(1e308).unwrap(), 1021);
        assert_eq!((squarings(THETA13).unwrap(), squarings(2.0 * THETA13).unwrap(), squarings(2.01 * THETA13).unwrap()), (0, 1, 2));
        let a = faer::mat![[-1.0, 1e10], [0.0, -2.0]];
        let b = faer::mat![[1.0], [1.0]];
        let err = c2d_ab(a.as_ref(), b.as_ref(), 1e300).unwrap_err();
        assert!(matches!(err, Error::InvalidParameter { .. }) && err.to_string().contains("dt_s"), "{err}");
        let big = faer::mat![[1e308, 0.0], [1e308, 0.0]];
        let err = expm(big.as_ref()).unwrap_err();
        assert!(err.to_string().contains("overflowed"), "{err}");
        let err = c2d_ab(big.as_ref(), b.as_ref(), 1.0).unwrap_err();
        assert!(err.to_string().contains("overflowed"), "{err}");
    }
}
