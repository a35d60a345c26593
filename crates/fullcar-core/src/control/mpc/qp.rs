//! The sparse MPC quadratic program: fixed matrices, per-step vectors.
//!
//! Variables `z = [v_0 .. v_{H-1}, x_1 .. x_H, e_1 .. e_H]`: commands in
//! units of [`FORCE_SCALE_N`] (`u = FORCE_SCALE_N v`), predicted design
//! states, and travel slacks in units of the travel limit `L`. Clarabel's
//! form `min 1/2 z'Pz + q'z` s.t. `Az + s = b`, `s` in the cones:
//!
//! * zero cone: `x_{k+1} - Ad x_k - Bu u_k = Bw w_k` (`x_0` given);
//! * nonnegative cone: `|v_k| <= F / FORCE_SCALE_N`;
//!   `+-(C_s x_k + D_su u_k) - L e_k <= L -+ D_sw w_k` for `k = 1..H`;
//!   `e_k >= 0`.
//!
//! Cost: `sum_{k<H} (x_k - s_k)'Q(x_k - s_k) + 2 (x_k - s_k)'N u_k + u_k'R u_k
//! + (x_H - s_H)'X(x_H - s_H) + rho sum(e + e^2)`, where `s_k = Xs w_k` is
//! the car's steady state on the road `w_k`. Only `q` and `b` change from
//! step to step; `P` and `A` keep their sparsity pattern (no explicit zeros).

use super::model::DiscreteModel;
use crate::control::weights::FORCE_SCALE_N;
use crate::lti::ColMajor;
use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;
use faer::Mat;
use std::collections::BTreeMap;

/// Where each block lives in `z` and in the constraint rows.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    pub h: usize,
    pub n: usize,
    pub m: usize,
    pub c: usize,
}

impl Layout {
    pub fn u(&self, k: usize) -> usize {
        k * self.m
    }
    pub fn x(&self, k: usize) -> usize {
        self.h * self.m + (k - 1) * self.n
    }
    fn e(&self, k: usize) -> usize {
        self.h * (self.m + self.n) + (k - 1) * self.c
    }
    pub fn n_var(&self) -> usize {
        self.h * (self.m + self.n + self.c)
    }
    fn force_row(&self, k: usize, upper: bool) -> usize {
        self.h * self.n + if upper { 0 } else { self.h * self.m } + k * self.m
    }
    fn travel_row(&self, k: usize, upper: bool) -> usize {
        self.h * (self.n + 2 * self.m) + if upper { 0 } else { self.h * self.c } + (k - 1) * self.c
    }
    fn slack_row(&self, k: usize) -> usize {
        self.h * (self.n + 2 * self.m + 2 * self.c) + (k - 1) * self.c
    }
    pub fn n_rows(&self) -> usize {
        self.h * (self.n + 2 * self.m + 3 * self.c)
    }
}

/// Sums triplets, drops exact zeros, builds a CSC matrix.
#[derive(Default)]
struct Triplets(BTreeMap<(usize, usize), f64>);

impl Triplets {
    fn add(&mut self, row: usize, col: usize, v: f64) {
        if v != 0.0 {
            *self.0.entry((col, row)).or_insert(0.0) += v;
        }
    }
    fn block(&mut self, r0: usize, c0: usize, m: &Mat<f64>, scale: f64, upper_only: bool) {
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                if !upper_only || r0 + i <= c0 + j {
                    self.add(r0 + i, c0 + j, scale * m[(i, j)]);
                }
            }
        }
    }
    fn csc(self, nrows: usize, ncols: usize) -> CscMatrix<f64> {
        let mut colptr = vec![0usize; ncols + 1];
        let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
        for ((c, r), v) in self.0 {
            if v != 0.0 {
                colptr[c + 1] += 1;
                rowval.push(r);
                nzval.push(v);
            }
        }
        for c in 0..ncols {
            colptr[c + 1] += colptr[c];
        }
        CscMatrix::new(nrows, ncols, colptr, rowval, nzval)
    }
}

/// The QP data and the dense kernels that refill `q` and `b`.
pub(crate) struct MpcQp {
    pub lay: Layout,
    pub p: CscMatrix<f64>,
    pub a: CscMatrix<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
    pub q: Vec<f64>,
    pub b: Vec<f64>,
    nw: usize,
    travel_limit_m: f64,
    ad: ColMajor,
    bw: ColMajor,
    xs: ColMajor,
    dsw: ColMajor,
    /// `2 FORCE_SCALE_N N'`, `2 Q`, `2 X`.
    nt2: ColMajor,
    q2: ColMajor,
    x2: ColMajor,
    /// Steady states `s_0 .. s_H`, and one state-sized scratch vector.
    s: Vec<f64>,
    tmp: Vec<f64>,
}

impl MpcQp {
    /// Builds the program for `model` with horizon `h`, command bound
    /// `force_limit_n`, travel limit `travel_limit_m` and slack penalty `rho`.
    pub fn new(model: &DiscreteModel, h: usize, force_limit_n: f64, travel_limit_m: f64, rho: f64) -> Self {
        let lay = Layout { h, n: model.n, m: model.m, c: model.n_travel() };
        let fs = FORCE_SCALE_N;
        let mut p = Triplets::default();
        let mut a = Triplets::default();
        for k in 0..h {
            p.block(lay.u(k), lay.u(k), &model.r, 2.0 * fs * fs, true);
            if k >= 1 {
                p.block(lay.x(k), lay.x(k), &model.q, 2.0, true);
                p.block(lay.u(k), lay.x(k), &model.n_cross.transpose().to_owned(), 2.0 * fs, true);
            }
            // Dynamics row block k: x_{k+1} - Ad x_k - Bu u_k = Bw w_k.
            let r0 = k * lay.n;
            for i in 0..lay.n {
                a.add(r0 + i, lay.x(k + 1) + i, 1.0);
            }
            if k >= 1 {
                a.block(r0, lay.x(k), &model.ad, -1.0, false);
            }
            a.block(r0, lay.u(k), &model.bu, -fs, false);
            for i in 0..lay.m {
                a.add(lay.force_row(k, true) + i, lay.u(k) + i, 1.0);
                a.add(lay.force_row(k, false) + i, lay.u(k) + i, -1.0);
            }
        }
        p.block(lay.x(h), lay.x(h), &model.x_term, 2.0, true);
        for k in 1..=h {
            for (upper, sign) in [(true, 1.0), (false, -1.0)] {
                let r0 = lay.travel_row(k, upper);
                a.block(r0, lay.x(k), &model.cs, sign, false);
                if k < h {
                    a.block(r0, lay.u(k), &model.dsu, sign * fs, false);
                }
                for o in 0..lay.c {
                    a.add(r0 + o, lay.e(k) + o, -travel_limit_m);
                }
            }
            for o in 0..lay.c {
                a.add(lay.slack_row(k) + o, lay.e(k) + o, -1.0);
                p.add(lay.e(k) + o, lay.e(k) + o, 2.0 * rho);
            }
        }
        let nv = lay.n_var();
        let nr = lay.n_rows();
        let mut q = vec![0.0; nv];
        let mut b = vec![0.0; nr];
        for k in 1..=h {
            q[lay.e(k)..lay.e(k) + lay.c].fill(rho);
        }
        for k in 0..h {
            for upper in [true, false] {
                let r = lay.force_row(k, upper);
                b[r..r + lay.m].fill(force_limit_n / fs);
            }
        }
        let cones = vec![
            SupportedConeT::ZeroConeT(h * lay.n),
            SupportedConeT::NonnegativeConeT(nr - h * lay.n),
        ];
        let scaled = |m: &Mat<f64>, s: f64| ColMajor::from_faer((m * faer::Scale(s)).as_ref());
        Self {
            lay,
            p: p.csc(nv, nv),
            a: a.csc(nr, nv),
            cones,
            q,
            b,
            nw: model.nw,
            travel_limit_m,
            ad: ColMajor::from_faer(model.ad.as_ref()),
            bw: ColMajor::from_faer(model.bw.as_ref()),
            xs: ColMajor::from_faer(model.xs.as_ref()),
            dsw: ColMajor::from_faer(model.dsw.as_ref()),
            nt2: scaled(&model.n_cross.transpose().to_owned(), 2.0 * fs),
            q2: scaled(&model.q, 2.0),
            x2: scaled(&model.x_term, 2.0),
            s: vec![0.0; (h + 1) * model.n],
            tmp: vec![0.0; model.n],
        }
    }

    /// Refills `q` and `b` for the design state `x0` and the road forecast
    /// `w` (`H + 1` road vectors of the design model's road inputs, flat).
    /// Does not allocate.
    pub fn fill(&mut self, x0: &[f64], w: &[f64]) {
        let Layout { h, n, m, c } = self.lay;
        let nw = self.nw;
        for k in 0..=h {
            self.xs.mul_to(&w[k * nw..(k + 1) * nw], &mut self.s[k * n..(k + 1) * n]);
        }
        // Dynamics right-hand sides.
        self.bw.mul_to(&w[..nw], &mut self.b[..n]);
        self.ad.mul_add(x0, &mut self.b[..n]);
        for k in 1..h {
            self.bw.mul_to(&w[k * nw..(k + 1) * nw], &mut self.b[k * n..(k + 1) * n]);
        }
        // Travel bounds.
        for k in 1..=h {
            let (up, lo) = (self.lay.travel_row(k, true), self.lay.travel_row(k, false));
            self.dsw.mul_to(&w[k * nw..(k + 1) * nw], &mut self.b[up..up + c]);
            for o in 0..c {
                let d = self.b[up + o];
                self.b[up + o] = self.travel_limit_m - d;
                self.b[lo + o] = self.travel_limit_m + d;
            }
        }
        // Linear cost: commands.
        for (t, (xi, si)) in self.tmp.iter_mut().zip(x0.iter().zip(&self.s[..n])) {
            *t = xi - si;
        }
        self.nt2.mul_to(&self.tmp, &mut self.q[..m]);
        for k in 1..h {
            let u0 = self.lay.u(k);
            self.nt2.mul_to(&self.s[k * n..(k + 1) * n], &mut self.q[u0..u0 + m]);
            self.q[u0..u0 + m].iter_mut().for_each(|v| *v = -*v);
        }
        // Linear cost: states.
        for k in 1..=h {
            let x0k = self.lay.x(k);
            let wgt = if k == h { &self.x2 } else { &self.q2 };
            wgt.mul_to(&self.s[k * n..(k + 1) * n], &mut self.q[x0k..x0k + n]);
            self.q[x0k..x0k + n].iter_mut().for_each(|v| *v = -*v);
        }
    }

    /// The first command `u_0` (N) from a solution vector.
    pub fn first_move(&self, z: &[f64], u: &mut [f64]) {
        for (ui, vi) in u.iter_mut().zip(&z[..self.lay.m]) {
            *ui = FORCE_SCALE_N * vi;
        }
    }
}
