//! Criterion benchmark of one MPC control step (horizon 20, 4 force inputs,
//! full design model, ideal actuator, 1 kHz) on the states the MPC meets on
//! the `double-bump-up` scenario, and the solve-time distribution (mean,
//! p50, p99, from the MPC's own statistics) over one replay of that run.
//! `cargo bench --bench mpc`; speed claims are ratios measured in one run.

use criterion::{criterion_group, criterion_main, Criterion};
use fullcar::control::{design_lqr, Controller, LqrSpec, Mpc, MpcOptions};
use fullcar::model::build_model;
use fullcar::scenario::Scenario;
use fullcar::sim::{simulate, Plant};
use std::hint::black_box;

/// Records what a controller is given at every step, then delegates.
struct Recorder<'a> {
    inner: &'a mut Mpc,
    samples: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

impl Controller for Recorder<'_> {
    fn name(&self) -> &str {
        "recorder"
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.samples.clear();
    }
    fn update(&mut self, t_s: f64, x: &[f64], y: &[f64], u: &mut [f64]) {
        self.samples.push((t_s, x.to_vec(), y.to_vec()));
        self.inner.update(t_s, x, y, u);
    }
}

fn benches(c: &mut Criterion) {
    let s = Scenario::load("double-bump-up").expect("scenario");
    let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).expect("model")).expect("plant");
    let design = design_lqr(&s.vehicle, s.kind, &s.actuator, &LqrSpec::default()).expect("design");
    // One solve per simulation step (Ts = dt), so that every step is a solve.
    let opts = MpcOptions { horizon: 20, sample_time_s: Some(s.sim.dt_s), ..Default::default() };
    let new_mpc = || Mpc::new("mpc", &plant, &design, &opts, s.vehicle.rattle_space_m, s.sim.dt_s, Some(&s.road)).expect("mpc");
    // The states of one closed-loop run (its 6000 solves are the replay).
    let mut mpc = new_mpc();
    let mut rec = Recorder { inner: &mut mpc, samples: Vec::new() };
    simulate(&plant, &mut rec, &s.road, &s.limits, &s.sim, None).expect("simulate");
    let samples = rec.samples;
    let st = mpc.stats();
    let ms = |v: Option<f64>| v.map_or(f64::NAN, |t| 1e3 * t);
    println!(
        "MPC horizon 20, 4 inputs, full model, double-bump-up ({} solves, {} fallbacks, {:.1} iterations/solve): \
         solve time mean {:.3} ms, p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        st.solves(),
        st.fallbacks(),
        st.iterations as f64 / st.solves().max(1) as f64,
        ms(st.mean_s()),
        ms(st.percentile_s(50.0)),
        ms(st.percentile_s(99.0)),
        ms(st.percentile_s(100.0)),
    );
    let mut mpc = new_mpc();
    let mut u = vec![0.0; plant.n_commands()];
    let mut i = 0;
    c.bench_function("mpc step, horizon 20, 4 inputs (double-bump-up states)", |b| {
        b.iter(|| {
            if i == samples.len() {
                i = 0;
                mpc.reset();
            }
            let (t, x, y) = &samples[i];
            mpc.update(*t, black_box(x), black_box(y), &mut u);
            i += 1;
            black_box(&u);
        })
    });
}

criterion_group! {
    name = mpc;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(mpc);
