//! The named outputs of the mechanical model, each a row of `C` and `D`.
//!
//! | name | meaning | unit |
//! |---|---|---|
//! | `heave`, `pitch`, `roll` | body DOFs (those the model has) | m, rad |
//! | `heave_rate`, `pitch_rate`, `roll_rate` | their rates | m/s, rad/s |
//! | `heave_accel`, `pitch_accel`, `roll_accel` | their accelerations (feed-through from forces) | m/s^2, rad/s^2 |
//! | `body_z_*`, `body_vel_*`, `body_accel_*` | body point above each corner | m, m/s, m/s^2 |
//! | `wheel_z_*`, `wheel_vel_*` | wheel height and velocity | m, m/s |
//! | `susp_defl_*`, `susp_vel_*` | suspension deflection (body minus wheel) and its rate | m, m/s |
//! | `tyre_defl_*` | tyre deflection (wheel minus road) | m |
//! | `tyre_force_*` | dynamic tyre load, `k_t (r - z_w) + c_t (r' - z_w')`, positive = more load | N |
//! | `actuator_force_*` | actuator force, positive pushing the body up | N |

use super::kind::Layout;
use super::mechanical::MechanicalMatrices;
use faer::{Mat, MatRef};

/// One output: coefficients on positions `q`, velocities `q'`,
/// accelerations `q''` and directly on the inputs.
struct Row {
    name: String,
    pos: Vec<f64>,
    vel: Vec<f64>,
    acc: Vec<f64>,
    input: Vec<f64>,
}

impl Row {
    fn new(name: String, nq: usize, nu: usize) -> Self {
        Self { name, pos: vec![0.0; nq], vel: vec![0.0; nq], acc: vec![0.0; nq], input: vec![0.0; nu] }
    }
}

/// `C`, `D` and names of every mechanical output, given the model's `A`, `B`
/// (accelerations are the lower block rows of `A` and `B`).
pub(super) fn mechanical_outputs(
    layout: &Layout,
    mm: &MechanicalMatrices,
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
) -> (Mat<f64>, Mat<f64>, Vec<String>) {
    let nq = mm.nq();
    let nb = layout.body.len();
    let nc = layout.corners.len();
    let nu = b.ncols();
    let mut rows = Vec::new();
    let unit = |k: usize| (0..nq).map(|i| if i == k { 1.0 } else { 0.0 }).collect::<Vec<_>>();
    for (k, (dof, _)) in layout.body.iter().enumerate() {
        let mut r = Row::new(dof.name().to_string(), nq, nu);
        r.pos = unit(k);
        rows.push(r);
    }
    for (k, (dof, _)) in layout.body.iter().enumerate() {
        let mut r = Row::new(format!("{}_rate", dof.name()), nq, nu);
        r.vel = unit(k);
        rows.push(r);
    }
    for (k, (dof, _)) in layout.body.iter().enumerate() {
        let mut r = Row::new(format!("{}_accel", dof.name()), nq, nu);
        r.acc = unit(k);
        rows.push(r);
    }
    let body_point: Vec<Vec<f64>> =
        (0..nc).map(|c| (0..nq).map(|j| if j < nb { mm.s[(c, j)] } else { 0.0 }).collect()).collect();
    let wheel: Vec<Vec<f64>> = (0..nc).map(|c| unit(nb + c)).collect();
    let defl: Vec<Vec<f64>> = (0..nc).map(|c| (0..nq).map(|j| mm.s[(c, j)]).collect()).collect();
    let per_corner = |prefix: &str, c: usize| format!("{prefix}_{}", layout.corners[c].name);
    let road_col = |c: usize| nc + c;
    let rate_col = |c: usize| if nu > 2 * nc { Some(2 * nc + c) } else { None };
    for c in 0..nc {
        let mut r = Row::new(per_corner("body_z", c), nq, nu);
        r.pos = body_point[c].clone();
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("body_vel", c), nq, nu);
        r.vel = body_point[c].clone();
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("body_accel", c), nq, nu);
        r.acc = body_point[c].clone();
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("wheel_z", c), nq, nu);
        r.pos = wheel[c].clone();
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("wheel_vel", c), nq, nu);
        r.vel = wheel[c].clone();
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("susp_defl", c), nq, nu);
        r.pos = defl[c].clone();
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("susp_vel", c), nq, nu);
        r.vel = defl[c].clone();
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("tyre_defl", c), nq, nu);
        r.pos = wheel[c].clone();
        r.input[road_col(c)] = -1.0;
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("tyre_force", c), nq, nu);
        r.pos = wheel[c].iter().map(|w| -mm.kt[c] * w).collect();
        r.vel = wheel[c].iter().map(|w| -mm.ct[c] * w).collect();
        r.input[road_col(c)] = mm.kt[c];
        if let Some(rc) = rate_col(c) {
            r.input[rc] = mm.ct[c];
        }
        rows.push(r);
    }
    for c in 0..nc {
        let mut r = Row::new(per_corner("actuator_force", c), nq, nu);
        r.input[c] = 1.0;
        rows.push(r);
    }

    let nx = 2 * nq;
    let ny = rows.len();
    // y = pos q + vel q' + acc (A_lower x + B_lower u) + input u
    let c = Mat::from_fn(ny, nx, |i, j| {
        let r = &rows[i];
        let direct = if j < nq { r.pos[j] } else { r.vel[j - nq] };
        direct + (0..nq).map(|k| r.acc[k] * a[(nq + k, j)]).sum::<f64>()
    });
    let d = Mat::from_fn(ny, nu, |i, j| {
        let r = &rows[i];
        r.input[j] + (0..nq).map(|k| r.acc[k] * b[(nq + k, j)]).sum::<f64>()
    });
    (c, d, rows.into_iter().map(|r| r.name).collect())
}
