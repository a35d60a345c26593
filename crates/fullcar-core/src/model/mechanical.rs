//! Assembly of the second-order mechanical model and its first-order form.

use super::kind::Layout;
use super::outputs::mechanical_outputs;
use crate::error::Result;
use crate::lti::StateSpace;
use faer::Mat;

/// The second-order matrices `M q'' + C q' + K q = S' u + W' K_t r + W' C_t r'`.
#[derive(Debug, Clone)]
pub struct MechanicalMatrices {
    /// Mass matrix (diagonal), `nq x nq`.
    pub m: Mat<f64>,
    /// Damping matrix, `nq x nq`.
    pub c: Mat<f64>,
    /// Stiffness matrix, `nq x nq`.
    pub k: Mat<f64>,
    /// Suspension deflection map `d = S q` (body minus wheel), `nc x nq`.
    pub s: Mat<f64>,
    /// Wheel selector `z_wheel = W q`, `nc x nq`.
    pub w: Mat<f64>,
    /// Suspension spring per corner.
    pub ks: Vec<f64>,
    /// Suspension damper per corner.
    pub cs: Vec<f64>,
    /// Tyre stiffness per corner.
    pub kt: Vec<f64>,
    /// Tyre damping per corner.
    pub ct: Vec<f64>,
}

fn diag(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 })
}

impl MechanicalMatrices {
    /// Assembles the matrices of `layout` (see the module docs for the derivation).
    pub fn new(layout: &Layout) -> Self {
        let nb = layout.body.len();
        let nc = layout.corners.len();
        let nq = nb + nc;
        let masses = layout.masses();
        let s = Mat::from_fn(nc, nq, |i, j| {
            let c = &layout.corners[i];
            if j < nb {
                layout.body[j].0.corner_gain(c.x_m, c.y_m)
            } else if j - nb == i {
                -1.0
            } else {
                0.0
            }
        });
        let w = Mat::from_fn(nc, nq, |i, j| if j >= nb && j - nb == i { 1.0 } else { 0.0 });
        let ks: Vec<f64> = layout.corners.iter().map(|c| c.spring_n_per_m).collect();
        let cs: Vec<f64> = layout.corners.iter().map(|c| c.damper_ns_per_m).collect();
        let kt: Vec<f64> = layout.corners.iter().map(|c| c.tyre_stiffness_n_per_m).collect();
        let ct: Vec<f64> = layout.corners.iter().map(|c| c.tyre_damping_ns_per_m).collect();
        // P' diag(d) P summed corner by corner in a fixed order, without
        // fused multiply-adds, so that mirrored corners cancel exactly and a
        // symmetric car keeps roll at exactly zero on a symmetric road.
        let quad = |p: &Mat<f64>, d: &[f64]| {
            Mat::from_fn(nq, nq, |i, j| {
                let mut acc = 0.0;
                for (c, dc) in d.iter().enumerate() {
                    acc += (p[(c, i)] * dc) * p[(c, j)];
                }
                acc
            })
        };
        let mut k = quad(&s, &ks) + quad(&w, &kt);
        // Anti-roll bars: the energy k (d_l - d_r)^2 / 2 of each, on the
        // rows S_l - S_r (none when no bar is fitted: K is then unchanged).
        if !layout.anti_roll_bars.is_empty() {
            let bars = &layout.anti_roll_bars;
            let rows = Mat::from_fn(bars.len(), nq, |b, j| s[(bars[b].left, j)] - s[(bars[b].right, j)]);
            let rates: Vec<f64> = bars.iter().map(|b| b.rate_n_per_m).collect();
            k = k + quad(&rows, &rates);
        }
        let c = quad(&s, &cs) + quad(&w, &ct);
        Self { m: diag(&masses), c, k, s, w, ks, cs, kt, ct }
    }

    /// Number of generalised coordinates.
    pub fn nq(&self) -> usize {
        self.m.nrows()
    }

    /// Kinetic plus potential energy of state `x = [q, q']` with the road at 0.
    pub fn energy(&self, x: &[f64]) -> f64 {
        let nq = self.nq();
        let (q, v) = x.split_at(nq);
        let mut e = 0.0;
        for i in 0..nq {
            for j in 0..nq {
                e += 0.5 * (v[i] * self.m[(i, j)] * v[j] + q[i] * self.k[(i, j)] * q[j]);
            }
        }
        e
    }
}

/// The first-order mechanical model of `layout`: states `[q, q']`, inputs
/// `force_*`, `road_*` (and `road_rate_*` when a tyre has damping), every
/// named output.
pub fn mechanical_model(layout: &Layout) -> Result<StateSpace> {
    let mm = MechanicalMatrices::new(layout);
    let nq = mm.nq();
    let nc = layout.corners.len();
    let nx = 2 * nq;
    let minv: Vec<f64> = (0..nq).map(|i| 1.0 / mm.m[(i, i)]).collect();
    let with_rates = layout.has_tyre_damping();
    let nu = if with_rates { 3 * nc } else { 2 * nc };

    // Generalised forces per unit input: [S' | W' K_t | W' C_t].
    let force_map = Mat::from_fn(nq, nu, |i, j| {
        let (block, c) = (j / nc, j % nc);
        match block {
            0 => mm.s[(c, i)],
            1 => mm.w[(c, i)] * mm.kt[c],
            _ => mm.w[(c, i)] * mm.ct[c],
        }
    });
    let a = Mat::from_fn(nx, nx, |i, j| {
        if i < nq {
            if j == i + nq { 1.0 } else { 0.0 }
        } else {
            let r = i - nq;
            if j < nq { -minv[r] * mm.k[(r, j)] } else { -minv[r] * mm.c[(r, j - nq)] }
        }
    });
    let b = Mat::from_fn(nx, nu, |i, j| if i < nq { 0.0 } else { minv[i - nq] * force_map[(i - nq, j)] });

    let mut state_names = layout.coordinate_names();
    state_names.extend(layout.velocity_names());
    let mut input_names: Vec<String> = layout.corners.iter().map(|c| format!("force_{}", c.name)).collect();
    input_names.extend(layout.corners.iter().map(|c| format!("road_{}", c.name)));
    if with_rates {
        input_names.extend(layout.corners.iter().map(|c| format!("road_rate_{}", c.name)));
    }
    let (c, d, output_names) = mechanical_outputs(layout, &mm, a.as_ref(), b.as_ref());
    StateSpace::with_names(a, b, c, d, state_names, input_names, output_names)
}
