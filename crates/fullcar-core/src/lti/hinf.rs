//! H-infinity norm estimate by frequency sweep and local refinement.

use super::dense::{continuous, eigenvalues, singular_values, validate};
use super::freqresp::eval_tf;
use super::StateSpace;
use crate::error::{Error, Result};
use num_complex::Complex64;

/// The H-infinity norm `sup_w sigma_max(G(j w))` and where it is attained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// The (estimated) norm.
    pub value: f64,
    /// The angular frequency of the peak in rad/s (`0` for a DC peak,
    /// `f64::INFINITY` when the peak is the feed-through `D`).
    pub peak_frequency_rad_s: f64,
}

/// Grid points per decade of the initial sweep.
const POINTS_PER_DECADE: f64 = 60.0;
/// How many of the largest local maxima of the sweep are refined.
const REFINED_PEAKS: usize = 4;

/// Estimates the H-infinity norm of a stable continuous-time system.
///
/// Method: `sigma_max(G(j w))` on a logarithmic grid (60 points per decade)
/// from `min |p| / 100` to `max |p| * 100` over the poles `p`, plus `w = 0`,
/// every `|p|` and `|Im p|`, and `w -> inf` (`sigma_max(D)`); then the four
/// largest local maxima are refined by golden-section search in `log w`
/// between their grid neighbours to a relative width of `1e-10`. This is a
/// lower bound of the true norm that is accurate to near machine precision
/// for peaks the grid brackets (not the guaranteed bisection of Boyd,
/// Balakrishnan and Bruinsma).
///
/// Errors: a discrete-time system ([`Error::InvalidParameter`]), a pole with
/// `Re p >= 0` (the norm is infinite or undefined, [`Error::NoSolution`]
/// naming the pole).
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::{hinf_norm, StateSpace};
/// // G(s) = 4 / (s^2 + 0.4 s + 4): peak 1 / (2 z sqrt(1 - z^2)) with z = 0.1
/// let sys = StateSpace::new(mat![[0.0, 1.0], [-4.0, -0.4]], mat![[0.0], [4.0]],
///                           mat![[1.0, 0.0]], mat![[0.0]]).unwrap();
/// let h = hinf_norm(&sys).unwrap();
/// let z = 0.1f64;
/// assert!((h.value - 1.0 / (2.0 * z * (1.0 - z * z).sqrt())).abs() < 1e-9);
/// assert!((h.peak_frequency_rad_s - 2.0 * (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-4);
/// ```
pub fn hinf_norm(sys: &StateSpace) -> Result<HinfNorm> {
    continuous(sys)?;
    validate(sys)?;
    let poles = eigenvalues("A", sys.a.as_ref())?;
    if let Some(p) = poles.iter().find(|p| p.re >= 0.0) {
        return Err(Error::NoSolution(format!(
            "the H-infinity norm needs a stable system; pole {p} has Re >= 0"
        )));
    }
    let sigma = |w: f64| -> Result<f64> {
        let g = eval_tf(sys, Complex64::new(0.0, w))?;
        Ok(singular_values("G(jw)", g.as_ref())?.first().copied().unwrap_or(0.0))
    };
    let mut best = HinfNorm {
        value: singular_values("D", sys.d.as_ref())?.first().copied().unwrap_or(0.0),
        peak_frequency_rad_s: f64::INFINITY,
    };
    let dc = sigma(0.0)?;
    if dc >= best.value {
        best = HinfNorm { value: dc, peak_frequency_rad_s: 0.0 };
    }
    if poles.is_empty() {
        return Ok(best);
    }
    let mags: Vec<f64> = poles.iter().map(|p| p.norm()).collect();
    let lo = mags.iter().copied().fold(f64::INFINITY, f64::min) / 100.0;
    let hi = mags.iter().copied().fold(0.0, f64::max) * 100.0;
    let (llo, lhi) = (lo.log10(), hi.log10());
    let count = ((lhi - llo) * POINTS_PER_DECADE).ceil().max(1.0) as usize;
    let mut grid: Vec<f64> = (0..=count).map(|k| 10f64.powf(llo + (lhi - llo) * k as f64 / count as f64)).collect();
    grid.extend(poles.iter().flat_map(|p| [p.norm(), p.im.abs()]).filter(|w| *w > 0.0));
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let values = grid.iter().map(|&w| sigma(w)).collect::<Result<Vec<f64>>>()?;
    let mut peaks: Vec<usize> = (0..grid.len())
        .filter(|&k| {
            (k == 0 || values[k] >= values[k - 1]) && (k + 1 == grid.len() || values[k] >= values[k + 1])
        })
        .collect();
    peaks.sort_by(|&i, &j| values[j].total_cmp(&values[i]));
    for &k in peaks.iter().take(REFINED_PEAKS) {
        let a = grid[k.saturating_sub(1)].ln();
        let b = grid[(k + 1).min(grid.len() - 1)].ln();
        let (w, v) = golden_max(|x| sigma(x.exp()), a, b, grid[k].ln(), values[k])?;
        if v > best.value {
            best = HinfNorm { value: v, peak_frequency_rad_s: w.exp() };
        }
    }
    Ok(best)
}

/// Golden-section search for the maximum of `f` on `[a, b]`; returns the best
/// point seen, which is never worse than the starting guess `(x0, f0)`.
fn golden_max(f: impl Fn(f64) -> Result<f64>, mut a: f64, mut b: f64, x0: f64, f0: f64) -> Result<(f64, f64)> {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let mut best = (x0, f0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while (b - a).abs() > 1e-10 * (1.0 + a.abs().max(b.abs())) {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d)?;
        }
        for (x, v) in [(c, fc), (d, fd)] {
            if v > best.1 {
                best = (x, v);
            }
        }
    }
    Ok(best)
}
