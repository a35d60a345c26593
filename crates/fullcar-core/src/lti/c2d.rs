//! The matrix exponential and zero-order-hold discretisation.
//!
//! [`expm`] is the scaling-and-squaring algorithm with Pade approximants of
//! degree 3, 5, 7, 9 or 13 of N. J. Higham, "The scaling and squaring method
//! for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4),
//! 2005 (Algorithm 2.3, the 1-norm version without norm estimation),
//! written here on faer; nalgebra's exponential is not used.

use super::check;
use super::dense::{continuous, mat_by_cols, mul, norm1, validate};
use super::StateSpace;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Scale};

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
    let s = if norm > THETA13 { (norm / THETA13).log2().ceil().max(0.0) as i32 } else { 0 };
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
        dst.col_as_slice_mut(j).iter_mut().zip(s).for_each(|(d, x)| *d += k * x);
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
    check::finite("expm result", r.as_ref())
        .map_err(|_| Error::Numerical("matrix exponential overflowed (||A|| too large)".into()))?;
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
    check_dt(dt_s)?;
    continuous(sys)?;
    validate(sys)?;
    let (ad, bd) = zoh(sys.a.as_ref(), sys.b.as_ref(), dt_s)?;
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

/// `(Ad, Bd)` of already validated `A`, `B`, `dt_s`.
fn zoh(a: MatRef<'_, f64>, b: MatRef<'_, f64>, dt_s: f64) -> Result<(Mat<f64>, Mat<f64>)> {
    let (n, m) = (a.nrows(), b.ncols());
    // [[A, B], [0, 0]] dt, column by column
    let big = mat_by_cols(n + m, n + m, |j, col| {
        let (top, _) = col.split_at_mut(n);
        let src = if j < n { a.col(j) } else { b.col(j - n) };
        top.iter_mut().zip(src.iter()).for_each(|(x, v)| *x = v * dt_s);
    });
    let e = expm(big.as_ref())?;
    Ok((e.as_ref().submatrix(0, 0, n, n).to_owned(), e.as_ref().submatrix(0, n, n, m).to_owned()))
}

/// The sample time must be finite and positive.
fn check_dt(dt_s: f64) -> Result<()> {
    if dt_s.is_finite() && dt_s > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid("dt_s", "must be finite and > 0", dt_s))
    }
}
