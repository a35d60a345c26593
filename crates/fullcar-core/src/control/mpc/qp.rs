//! The condensed MPC quadratic program: fixed matrices, per-step vectors.
//!
//! The predicted states are eliminated with the prediction matrices,
//! `x_k = xf_k + sum_{j<k} Ad^{k-1-j} Bu u_j`, where the free response
//! `xf_0 = x_0`, `xf_{k+1} = Ad xf_k + Bw w_k` carries everything that
//! depends on the measured state and the road forecast. The variables are
//! `z = [v_0 .. v_{H-1}, e_1 .. e_c]`: commands in units of
//! [`FORCE_SCALE_N`] (`u = FORCE_SCALE_N v`) and one travel slack per
//! travel output (corner) for the whole horizon, in units of the travel
//! limit `L`. Clarabel's form `min 1/2 z'Pz + q'z` s.t. `Az + s = b`, `s`
//! in the nonnegative cone:
//!
//! * `|v_k| <= F / FORCE_SCALE_N`;
//! * `+-(M_k v) - L e <= L -+ yf_k` for `k = 1..H`, where `M_k v` is the
//!   forced part of the deflections `y_k = C_s x_k + D_su u_k + D_sw w_k`
//!   and `yf_k` their free part (`C_s xf_k + D_sw w_k`);
//! * `e >= 0`.
//!
//! Cost: `sum_{k<H} (x_k - s_k)'Q(x_k - s_k) + 2 (x_k - s_k)'N u_k + u_k'R u_k
//! + (x_H - s_H)'X(x_H - s_H) + H rho sum_o (e_o + e_o^2)`, where
//! `s_k = Xs w_k` is the car's steady state on the road `w_k`. `P` and `A`
//! are dense in `v` and fixed for the run; only `q` (through the free
//! response, by an adjoint recursion) and the travel rows of `b` change.
//!
//! One slack per output is the `max` over the horizon: `L e_o` is the worst
//! predicted excess of `|y_o|` over `L`. The linear term keeps the penalty
//! exact (no violation when the hard-constrained program is feasible and
//! the penalty exceeds the constraint multipliers, here summed over the
//! horizon, hence the factor `H`), and the slack enters only 2 H rows, so
//! the KKT system keeps the size of the command block (`H m + c`) instead
//! of growing by `H c` slack columns.

use super::model::DiscreteModel;
use crate::control::weights::FORCE_SCALE_N;
use crate::sim::Dense;
use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;
use faer::Mat;
use std::collections::BTreeMap;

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

/// The prediction matrix of the states on the commands:
/// block `(k, j)` (`k = 0..=H`, `j < H`) is `Ad^{k-1-j} Bu` for `j < k`.
fn prediction(model: &DiscreteModel, h: usize) -> Mat<f64> {
    let (n, m) = (model.n, model.m);
    let mut g = Mat::zeros((h + 1) * n, h * m);
    // Powers applied column block by column block: block (k, j) = Ad block (k-1, j).
    for j in 0..h {
        let mut blk = model.bu.clone();
        for k in j + 1..=h {
            for r in 0..n {
                for c in 0..m {
                    g[(k * n + r, j * m + c)] = blk[(r, c)];
                }
            }
            blk = &model.ad * &blk;
        }
    }
    g
}

/// The QP data and the dense kernels that refill `q` and `b`.
pub(crate) struct MpcQp {
    h: usize,
    n: usize,
    m: usize,
    c: usize,
    nw: usize,
    pub p: CscMatrix<f64>,
    pub a: CscMatrix<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
    pub q: Vec<f64>,
    pub b: Vec<f64>,
    travel_limit_m: f64,
    /// First travel row of `b` (upper bounds; the lower ones follow).
    travel_row0: usize,
    soc: bool,
    ad: Dense,
    adt: Dense,
    bw: Dense,
    xs: Dense,
    cs: Dense,
    dsw: Dense,
    q_w: Dense,
    x_w: Dense,
    /// `2 FORCE_SCALE_N Bu'`, `2 FORCE_SCALE_N N'`.
    bt2: Dense,
    nt2: Dense,
    /// Free response `xf_0 .. xf_H`, then `xf_k - s_k`; scratch vectors.
    xf: Vec<f64>,
    s: Vec<f64>,
    lam: Vec<f64>,
    lam_next: Vec<f64>,
    tmp: Vec<f64>,
    yf: Vec<f64>,
}

impl MpcQp {
    /// Builds the program for `model` with horizon `h`, command bound
    /// `force_limit_n`, travel limit `travel_limit_m` and slack penalty `rho`
    /// (per MPC step; the horizon's slack costs `h rho`).
    pub fn new(model: &DiscreteModel, h: usize, force_limit_n: f64, travel_limit_m: f64, rho: f64) -> Self {
        let (n, m, c) = (model.n, model.m, model.n_travel());
        let fs = FORCE_SCALE_N;
        let nu = h * m;
        let g = prediction(model, h);
        // Stage weights on the stacked states and commands.
        let mut qbar = Mat::zeros((h + 1) * n, (h + 1) * n);
        let mut nbar = Mat::zeros((h + 1) * n, nu);
        for k in 0..=h {
            let w = if k == h { &model.x_term } else { &model.q };
            for i in 0..n {
                for j in 0..n {
                    qbar[(k * n + i, k * n + j)] = w[(i, j)];
                }
            }
            if k < h {
                for i in 0..n {
                    for j in 0..m {
                        nbar[(k * n + i, k * m + j)] = model.n_cross[(i, j)];
                    }
                }
            }
        }
        let gn = g.transpose() * &nbar;
        let mut hess = g.transpose() * &qbar * &g + &gn + gn.transpose();
        for k in 0..h {
            for i in 0..m {
                for j in 0..m {
                    hess[(k * m + i, k * m + j)] += model.r[(i, j)];
                }
            }
        }
        let hess = Mat::from_fn(nu, nu, |i, j| fs * fs * (hess[(i, j)] + hess[(j, i)]));
        // Forced deflections: M_k = C_s G_k + D_su E_k.
        let cs_g = Mat::from_fn(h * c, nu, |r, col| {
            let (k, o) = (r / c + 1, r % c);
            let mut v: f64 = (0..n).map(|i| model.cs[(o, i)] * g[(k * n + i, col)]).sum();
            if col / m == k {
                v += model.dsu[(o, col % m)];
            }
            fs * v
        });
        let rho_h = rho * h as f64;
        let mut p = Triplets::default();
        p.block(0, 0, &hess, 1.0, true);
        for o in 0..c {
            p.add(nu + o, nu + o, 2.0 * rho_h);
        }
        let soc = std::env::var("FULLCAR_MPC_SOC").is_ok(); // EXPERIMENT
        let travel_row0 = 2 * nu;
        let slack_row0 = travel_row0 + 2 * h * c;
        let nr = slack_row0 + c;
        let mut a = Triplets::default();
        for i in 0..nu {
            a.add(i, i, 1.0);
            a.add(nu + i, i, -1.0);
        }
        let cones;
        if soc {
            // Travel row pairs (k, o): s0 = L (1 + e_o), s1 = yf + M v, |s1| <= s0.
            for r in 0..h * c {
                let r0 = travel_row0 + 2 * r;
                a.add(r0, nu + r % c, -travel_limit_m);
                for col in 0..nu {
                    a.add(r0 + 1, col, -cs_g[(r, col)]);
                }
            }
            let mut v = vec![SupportedConeT::NonnegativeConeT(2 * nu)];
            v.extend((0..h * c).map(|_| SupportedConeT::SecondOrderConeT(2)));
            v.push(SupportedConeT::NonnegativeConeT(c));
            cones = v;
        } else {
            a.block(travel_row0, 0, &cs_g, 1.0, false);
            a.block(travel_row0 + h * c, 0, &cs_g, -1.0, false);
            for r in 0..h * c {
                a.add(travel_row0 + r, nu + r % c, -travel_limit_m);
                a.add(travel_row0 + h * c + r, nu + r % c, -travel_limit_m);
            }
            cones = vec![SupportedConeT::NonnegativeConeT(nr)];
        }
        for o in 0..c {
            a.add(slack_row0 + o, nu + o, -1.0);
        }
        let mut q = vec![0.0; nu + c];
        q[nu..].fill(rho_h);
        let mut b = vec![0.0; nr];
        b[..2 * nu].fill(force_limit_n / fs);
        if soc {
            for r in 0..h * c {
                b[travel_row0 + 2 * r] = travel_limit_m;
            }
        }
        let scaled = |m: &Mat<f64>, s: f64| Dense::from_faer((m * faer::Scale(s)).as_ref());
        Self {
            h,
            n,
            m,
            c,
            nw: model.nw,
            p: p.csc(nu + c, nu + c),
            a: a.csc(nr, nu + c),
            cones,
            soc,
            q,
            b,
            travel_limit_m,
            travel_row0,
            ad: Dense::from_faer(model.ad.as_ref()),
            adt: Dense::from_faer(model.ad.transpose()),
            bw: Dense::from_faer(model.bw.as_ref()),
            xs: Dense::from_faer(model.xs.as_ref()),
            cs: Dense::from_faer(model.cs.as_ref()),
            dsw: Dense::from_faer(model.dsw.as_ref()),
            q_w: Dense::from_faer(model.q.as_ref()),
            x_w: Dense::from_faer(model.x_term.as_ref()),
            bt2: scaled(&model.bu.transpose().to_owned(), 2.0 * fs),
            nt2: scaled(&model.n_cross.transpose().to_owned(), 2.0 * fs),
            xf: vec![0.0; (h + 1) * n],
            s: vec![0.0; n],
            lam: vec![0.0; n],
            lam_next: vec![0.0; n],
            tmp: vec![0.0; m],
            yf: vec![0.0; c],
        }
    }

    /// Refills `q` and `b` for the design state `x0` and the road forecast
    /// `w` (`H + 1` road vectors of the design model's road inputs, flat).
    /// Does not allocate.
    pub fn fill(&mut self, x0: &[f64], w: &[f64]) {
        let (h, n, m, c, nw) = (self.h, self.n, self.m, self.c, self.nw);
        let wk = |k: usize| &w[k * nw..(k + 1) * nw];
        // Free response xf_{k+1} = Ad xf_k + Bw w_k, and the travel bounds.
        self.xf[..n].copy_from_slice(x0);
        for k in 0..h {
            let (done, next) = self.xf.split_at_mut((k + 1) * n);
            let (cur, next) = (&done[k * n..], &mut next[..n]);
            self.ad.mul_to(cur, next);
            self.bw.mul_add(wk(k), next);
        }
        for k in 1..=h {
            self.dsw.mul_to(wk(k), &mut self.yf);
            self.cs.mul_add(&self.xf[k * n..(k + 1) * n], &mut self.yf);
            if self.soc {
                for (o, y) in self.yf.iter().enumerate() {
                    self.b[self.travel_row0 + 2 * ((k - 1) * c + o) + 1] = *y;
                }
                continue;
            }
            let up = self.travel_row0 + (k - 1) * c;
            let lo = up + h * c;
            for (o, y) in self.yf.iter().enumerate() {
                self.b[up + o] = self.travel_limit_m - y;
                self.b[lo + o] = self.travel_limit_m + y;
            }
        }
        // Deviations from the steady state, in place: xf_k <- xf_k - Xs w_k.
        for k in 0..=h {
            self.xs.mul_to(wk(k), &mut self.s);
            for (x, s) in self.xf[k * n..(k + 1) * n].iter_mut().zip(&self.s) {
                *x -= s;
            }
        }
        // Adjoint: lam_H = X d_H, lam_k = Q d_k + Ad' lam_{k+1};
        // q_j = 2 fs (Bu' lam_{j+1} + N' d_j).
        self.x_w.mul_to(&self.xf[h * n..], &mut self.lam);
        for j in (0..h).rev() {
            let d = &self.xf[j * n..(j + 1) * n];
            let qj = &mut self.q[j * m..(j + 1) * m];
            self.bt2.mul_to(&self.lam, qj);
            self.nt2.mul_to(d, &mut self.tmp);
            for (qi, t) in qj.iter_mut().zip(&self.tmp) {
                *qi += t;
            }
            if j > 0 {
                self.q_w.mul_to(d, &mut self.lam_next);
                self.adt.mul_add(&self.lam, &mut self.lam_next);
                std::mem::swap(&mut self.lam, &mut self.lam_next);
            }
        }
    }

    /// The first command `u_0` (N) from a solution vector.
    pub fn first_move(&self, z: &[f64], u: &mut [f64]) {
        for (ui, vi) in u.iter_mut().zip(&z[..self.m]) {
            *ui = FORCE_SCALE_N * vi;
        }
    }
}
