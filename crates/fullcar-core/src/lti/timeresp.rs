//! Forced response on a uniform time grid (python-control's
//! `forced_response`): of a continuous-time system computed exactly by the
//! matrix exponential, of a discrete-time one by its difference equation.

use super::output_blocks::{Cols, OutputBlocks, OutputSink, Rows};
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
///
/// Outputs are formed from the nonzero entries of `C` and `D` only: if a
/// state overflows to infinity, an output that does not depend on it stays
/// finite (a dense product, as python-control's, gives NaN there from
/// `0 * inf`).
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

/// Simulates `sys` from `x0` under inputs `u` (`nu x nt`) at the uniformly
/// spaced times `t` (first point any value, spacing checked to 1e-9
/// relative). Continuous time: exact for inputs that are piecewise
/// constant (`Hold::Zoh`) or piecewise linear (`Hold::Foh`). Discrete time
/// (`sys.dt_s = Some(dt)`): the difference equation
/// `x[k+1] = A x[k] + B u[k]` (python-control's), the spacing of `t` must
/// be `dt` and `hold` does not apply.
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
    let run = Prepared::new(sys, t, u, x0, hold)?;
    let nt = t.len();
    let mut states = Mat::<f64>::zeros(sys.nx(), nt);
    let mut outputs = Mat::<f64>::zeros(sys.ny(), nt);
    run.run(|k, x| states.col_mut(k).iter_mut().zip(x).for_each(|(s, v)| *s = *v), &mut Cols(outputs.as_mut()));
    Ok(ForcedResponse { time_s: t.to_vec(), states, outputs })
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
    let run = Prepared::new(sys, t, u, x0, hold)?;
    let nt = t.len();
    let mut states = vec![0.0; sys.nx() * nt];
    let mut outputs = vec![0.0; sys.ny() * nt];
    run.run(
        |k, x| x.iter().enumerate().for_each(|(i, v)| states[i * nt + k] = *v),
        &mut Rows { data: &mut outputs, cols: nt },
    );
    Ok(ForcedResponseRows { time_s: t.to_vec(), states, outputs })
}

/// A validated problem with its discretisation, ready to step.
struct Prepared<'a> {
    sys: &'a StateSpace,
    nt: usize,
    x0: Vec<f64>,
    hold: Hold,
    /// Inputs one time point after the other.
    uc: Vec<f64>,
    ad: ColMajor,
    b0: ColMajor,
    b1: ColMajor,
}

impl<'a> Prepared<'a> {
    fn new(sys: &'a StateSpace, t: &[f64], u: faer::MatRef<'_, f64>, x0: Option<&[f64]>, hold: Hold) -> Result<Self> {
        super::dense::validate(sys)?;
        let (n, m) = (sys.nx(), sys.nu());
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
        if let Some(ts) = sys.dt_s {
            // python-control's rule: a discrete system steps once a sample
            if (dt - ts).abs() > 1e-9 * ts {
                return Err(Error::invalid("T", format!("must be spaced by the system's sample time dt = {ts} s; step"), dt));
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
        let uc: Vec<f64> = (0..nt).flat_map(|k| (0..m).map(move |j| (j, k))).map(|(j, k)| u[(j, k)]).collect();
        if sys.dt_s.is_some() {
            // the difference equation itself: x[k+1] = A x[k] + B u[k]
            let (ad, b0) = (ColMajor::from_faer(sys.a.as_ref()), ColMajor::from_faer(sys.b.as_ref()));
            let b1 = ColMajor::from_faer(Mat::<f64>::zeros(n, m).as_ref());
            return Ok(Self { sys, nt, x0: x, hold: Hold::Zoh, uc, ad, b0, b1 });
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
        Ok(Self { sys, nt, x0: x, hold, uc, ad, b0, b1 })
    }

    /// Steps the response: `store(k, x_k)` for every state sample, the
    /// outputs block by block into `sink`.
    fn run(&self, mut store: impl FnMut(usize, &[f64]), sink: &mut impl OutputSink) {
        let (nt, m) = (self.nt, self.sys.nu());
        let mut blocks = OutputBlocks::new(self.sys.c.as_ref(), self.sys.d.as_ref());
        let (mut xk, mut next) = (self.x0.clone(), vec![0.0; self.x0.len()]);
        for k in 0..nt {
            store(k, &xk);
            let u0 = &self.uc[k * m..(k + 1) * m];
            blocks.push(&xk, u0, sink);
            if k + 1 == nt {
                break;
            }
            // The input terms first: they do not wait for `x_k`.
            self.b0.mul_to(u0, &mut next);
            if self.hold == Hold::Foh {
                self.b1.mul_add(&self.uc[(k + 1) * m..(k + 2) * m], &mut next);
            }
            self.ad.mul_add(&xk, &mut next);
            std::mem::swap(&mut xk, &mut next);
        }
        blocks.flush(sink);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_and_row_major_forms_agree_with_the_closed_form() {
        // Two decoupled first-order states, unit step input, long enough for
        // several output blocks: x_i(t) = (1 - exp(-a_i t)) / a_i.
        let (a1, a2) = (1.0, 3.0);
        let sys = StateSpace::new(
            faer::mat![[-a1, 0.0], [0.0, -a2]],
            faer::mat![[1.0], [1.0]],
            faer::mat![[1.0, 0.0], [0.0, 2.0], [1.0, -1.0]],
            faer::mat![[0.0], [0.0], [0.5]],
        )
        .unwrap();
        let nt = 1001;
        let t: Vec<f64> = (0..nt).map(|k| k as f64 * 2e-3).collect();
        let u = Mat::from_fn(1, nt, |_, _| 1.0);
        for hold in [Hold::Zoh, Hold::Foh] {
            let m = forced_response(&sys, &t, u.as_ref(), None, hold).unwrap();
            let r = forced_response_rows(&sys, &t, u.as_ref(), None, hold).unwrap();
            for k in 0..nt {
                let (x1, x2) = ((1.0 - (-a1 * t[k]).exp()) / a1, (1.0 - (-a2 * t[k]).exp()) / a2);
                let want = [x1, 2.0 * x2, x1 - x2 + 0.5];
                for i in 0..3 {
                    assert_eq!(m.outputs[(i, k)], r.outputs[i * nt + k]);
                    assert!((r.outputs[i * nt + k] - want[i]).abs() < 1e-13, "{hold:?} y{i}[{k}]");
                }
                assert_eq!(m.states[(1, k)], r.states[nt + k]);
            }
        }
    }

    /// A discrete system steps its difference equation once a sample:
    /// `x[k+1] = a x[k] + (1 - a) u[k]` with `a = exp(-dt)` (the ZOH
    /// discretisation of `1 / (s + 1)`) under a unit step gives
    /// `y[k] = 1 - exp(-k dt)` exactly (0.632 at 1 s, where stepping the
    /// discrete matrices as continuous ones gave 0.155).
    #[test]
    fn discrete_system_steps_its_difference_equation() {
        let dt = 0.1_f64;
        let a = (-dt).exp();
        let sys = StateSpace::new(faer::mat![[a]], faer::mat![[1.0 - a]], faer::mat![[1.0]], faer::mat![[0.0]])
            .unwrap()
            .with_sample_time(Some(dt))
            .unwrap();
        let nt = 11;
        let t: Vec<f64> = (0..nt).map(|k| k as f64 * dt).collect();
        let u = Mat::from_fn(1, nt, |_, _| 1.0);
        for hold in [Hold::Zoh, Hold::Foh] {
            let r = forced_response_rows(&sys, &t, u.as_ref(), None, hold).unwrap();
            for k in 0..nt {
                let want = 1.0 - (-(k as f64) * dt).exp();
                assert!((r.outputs[k] - want).abs() < 1e-14, "{hold:?} y[{k}] = {} vs {want}", r.outputs[k]);
            }
        }
        // a grid not spaced by dt is refused, naming T
        let t2: Vec<f64> = (0..nt).map(|k| k as f64 * 0.05).collect();
        let err = forced_response(&sys, &t2, u.as_ref(), None, Hold::Zoh).unwrap_err();
        assert!(err.to_string().contains("T must be spaced by the system's sample time"), "{err}");
    }
}
