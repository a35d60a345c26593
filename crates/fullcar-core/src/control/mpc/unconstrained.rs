//! The MPC QP's exact minimiser when no inequality is active, so that
//! clarabel can be skipped.
//!
//! Without its inequalities (and with the slacks at `e = 0`) the QP of
//! `qp.rs` is an equality-constrained LQ problem in the commands `v_k` and
//! the states `x_k`: stage cost `1/2 v'Rv v + x'Nv v + 1/2 x'Qx x + qv_k'v +
//! qx_k'x` (no state terms at `k = 0`, where `x_0` is data already folded
//! into `qv_0` and `d_0`), terminal cost `1/2 x'Xx x + qx_H'x`, dynamics
//! `x_{k+1} = Ad x_k + Bv v_k + d_k`, with `Rv, Nv, Qx, Xx, Bv` the blocks of
//! `P` and `A` and `qv, qx, d` read from the filled `q` and `b`. Its
//! minimiser comes from the backward Riccati recursion
//!
//! ```text
//! G_k = Rv + Bv'S_{k+1}Bv,  M_k = Nv' + Bv'S_{k+1}Ad,  K_k = G_k^-1 M_k,
//! S_k = Qx + Ad'S_{k+1}Ad - M_k'K_k,  S_H = Xx,
//! ```
//!
//! (fixed: computed once at construction, time-varying so that it does not
//! rely on `Xx` being the DARE solution), then per step the linear terms
//! `t_k = S_{k+1} d_k + p_{k+1}`, `g_k = qv_k + Bv't_k`,
//! `p_k = qx_k + Ad't_k - K_k'g_k` (`p_H = qx_H`) backwards, and the moves
//! `v_k = -K_k x_k - G_k^-1 g_k` forwards. Cost per step: `O(H n^2)`, a few
//! microseconds, no allocation.
//!
//! **Exactness.** If that point (with `e = 0`) satisfies every inequality
//! row of the QP (`b - A z >= 0`: every `|v| <= F`, every predicted travel
//! within its limit), it is the QP's minimiser: the KKT conditions hold
//! with zero multipliers on the command and travel rows and the multiplier
//! `rho` (the slack cost's gradient at zero) on `e >= 0`, and the QP is
//! strictly convex (`R > 0`, the states fixed by the commands, the slack
//! cost strictly convex), so the minimiser is unique. Otherwise clarabel
//! solves the full QP. A non-finite point fails the check.

use super::model::DiscreteModel;
use super::qp::MpcQp;
use crate::control::weights::FORCE_SCALE_N;
use crate::lti::check::symmetrize;
use crate::lti::ColMajor;
use faer::linalg::solvers::Solve;
use faer::{Mat, Scale};

/// Riccati gains of the unconstrained QP and the per-step buffers.
pub(crate) struct Unconstrained {
    ad: ColMajor,
    adt: ColMajor,
    bv: ColMajor,
    bvt: ColMajor,
    /// Per stage `k = 0..H-1`: `S_{k+1}`, `G_k^-1`, `K_k`, `K_k'`.
    s_next: Vec<ColMajor>,
    ginv: Vec<ColMajor>,
    kv: Vec<ColMajor>,
    kvt: Vec<ColMajor>,
    /// The inequality rows of `A` on the command and state columns, by row
    /// (CSR; the slack columns are zero in the candidate): row `i` is
    /// `row_ptr[i]..row_ptr[i + 1]`, QP row `eq_rows + i`.
    eq_rows: usize,
    row_ptr: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    /// `G_k^-1 g_k` per stage (flat), the candidate `z`, scratch.
    ff: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    t: Vec<f64>,
    g: Vec<f64>,
    tmp: Vec<f64>,
    x: Vec<f64>,
}

impl Unconstrained {
    /// The recursion for `qp`, built on `model` (the same scalings as `qp.rs`).
    pub fn new(model: &DiscreteModel, qp: &MpcQp) -> Self {
        let (h, n, m) = (qp.lay.h, qp.lay.n, qp.lay.m);
        let fs = FORCE_SCALE_N;
        let rv = &model.r * Scale(2.0 * fs * fs);
        let nvt = model.n_cross.transpose() * Scale(2.0 * fs);
        let qx = &model.q * Scale(2.0);
        let bv = &model.bu * Scale(fs);
        let ad = &model.ad;
        let mut s = &model.x_term * Scale(2.0);
        let (mut s_next, mut ginv, mut kv, mut kvt) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..h {
            let bts = bv.transpose() * &s;
            let g = &rv + &bts * &bv;
            let mk = &nvt + &bts * ad;
            let gi = g.partial_piv_lu().solve(Mat::<f64>::identity(m, m));
            let k = &gi * &mk;
            s_next.push(ColMajor::from_faer(s.as_ref()));
            ginv.push(ColMajor::from_faer(gi.as_ref()));
            kv.push(ColMajor::from_faer(k.as_ref()));
            kvt.push(ColMajor::from_faer(k.transpose()));
            let s_k = &qx + ad.transpose() * &s * ad - mk.transpose() * &k;
            s = symmetrize(s_k.as_ref());
        }
        for v in [&mut s_next, &mut ginv, &mut kv, &mut kvt] {
            v.reverse();
        }
        let (eq_rows, n_vx) = (h * n, qp.lay.x(h) + n);
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); qp.lay.n_rows() - eq_rows];
        for j in 0..n_vx {
            for idx in qp.a.colptr[j]..qp.a.colptr[j + 1] {
                if let Some(r) = qp.a.rowval[idx].checked_sub(eq_rows) {
                    rows[r].push((j, qp.a.nzval[idx]));
                }
            }
        }
        let mut row_ptr = vec![0];
        let (mut cols, mut vals) = (Vec::new(), Vec::new());
        for r in &rows {
            cols.extend(r.iter().map(|e| e.0));
            vals.extend(r.iter().map(|e| e.1));
            row_ptr.push(cols.len());
        }
        Self {
            ad: ColMajor::from_faer(ad.as_ref()),
            adt: ColMajor::from_faer(ad.transpose()),
            bv: ColMajor::from_faer(bv.as_ref()),
            bvt: ColMajor::from_faer(bv.transpose()),
            s_next,
            ginv,
            kv,
            kvt,
            eq_rows,
            row_ptr,
            cols,
            vals,
            ff: vec![0.0; h * m],
            z: vec![0.0; qp.lay.n_var()],
            p: vec![0.0; n],
            t: vec![0.0; n],
            g: vec![0.0; m],
            tmp: vec![0.0; n],
            x: vec![0.0; n],
        }
    }

    /// Computes the unconstrained minimiser for the current `qp.q`, `qp.b`;
    /// true if it satisfies every inequality, i.e. it is the QP's solution
    /// ([`Self::z`]). Does not allocate.
    pub fn solve(&mut self, qp: &MpcQp) -> bool {
        let lay = qp.lay;
        let (h, n, m) = (lay.h, lay.n, lay.m);
        let (q, b) = (&qp.q, &qp.b);
        self.p.copy_from_slice(&q[lay.x(h)..lay.x(h) + n]);
        for k in (0..h).rev() {
            let d = &b[k * n..(k + 1) * n];
            self.s_next[k].mul_to(d, &mut self.t);
            add(&mut self.t, &self.p, 1.0);
            self.bvt.mul_to(&self.t, &mut self.g);
            add(&mut self.g, &q[lay.u(k)..lay.u(k) + m], 1.0);
            self.ginv[k].mul_to(&self.g, &mut self.ff[k * m..(k + 1) * m]);
            if k >= 1 {
                self.adt.mul_to(&self.t, &mut self.p);
                add(&mut self.p, &q[lay.x(k)..lay.x(k) + n], 1.0);
                self.kvt[k].mul_to(&self.g, &mut self.tmp);
                add(&mut self.p, &self.tmp, -1.0);
            }
        }
        // Forward: x_0's contribution is already in d_0 and qv_0.
        self.x.fill(0.0);
        for k in 0..h {
            let v = &mut self.z[lay.u(k)..lay.u(k) + m];
            self.kv[k].mul_to(&self.x, v);
            for (vi, fi) in v.iter_mut().zip(&self.ff[k * m..(k + 1) * m]) {
                *vi = -*vi - fi;
            }
            self.tmp.copy_from_slice(&b[k * n..(k + 1) * n]);
            self.ad.mul_add(&self.x, &mut self.tmp);
            self.bv.mul_add(&self.z[lay.u(k)..lay.u(k) + m], &mut self.tmp);
            self.x.copy_from_slice(&self.tmp);
            self.z[lay.x(k + 1)..lay.x(k + 1) + n].copy_from_slice(&self.x);
        }
        // Every inequality row (the slacks' columns are zero in z).
        b[self.eq_rows..].iter().zip(self.row_ptr.windows(2)).all(|(bi, r)| {
            let az: f64 = self.cols[r[0]..r[1]].iter().zip(&self.vals[r[0]..r[1]]).map(|(j, a)| a * self.z[*j]).sum();
            bi - az >= 0.0
        })
    }

    /// The last candidate: commands and states (slacks zero).
    pub fn z(&self) -> &[f64] {
        &self.z
    }
}

fn add(y: &mut [f64], x: &[f64], s: f64) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += s * xi;
    }
}

#[cfg(test)]
mod tests {
    //! The recursion against a dense solve of the equality-constrained QP's
    //! KKT system built from the QP's own `P`, `A` (an independent route).

    use super::*;
    use crate::control::{design_lqr, DesignModel, LqrSpec};
    use crate::model::{build_model, ModelKind};
    use crate::params::{Actuator, VehicleParams};
    use crate::sim::Plant;
    use rand::{Rng, SeedableRng};

    fn dense(m: &clarabel::algebra::CscMatrix<f64>, rows: usize, cols: usize) -> Mat<f64> {
        let mut d = Mat::zeros(rows, cols);
        for j in 0..cols {
            for idx in m.colptr[j]..m.colptr[j + 1] {
                if m.rowval[idx] < rows {
                    d[(m.rowval[idx], j)] += m.nzval[idx];
                }
            }
        }
        d
    }

    #[test]
    fn riccati_minimiser_solves_the_kkt_system_and_checks_the_bounds() {
        let v = VehicleParams::thesis();
        let plant = Plant::new(build_model(&v, ModelKind::Full, &Actuator::Ideal).unwrap()).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (dm, act) in [(DesignModel::Full, false), (DesignModel::Reduced(10), false), (DesignModel::Full, true)] {
            let spec = LqrSpec { design_model: dm, include_actuator_dynamics: act, ..Default::default() };
            let actuator = if act { Actuator::FirstOrder { bandwidth_hz: 10.0 } } else { Actuator::Ideal };
            let plant = if act {
                Plant::new(build_model(&v, ModelKind::Full, &actuator).unwrap()).unwrap()
            } else {
                plant.clone()
            };
            let design = design_lqr(&v, ModelKind::Full, &actuator, &spec).unwrap();
            let model = DiscreteModel::new(&design, &plant, 0.01).unwrap();
            let h = 4;
            let mut qp = MpcQp::new(&model, h, 1e9, 1e3, 1e5);
            let mut sc = Unconstrained::new(&model, &qp);
            let lay = qp.lay;
            let (nvx, neq) = (lay.x(h) + lay.n, h * lay.n);
            let x0: Vec<f64> = (0..lay.n).map(|_| rng.random_range(-0.01..0.01)).collect();
            let w: Vec<f64> = (0..(h + 1) * model.nw).map(|_| rng.random_range(-0.01..0.01)).collect();
            qp.fill(&x0, &w);
            assert!(sc.solve(&qp), "{dm:?}: bounds 1e9 N and 1 km must hold");
            // KKT: [P A'; A 0] [z; y] = [-q; b] on the commands and states.
            let pu = dense(&qp.p, nvx, nvx);
            let p = Mat::from_fn(nvx, nvx, |i, j| if i <= j { pu[(i, j)] } else { pu[(j, i)] });
            let a = dense(&qp.a, neq, nvx);
            let dim = nvx + neq;
            let kkt = Mat::from_fn(dim, dim, |i, j| match (i < nvx, j < nvx) {
                (true, true) => p[(i, j)],
                (true, false) => a[(j - nvx, i)],
                (false, true) => a[(i - nvx, j)],
                (false, false) => 0.0,
            });
            let rhs = Mat::from_fn(dim, 1, |i, _| if i < nvx { -qp.q[i] } else { qp.b[i - nvx] });
            let sol = kkt.partial_piv_lu().solve(&rhs);
            let scale = (0..nvx).map(|i| sol[(i, 0)].abs()).fold(0.0, f64::max);
            let err = (0..nvx).map(|i| (sol[(i, 0)] - sc.z()[i]).abs()).fold(0.0, f64::max);
            assert!(err <= 1e-9 * scale, "{dm:?}, actuator {act}: recursion vs dense KKT {err:e} (scale {scale:e})");
            assert!(sc.z()[nvx..].iter().all(|e| *e == 0.0), "slacks must be zero");
            // The same point against a bound it violates.
            let vmax = sc.z()[..lay.x(1)].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let mut tight = MpcQp::new(&model, h, 0.5 * vmax * FORCE_SCALE_N, 1e3, 1e5);
            tight.q[..nvx].copy_from_slice(&qp.q[..nvx]);
            tight.b[..neq].copy_from_slice(&qp.b[..neq]);
            assert!(!sc.solve(&tight), "{dm:?}: a command bound at half the peak must fail the check");
            let mut no_travel = MpcQp::new(&model, h, 1e9, 1e-9, 1e5);
            no_travel.fill(&x0, &w);
            assert!(!sc.solve(&no_travel), "{dm:?}: a 1e-9 m travel limit must fail the check");
        }
    }
}
