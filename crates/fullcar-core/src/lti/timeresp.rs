//! Forced response of a continuous-time system on a uniform time grid,
//! computed exactly by the matrix exponential (python-control's
//! `forced_response`).

use super::output_blocks::{OutputBlocks, Rows};
use super::{c2d::expm, check, ColMajor, StateSpace};
use crate::error::{Error, Result};
use faer::Mat;

/// How the input is taken between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Zero-order hold: `u(t) = u[k]` on `[t_k, t_k+1)` (scipy `lsim(interp=False)`).
    Zoh,
    /// First-order hold: `u` linear between samples (python-control's
    /// `forced_response`, scipy `lsim`'s default).
    Foh,
}

/// The response: `states` is `nx x nt`, `outputs` `ny x nt` (python-control's
/// layout, one column per time point).
#[derive(Debug, Clone, PartialEq)]
pub struct ForcedResponse {
    /// Time points, s.
    pub time_s: Vec<f64>,
    /// States, `nx x nt`.
    pub states: Mat<f64>,
    /// Outputs, `ny x nt`.
    pub outputs: Mat<f64>,
}

/// The response as row-major buffers (C order, numpy's default layout):
/// state `i` at time `k` is `states[i * nt + k]`, output `i` at time `k`
/// is `outputs[i * nt + k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcedResponseRows {
    /// Time points, s.
    pub time_s: Vec<f64>,
    /// States, `nx x nt` row-major.
    pub states: Vec<f64>,
    /// Outputs, `ny x nt` row-major.
    pub outputs: Vec<f64>,
}

/// Simulates `sys` (continuous time) from `x0` under inputs `u` (`nu x nt`)
/// at the uniformly spaced times `t` (first point any value, spacing
/// checked to 1e-9 relative). Exact for inputs that are piecewise constant
/// (`Hold::Zoh`) or piecewise linear (`Hold::Foh`).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{forced_response, Hold, StateSpace};
/// // dx/dt = -x + u, unit step: x(t) = 1 - exp(-t)
/// let sys = StateSpace::new(mat![[-1.0]], mat![[1.0]], mat![[1.0]], mat![[0.0]]).unwrap();
/// let t: Vec<f64> = (0..11).map(|k| k as f64 * 0.1).collect();
/// let u = faer::Mat::from_fn(1, 11, |_, _| 1.0);
/// let r = forced_response(&sys, &t, u.as_ref(), None, Hold::Zoh).unwrap();
/// assert!((r.outputs[(0, 10)] - (1.0 - (-1.0f64).exp())).abs() < 1e-14);
/// ```
pub fn forced_response(
    sys: &StateSpace,
    t: &[f64],
    u: faer::MatRef<'_, f64>,
    x0: Option<&[f64]>,
    hold: Hold,
) -> Result<ForcedResponse> {
    let r = forced_response_rows(sys, t, u, x0, hold)?;
    let nt = t.len();
    Ok(ForcedResponse {
        states: Mat::from_fn(sys.nx(), nt, |i, k| r.states[i * nt + k]),
        outputs: Mat::from_fn(sys.ny(), nt, |i, k| r.outputs[i * nt + k]),
        time_s: r.time_s,
    })
}

/// [`forced_response`] into row-major buffers ([`ForcedResponseRows`]): the
/// states are written as they are computed and the outputs formed in
/// blocks of samples, with no intermediate matrices (the layout the Python
/// binding hands to numpy without a transpose).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{forced_response_rows, Hold, StateSpace};
/// let sys = StateSpace::new(mat![[-1.0]], mat![[1.0]], mat![[2.0]], mat![[0.0]]).unwrap();
/// let t: Vec<f64> = (0..11).map(|k| k as f64 * 0.1).collect();
/// let u = faer::Mat::from_fn(1, 11, |_, _| 1.0);
/// let r = forced_response_rows(&sys, &t, u.as_ref(), None, Hold::Zoh).unwrap();
/// assert!((r.outputs[10] - 2.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-14);
/// ```
pub fn forced_response_rows(
    sys: &StateSpace,
    t: &[f64],
    u: faer::MatRef<'_, f64>,
    x0: Option<&[f64]>,
    hold: Hold,
) -> Result<ForcedResponseRows> {
    if sys.dt_s.is_some() {
        return Err(Error::Dimension("forced_response takes a continuous-time system".into()));
    }
    let (n, m, p) = (sys.nx(), sys.nu(), sys.ny());
    let nt = t.len();
    if nt < 2 {
        return Err(Error::Dimension(format!("T must have at least 2 time points, got {nt}")));
    }
    if t.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFinite("T".into()));
    }
    let dt = t[1] - t[0];
    if !(dt > 0.0) {
        return Err(Error::invalid("T", "must be strictly increasing; step", dt));
    }
    for (k, w) in t.windows(2).enumerate() {
        if ((w[1] - w[0]) - dt).abs() > 1e-9 * dt.max(t[nt - 1].abs() * 1e-6) {
            return Err(Error::Dimension(format!(
                "T must be uniformly spaced: step {} at index {k} differs from {dt}",
                w[1] - w[0]
            )));
        }
    }
    check::shape("U", u, m, nt)?;
    check::finite("U", u)?;
    let x = match x0 {
        None => vec![0.0; n],
        Some(v) if v.len() == n => v.to_vec(),
        Some(v) => return Err(Error::Dimension(format!("X0 has {} entries, the system {n} states", v.len()))),
    };
    if x.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFinite("X0".into()));
    }
    // exp([[A dt, B dt, 0], [0, 0, I], [0, 0, 0]]) gives Ad, Bd0 + Bd1, Bd1
    // (Bd1 multiplies the input slope over the step).
    let extra = if hold == Hold::Foh { m } else { 0 };
    let size = n + m + extra;
    let big = Mat::from_fn(size, size, |i, j| {
        if i < n && j < n {
            sys.a[(i, j)] * dt
        } else if i < n && j < n + m {
            sys.b[(i, j - n)] * dt
        } else if hold == Hold::Foh && i >= n && i < n + m && j == i + m {
            1.0
        } else {
            0.0
        }
    });
    let e = expm(big.as_ref())?;
    // Column-major kernels for the step loop: x+ = Ad x + B0 u_k + B1 u_{k+1}.
    let ad = ColMajor::from_faer(e.as_ref().submatrix(0, 0, n, n));
    let b1 = |i: usize, j: usize| if hold == Hold::Foh { e[(i, n + m + j)] } else { 0.0 };
    let b0 = ColMajor::from_faer(Mat::from_fn(n, m, |i, j| e[(i, n + j)] - b1(i, j)).as_ref());
    let b1 = ColMajor::from_faer(Mat::from_fn(n, m, b1).as_ref());
    // Inputs one time point after the other; states and outputs row-major.
    let uc: Vec<f64> = (0..nt).flat_map(|k| (0..m).map(move |j| (j, k))).map(|(j, k)| u[(j, k)]).collect();
    let mut states = vec![0.0; n * nt];
    let mut outputs = vec![0.0; p * nt];
    let mut blocks = OutputBlocks::new(sys.c.as_ref(), sys.d.as_ref());
    let mut sink = Rows { data: &mut outputs, cols: nt };
    let (mut xk, mut next) = (x, vec![0.0; n]);
    for k in 0..nt {
        for (i, v) in xk.iter().enumerate() {
            states[i * nt + k] = *v;
        }
        let u0 = &uc[k * m..(k + 1) * m];
        blocks.push(xk.iter().copied(), u0, &mut sink);
        if k + 1 == nt {
            break;
        }
        ad.mul_to(&xk, &mut next);
        b0.mul_add(u0, &mut next);
        if hold == Hold::Foh {
            b1.mul_add(&uc[(k + 1) * m..(k + 2) * m], &mut next);
        }
        std::mem::swap(&mut xk, &mut next);
    }
    blocks.flush(&mut sink);
    Ok(ForcedResponseRows { time_s: t.to_vec(), states, outputs })
}
