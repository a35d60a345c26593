//! Natural frequencies and damping ratios of a model's modes.

use crate::error::{Error, Result};
use crate::lti::StateSpace;
use num_complex::Complex64;

/// One mode: a real pole or a complex-conjugate pair (listed once).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// The pole (upper half-plane member of a pair).
    pub pole: Complex64,
    /// Natural frequency `|pole| / 2 pi`, Hz.
    pub natural_frequency_hz: f64,
    /// Damping ratio `-Re(pole) / |pole|` (1 for a real stable pole).
    pub damping_ratio: f64,
    /// Damped frequency `Im(pole) / 2 pi`, Hz (0 for a real pole).
    pub damped_frequency_hz: f64,
    /// The generalised coordinate with the largest share of the mode's
    /// kinetic energy (`m_i |v_i|^2` over the velocity states), e.g. `heave`,
    /// `pitch`, `wheel_z_fl`; for systems without masses, the state with the
    /// largest eigenvector entry.
    pub dominant_state: String,
}

/// The modes of `sys`, sorted by natural frequency. Pairs are listed once.
/// `masses` gives the inertia of each generalised coordinate of a
/// mechanical model whose states start with `[q, q']` (as built by
/// [`build_model`](super::build_model)); it labels each mode by its
/// dominant coordinate. Without it the largest eigenvector entry is used.
///
/// ```
/// use fullcar_core::{params::{VehicleParams, Actuator}, model::{ModelKind, build_model, modes, Layout}};
/// let v = VehicleParams::thesis();
/// let sys = build_model(&v, ModelKind::Quarter, &Actuator::Ideal).unwrap();
/// let m = modes(&sys, Some(&Layout::new(&v, ModelKind::Quarter).masses())).unwrap();
/// assert_eq!(m.len(), 2); // body bounce and wheel hop
/// assert_eq!(m[0].dominant_state, "heave");
/// assert!(m[0].natural_frequency_hz < 2.0 && m[1].natural_frequency_hz > 8.0);
/// ```
pub fn modes(sys: &StateSpace, masses: Option<&[f64]>) -> Result<Vec<Mode>> {
    if sys.nx() == 0 {
        return Ok(Vec::new());
    }
    if let Some(m) = masses {
        if 2 * m.len() > sys.nx() {
            return Err(Error::Dimension(format!("{} masses for a model of {} states", m.len(), sys.nx())));
        }
    }
    // Balance first (see StateSpace::poles); eigenvectors map back by E.
    let e = crate::lti::balance::balance(sys.a.as_ref());
    let eig = crate::lti::balanced(sys.a.as_ref())
        .eigen()
        .map_err(|e| Error::Numerical(format!("eigendecomposition of A did not converge: {e:?}")))?;
    let vals = eig.S();
    let vecs = eig.U();
    let n = sys.nx();
    let mut out = Vec::new();
    for k in 0..n {
        let p = vals[k];
        let p = Complex64::new(p.re, p.im);
        if p.im < 0.0 {
            continue;
        }
        let mag = p.norm();
        let share = |i: usize| {
            let v = vecs[(i, k)];
            (v.re * v.re + v.im * v.im) * e[i] * e[i]
        };
        let dominant = match masses {
            Some(m) => {
                let nq = m.len();
                let best = (0..nq).max_by(|&i, &j| (m[i] * share(nq + i)).total_cmp(&(m[j] * share(nq + j))));
                best.map(|i| sys.state_names[i].clone()).unwrap_or_default()
            }
            None => (0..n)
                .max_by(|&i, &j| share(i).total_cmp(&share(j)))
                .map(|i| sys.state_names[i].clone())
                .unwrap_or_default(),
        };
        out.push(Mode {
            pole: p,
            natural_frequency_hz: mag / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -p.re / mag } else { 0.0 },
            damped_frequency_hz: p.im / (2.0 * std::f64::consts::PI),
            dominant_state: dominant,
        });
    }
    out.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    Ok(out)
}
