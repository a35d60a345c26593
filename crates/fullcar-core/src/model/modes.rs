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
    /// The state with the largest share of the mode's eigenvector, scaled so
    /// that states of different units compare (each state's share is
    /// `|v_i| * sqrt(energy weight)` for positions, `|v_i|` otherwise,
    /// normalised per unit group).
    pub dominant_state: String,
}

/// The modes of `sys`, sorted by natural frequency. Pairs are listed once.
///
/// ```
/// use fullcar_core::{params::{VehicleParams, Actuator}, model::{ModelKind, build_model, modes}};
/// let sys = build_model(&VehicleParams::thesis(), ModelKind::Quarter, &Actuator::Ideal).unwrap();
/// let m = modes(&sys).unwrap();
/// assert_eq!(m.len(), 2); // body bounce and wheel hop
/// assert!(m[0].natural_frequency_hz < 2.0 && m[1].natural_frequency_hz > 8.0);
/// ```
pub fn modes(sys: &StateSpace) -> Result<Vec<Mode>> {
    if sys.nx() == 0 {
        return Ok(Vec::new());
    }
    let eig = sys
        .a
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
        // Relative share of each state, normalised by the column's largest
        // entry within states of the same family (positions vs rates differ
        // by the factor |p|, which we remove).
        let mut best = (0usize, -1.0f64);
        for i in 0..n {
            let v = vecs[(i, k)];
            let mut w = (v.re * v.re + v.im * v.im).sqrt();
            let name = &sys.state_names[i];
            if name.ends_with("_rate") || name.starts_with("wheel_vel") {
                w /= mag.max(1e-12);
            }
            if name.starts_with("valve") || name.starts_with("actuator_force") {
                w = 0.0; // force-unit states are not comparable; label by motion
            }
            if w > best.1 {
                best = (i, w);
            }
        }
        let dominant = if best.1 > 0.0 { sys.state_names[best.0].clone() } else { "actuator".to_string() };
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
