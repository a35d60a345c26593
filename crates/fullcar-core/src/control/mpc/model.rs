//! The MPC's discrete-time prediction model, its weights and its terminal
//! cost, derived from an [`LqrDesign`].

use crate::control::weights::command_inputs;
use crate::control::LqrDesign;
use crate::error::{Error, Result};
use crate::lti::{c2d, dare};
use crate::sim::{Plant, CORNERS};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// One road input of the design model: its corner and whether it is a rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RoadInput {
    pub corner: usize,
    pub is_rate: bool,
}

/// `x+ = Ad x + Bu u + Bw w` at the MPC sample time, with the stage weights
/// (continuous ride weights; see the module docs), the DARE terminal weight
/// and gain, the road steady-state map and the travel outputs.
#[derive(Debug, Clone)]
pub(crate) struct DiscreteModel {
    pub n: usize,
    pub m: usize,
    pub nw: usize,
    pub ad: Mat<f64>,
    pub bu: Mat<f64>,
    pub bw: Mat<f64>,
    pub road: Vec<RoadInput>,
    pub q: Mat<f64>,
    pub r: Mat<f64>,
    pub n_cross: Mat<f64>,
    /// DARE solution on `(Ad, Bu, Q, R, N)`: the terminal weight.
    pub x_term: Mat<f64>,
    /// DARE gain, `u = -K x` on the design (possibly reduced) states.
    pub k: Mat<f64>,
    /// Steady state on a constant road: `x_ss = Xs w` (zero on rate columns).
    pub xs: Mat<f64>,
    /// Suspension-deflection outputs: `C`, `D` on commands, `D` on road.
    pub cs: Mat<f64>,
    pub dsu: Mat<f64>,
    pub dsw: Mat<f64>,
    /// Plant state -> design state (`T_left S`), row-major.
    pub from_plant: Mat<f64>,
}

impl DiscreteModel {
    /// Discretises `design.lqr_sys` (ZOH) at `ts_s` for `plant`.
    pub fn new(design: &LqrDesign, plant: &Plant, ts_s: f64) -> Result<Self> {
        let sys = &design.lqr_sys;
        let cmd = command_inputs(sys);
        if cmd.len() != plant.n_commands() {
            return Err(Error::Dimension(format!(
                "MPC design model has {} commands, the plant {}",
                cmd.len(),
                plant.n_commands()
            )));
        }
        let mut road_cols = Vec::new();
        let mut road = Vec::new();
        for (i, name) in sys.input_names.iter().enumerate() {
            let (rest, is_rate) = match name.strip_prefix("road_rate_") {
                Some(r) => (r, true),
                None => match name.strip_prefix("road_") {
                    Some(r) => (r, false),
                    None => continue,
                },
            };
            let corner = CORNERS.iter().position(|c| *c == rest).ok_or_else(|| Error::UnknownName {
                what: "design model road input".into(),
                name: name.clone(),
                expected: "road_fl, road_fr, road_rl, road_rr (and road_rate_*)".into(),
            })?;
            road_cols.push(i);
            road.push(RoadInput { corner, is_rate });
        }
        let d = c2d(sys, ts_s)?;
        let (n, m, nw) = (sys.nx(), cmd.len(), road_cols.len());
        let bu = Mat::from_fn(n, m, |i, j| d.b[(i, cmd[j])]);
        let bw = Mat::from_fn(n, nw, |i, j| d.b[(i, road_cols[j])]);
        let w = &design.weights;
        let sol = dare(d.a.as_ref(), bu.as_ref(), w.q.as_ref(), w.r.as_ref(), Some(w.n.as_ref()))
            .map_err(|e| Error::NoSolution(format!("MPC terminal cost (DARE at {ts_s} s) failed: {e}")))?;
        let xs = steady_state_map(&d.a, &bw, &road);
        let travel: Vec<usize> =
            (0..sys.ny()).filter(|&o| sys.output_names[o].starts_with("susp_defl_")).collect();
        let cs = Mat::from_fn(travel.len(), n, |i, j| sys.c[(travel[i], j)]);
        let dsu = Mat::from_fn(travel.len(), m, |i, j| sys.d[(travel[i], cmd[j])]);
        let dsw = Mat::from_fn(travel.len(), nw, |i, j| sys.d[(travel[i], road_cols[j])]);
        let from_plant = plant_to_design(design, plant)?;
        Ok(Self {
            n,
            m,
            nw,
            ad: d.a,
            bu,
            bw,
            road,
            q: w.q.clone(),
            r: w.r.clone(),
            n_cross: w.n.clone(),
            x_term: sol.x,
            k: sol.k,
            xs,
            cs,
            dsu,
            dsw,
            from_plant,
        })
    }

    /// Number of travel-constrained outputs.
    pub fn n_travel(&self) -> usize {
        self.cs.nrows()
    }
}

/// `(I - Ad)^-1 Bw` on the height columns (zero on rates); zero when
/// `I - Ad` is singular (a model with free integrators).
fn steady_state_map(ad: &Mat<f64>, bw: &Mat<f64>, road: &[RoadInput]) -> Mat<f64> {
    let n = ad.nrows();
    let i_ad = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } - ad[(i, j)]);
    let rhs = Mat::from_fn(n, road.len(), |i, j| if road[j].is_rate { 0.0 } else { bw[(i, j)] });
    let xs = i_ad.partial_piv_lu().solve(&rhs);
    let res = &i_ad * &xs - &rhs;
    let ok = xs.norm_l2().is_finite() && res.norm_l2() <= 1e-8 * (1.0 + rhs.norm_l2());
    if ok {
        xs
    } else {
        Mat::zeros(n, road.len())
    }
}

/// The map from plant states to the design states: selection by name, then
/// the reduction's `T_left` when the design model is reduced.
fn plant_to_design(design: &LqrDesign, plant: &Plant) -> Result<Mat<f64>> {
    let names = &design.design_sys.state_names;
    let mut sel = Mat::zeros(names.len(), plant.sys.nx());
    for (i, s) in names.iter().enumerate() {
        sel[(i, plant.sys.state_index(s)?)] = 1.0;
    }
    let t = match &design.reduction {
        Some(red) => &red.t_left * &sel,
        None => sel,
    };
    Ok(t)
}
