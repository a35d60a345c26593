//! Actuator dynamics as an augmentation of any mechanical model.
//!
//! Each corner's actuator is a small linear system from the command `cmd`
//! and the suspension deflection rate `v` to the force `F`:
//!
//! ```text
//! x_a' = A_a x_a + B_cmd cmd + B_v v,    F = C_a x_a + D_cmd cmd
//! ```
//!
//! Feeding `F` into the mechanical model's `force_*` inputs and `v` from its
//! `susp_vel_*` outputs gives the augmented model
//!
//! ```text
//! A' = [[A, B_f C_a], [B_v C_v, A_a]],   B' = [[B_f D_cmd, B_r], [B_cmd, 0]]
//! C' = [C, D_f C_a],                     D' = [D_f D_cmd, D_r]
//! ```
//!
//! so every named output of the mechanical model (accelerations,
//! `actuator_force_*` ...) stays correct. States are appended after the
//! mechanical ones: `actuator_force_*` (first order) or `valve_*` then
//! `actuator_force_*` (electro-hydraulic).

use super::kind::Layout;
use crate::error::Result;
use crate::lti::StateSpace;
use crate::params::Actuator;
use faer::Mat;

/// One corner's actuator: `(A_a, B_cmd, B_v, C_a, D_cmd, state name prefixes)`
/// (also the actuator of the nonlinear plant, `super::nonlinear`).
pub(super) struct CornerActuator {
    pub a: Mat<f64>,
    pub b_cmd: Vec<f64>,
    pub b_v: Vec<f64>,
    pub c: Vec<f64>,
    pub d_cmd: f64,
    pub states: Vec<&'static str>,
}

pub(super) fn corner_actuator(act: &Actuator) -> CornerActuator {
    match act {
        Actuator::Ideal => CornerActuator {
            a: Mat::zeros(0, 0),
            b_cmd: vec![],
            b_v: vec![],
            c: vec![],
            d_cmd: 1.0,
            states: vec![],
        },
        Actuator::FirstOrder { bandwidth_hz } => {
            let w = 2.0 * std::f64::consts::PI * bandwidth_hz;
            CornerActuator {
                a: faer::mat![[-w]],
                b_cmd: vec![w],
                b_v: vec![0.0],
                c: vec![1.0],
                d_cmd: 0.0,
                states: vec!["actuator_force"],
            }
        }
        Actuator::ElectroHydraulic(p) => {
            let tau = p.valve_time_constant_s;
            // Leakage across the piston and through the bypass (see ElectroHydraulicParams).
            let beta = p.total_leakage_per_s();
            CornerActuator {
                // states [valve (force-equivalent spool), force]
                a: faer::mat![[-1.0 / tau, 0.0], [beta, -beta]],
                b_cmd: vec![1.0 / tau, 0.0],
                b_v: vec![0.0, -p.hydraulic_stiffness_n_per_m()],
                c: vec![0.0, 1.0],
                d_cmd: 0.0,
                states: vec!["valve", "actuator_force"],
            }
        }
    }
}

/// Appends `actuator` dynamics to the mechanical model `mech` of `layout`.
/// With [`Actuator::Ideal`] the model is returned unchanged (inputs `force_*`).
pub fn with_actuator(mech: &StateSpace, layout: &Layout, actuator: &Actuator) -> Result<StateSpace> {
    if let Actuator::Ideal = actuator {
        return Ok(mech.clone());
    }
    let ca = corner_actuator(actuator);
    let nc = layout.corners.len();
    let ns = ca.states.len();
    let na = nc * ns;
    let nx = mech.nx();
    let nu = mech.nu();
    let ny = mech.ny();
    // Actuator state index of (state kind k, corner c): grouped by kind.
    let idx = |k: usize, c: usize| k * nc + c;
    let vel_rows: Vec<usize> = layout
        .corners
        .iter()
        .map(|c| mech.output_index(&format!("susp_vel_{}", c.name)))
        .collect::<Result<_>>()?;

    // Block-diagonal actuator matrices over corners.
    let a_a = Mat::from_fn(na, na, |i, j| {
        let (ki, ci, kj, cj) = (i / nc, i % nc, j / nc, j % nc);
        if ci == cj { ca.a[(ki, kj)] } else { 0.0 }
    });
    // F_c = sum_k c[k] x_a[idx(k, c)] + d_cmd cmd_c
    let c_a = Mat::from_fn(nc, na, |c, j| if j % nc == c { ca.c[j / nc] } else { 0.0 });
    // v_c = C_v x: the susp_vel rows of C.
    let c_v = Mat::from_fn(nc, nx, |c, j| mech.c[(vel_rows[c], j)]);
    let b_f = mech.b.subcols(0, nc);
    let d_f = mech.d.subcols(0, nc);
    let b_f_ca = b_f * &c_a;
    let d_f_ca = d_f * &c_a;
    let bv_cv = Mat::from_fn(na, nx, |i, j| ca.b_v[i / nc] * c_v[(i % nc, j)]);

    let a = Mat::from_fn(nx + na, nx + na, |i, j| match (i < nx, j < nx) {
        (true, true) => mech.a[(i, j)],
        (true, false) => b_f_ca[(i, j - nx)],
        (false, true) => bv_cv[(i - nx, j)],
        (false, false) => a_a[(i - nx, j - nx)],
    });
    let b = Mat::from_fn(nx + na, nu, |i, j| {
        if i < nx {
            if j < nc { ca.d_cmd * b_f[(i, j)] } else { mech.b[(i, j)] }
        } else {
            let (k, c) = ((i - nx) / nc, (i - nx) % nc);
            if j == c { ca.b_cmd[k] } else { 0.0 }
        }
    });
    let c = Mat::from_fn(ny, nx + na, |i, j| if j < nx { mech.c[(i, j)] } else { d_f_ca[(i, j - nx)] });
    let d = Mat::from_fn(ny, nu, |i, j| if j < nc { ca.d_cmd * d_f[(i, j)] } else { mech.d[(i, j)] });

    let mut state_names = mech.state_names.clone();
    for k in 0..ns {
        for corner in &layout.corners {
            debug_assert_eq!(state_names.len(), nx + idx(k, state_names.len() - nx - k * nc));
            state_names.push(format!("{}_{}", ca.states[k], corner.name));
        }
    }
    let mut input_names = mech.input_names.clone();
    for (i, corner) in layout.corners.iter().enumerate() {
        input_names[i] = format!("cmd_{}", corner.name);
    }
    StateSpace::with_names(a, b, c, d, state_names, input_names, mech.output_names.clone())
}
