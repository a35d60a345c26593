//! The fixed-step simulation loop.

use super::colmajor::{outputs_from_series, ColMajor};
use super::limits::ActuatorLimits;
use super::plant::Plant;
use super::result::SimResult;
use super::rk4::rk4_largest_stable_dt;
use super::settings::{Integrator, SimSettings};
use crate::control::Controller;
use crate::error::{Error, Result};
use crate::lti::{c2d, StateSpace};
use crate::road::Road;

/// Road heights and rates under the four wheels `[fl, fr, rl, rr]`.
pub trait RoadSource {
    /// Heights (m) and rates (m/s) at `t_s`. Must not allocate.
    fn sample(&self, t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]);
}

/// A flat road (everything zero), for free responses.
#[derive(Debug, Clone, Copy, Default)]
pub struct FlatRoad;

impl RoadSource for FlatRoad {
    fn sample(&self, _t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]) {
        heights.fill(0.0);
        rates.fill(0.0);
    }
}

impl RoadSource for Road {
    fn sample(&self, t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]) {
        self.heights_and_rates(t_s, heights, rates);
    }
}

enum Stepper {
    Zoh { ad: ColMajor, bd: ColMajor },
    Rk4 { a: ColMajor, b: ColMajor },
}


/// Simulates `plant` under `controller` over `road` from `x0` (zero if `None`).
///
/// Before an RK4 run the step is checked against the closed loop's
/// eigenvalues (the controller's linear closed loop if it has one, else the
/// plant's); an unstable step is refused with the largest stable `dt_s`.
/// A state that becomes non-finite stops the run with the time and the
/// state's name.
pub fn simulate(
    plant: &Plant,
    controller: &mut dyn Controller,
    road: &dyn RoadSource,
    limits: &ActuatorLimits,
    settings: &SimSettings,
    x0: Option<&[f64]>,
) -> Result<SimResult> {
    settings.validate()?;
    limits.validate()?;
    let sys = &plant.sys;
    let (nx, nu_all, ny, nc) = (sys.nx(), sys.nu(), sys.ny(), plant.n_commands());
    let dt = settings.dt_s;
    let steps = settings.steps();
    let stepper = match settings.integrator {
        Integrator::Zoh => {
            let d = c2d(sys, dt)?;
            Stepper::Zoh { ad: ColMajor::from_faer(d.a.as_ref()), bd: ColMajor::from_faer(d.b.as_ref()) }
        }
        Integrator::Rk4 => {
            check_rk4_step(plant, controller, dt)?;
            Stepper::Rk4 { a: ColMajor::from_faer(sys.a.as_ref()), b: ColMajor::from_faer(sys.b.as_ref()) }
        }
    };
    let (c, d) = (ColMajor::from_faer(sys.c.as_ref()), ColMajor::from_faer(sys.d.as_ref()));
    let reads_outputs = controller.reads_outputs();

    let mut x = match x0 {
        Some(v) if v.len() != nx => {
            return Err(Error::Dimension(format!("initial state has {} entries, the plant {nx} states", v.len())))
        }
        Some(v) => v.to_vec(),
        None => vec![0.0; nx],
    };
    let mut u = vec![0.0; nc];
    let mut u_prev = vec![0.0; nc];
    let mut w_all = vec![0.0; nu_all];
    let mut y = vec![0.0; ny];
    let (mut h, mut r) = ([0.0; 4], [0.0; 4]);
    let mut k1 = vec![0.0; nx];
    let mut k2 = vec![0.0; nx];
    let mut k3 = vec![0.0; nx];
    let mut k4 = vec![0.0; nx];
    let mut xt = vec![0.0; nx];

    let n = steps + 1;
    let mut time_s = Vec::with_capacity(n);
    // (`vec![Vec::with_capacity(n); k]` would clone without the capacity.)
    let series = |k: usize| -> Vec<Vec<f64>> { (0..k).map(|_| Vec::with_capacity(n)).collect() };
    // States and inputs are logged; the outputs are formed from them after
    // the loop (a blocked product instead of a matrix-vector per step).
    let mut x_log = series(nx);
    let mut w_log = series(nu_all);
    let mut outputs = series(ny);
    let mut commands: Vec<Vec<f64>> = (0..nc).map(|_| Vec::with_capacity(n)).collect();
    let mut road_log: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut clipped = 0;
    controller.reset();

    for k in 0..n {
        let t = k as f64 * dt;
        road.sample(t, &mut h, &mut r);
        if reads_outputs {
            // Sensors read with the previous command still acting.
            plant.assemble_input(&u_prev, &h, &r, &mut w_all);
            c.mul_to(&x, &mut y);
            d.mul_add(&w_all, &mut y);
        }
        controller.update(t, &x, &y, &mut u);
        clipped += limits.apply(&mut u, &u_prev, dt);
        controller.applied(&u);
        // Outputs at t with the new command applied: logged as x and w.
        plant.assemble_input(&u, &h, &r, &mut w_all);
        time_s.push(t);
        for (series, v) in x_log.iter_mut().zip(&x) {
            series.push(*v);
        }
        for (series, v) in w_log.iter_mut().zip(&w_all) {
            series.push(*v);
        }
        for (series, v) in commands.iter_mut().zip(&u) {
            series.push(*v);
        }
        for (series, v) in road_log.iter_mut().zip(&h) {
            series.push(*v);
        }
        if k == steps {
            break;
        }
        match &stepper {
            Stepper::Zoh { ad, bd } => {
                road.sample(t + 0.5 * dt, &mut h, &mut r);
                plant.assemble_input(&u, &h, &r, &mut w_all);
                ad.mul_to(&x, &mut xt);
                bd.mul_add(&w_all, &mut xt);
                x.copy_from_slice(&xt);
            }
            Stepper::Rk4 { a, b } => {
                // k1 at t (inputs already assembled with h, r at t)
                a.mul_to(&x, &mut k1);
                b.mul_add(&w_all, &mut k1);
                road.sample(t + 0.5 * dt, &mut h, &mut r);
                plant.assemble_input(&u, &h, &r, &mut w_all);
                for i in 0..nx {
                    xt[i] = x[i] + 0.5 * dt * k1[i];
                }
                a.mul_to(&xt, &mut k2);
                b.mul_add(&w_all, &mut k2);
                for i in 0..nx {
                    xt[i] = x[i] + 0.5 * dt * k2[i];
                }
                a.mul_to(&xt, &mut k3);
                b.mul_add(&w_all, &mut k3);
                road.sample(t + dt, &mut h, &mut r);
                plant.assemble_input(&u, &h, &r, &mut w_all);
                for i in 0..nx {
                    xt[i] = x[i] + dt * k3[i];
                }
                a.mul_to(&xt, &mut k4);
                b.mul_add(&w_all, &mut k4);
                for i in 0..nx {
                    x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
        }
        u_prev.copy_from_slice(&u);
        if !x.iter().all(|v| v.is_finite()) {
            let i = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Err(Error::Numerical(format!(
                "simulation diverged at t = {:.4} s: state {} = {}",
                t + dt,
                sys.state_names[i],
                x[i]
            )));
        }
    }
    outputs_from_series(&c, &d, &x_log, &w_log, &mut outputs);
    Ok(SimResult {
        dt_s: dt,
        time_s,
        output_names: sys.output_names.clone(),
        outputs,
        command_names: plant.command_names(),
        commands,
        road: road_log,
        clipped_commands: clipped,
    })
}

fn check_rk4_step(plant: &Plant, controller: &dyn Controller, dt: f64) -> Result<()> {
    let a = controller.closed_loop_a(plant).unwrap_or_else(|| plant.sys.a.clone());
    let probe = StateSpace::new(a, faer::Mat::zeros(plant.sys.nx(), 0), faer::Mat::zeros(0, plant.sys.nx()), faer::Mat::zeros(0, 0))?;
    let eig = probe.poles()?;
    if let Some(max_dt) = rk4_largest_stable_dt(&eig) {
        if dt > max_dt {
            let fastest = eig.iter().max_by(|a, b| a.norm().total_cmp(&b.norm())).copied().unwrap_or_default();
            return Err(Error::invalid(
                "sim.dt_s",
                format!(
                    "is an unstable RK4 step for this closed loop (fastest eigenvalue {:.1}{:+.1}i); the largest stable dt_s is {:.3e}",
                    fastest.re, fastest.im, max_dt
                ),
                dt,
            ));
        }
    }
    Ok(())
}
