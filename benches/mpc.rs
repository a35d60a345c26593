//! Criterion benchmark of one MPC control step (horizon 20, 4 force inputs,
//! full design model, ideal actuator, 1 kHz) on the states the MPC meets on
//! the `double-bump-up` scenario, with clarabel on every step and with the
//! unconstrained shortcut (clarabel only when a bound is active), and the
//! solve-time distribution (mean, p50, p99, from the MPC's own statistics)
//! of one closed-loop run of each, with its heave Wk RMS, at the default
//! force bound and at a tight 1000 N one.
//! `cargo bench --bench mpc`; speed claims are ratios measured in one run.

use criterion::{criterion_group, criterion_main, Criterion};
use fullcar::control::mpc::DEFAULT_MPC_FORCE_LIMIT_N;
use fullcar::control::{design_lqr, Controller, LqrSpec, Mpc, MpcOptions};
use fullcar::metrics::{weighted_rms, Weighting};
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
    let new_mpc = |shortcut: bool, force_limit_n: f64| {
        // One solve per simulation step (Ts = dt), so that every step is a solve.
        let opts = MpcOptions {
            horizon: 20,
            sample_time_s: Some(s.sim.dt_s),
            unconstrained_shortcut: shortcut,
            force_limit_n,
            ..Default::default()
        };
        Mpc::new("mpc", &plant, &design, &opts, s.vehicle.rattle_space_m, s.sim.dt_s, Some(&s.road)).expect("mpc")
    };
    // One closed-loop run each, with the default force bound and with a
    // tight one (1000 N: bounds active on many more steps); the default
    // clarabel-only run's states (6001 solves) are the replay.
    let mut replay = Vec::new();
    let runs = [
        ("clarabel every step", false, DEFAULT_MPC_FORCE_LIMIT_N),
        ("unconstrained shortcut", true, DEFAULT_MPC_FORCE_LIMIT_N),
        ("clarabel every step, 1000 N bound", false, 1000.0),
        ("unconstrained shortcut, 1000 N bound", true, 1000.0),
    ];
    for (i, (label, shortcut, limit)) in runs.into_iter().enumerate() {
        let mut mpc = new_mpc(shortcut, limit);
        let mut rec = Recorder { inner: &mut mpc, samples: Vec::new() };
        let run = simulate(&plant, &mut rec, &s.road, &s.limits, &s.sim, None).expect("simulate");
        if i == 0 {
            replay = rec.samples;
        }
        let heave_wk = weighted_rms(run.output("heave_accel").expect("heave_accel"), run.fs_hz(), Weighting::Wk).expect("Wk");
        let st = mpc.stats();
        let ms = |v: Option<f64>| v.map_or(f64::NAN, |t| 1e3 * t);
        println!(
            "MPC horizon 20, 4 inputs, full model, double-bump-up, {label}: {} solves ({} on the shortcut, {:.1} %), \
             {} fallbacks, {:.1} iterations per clarabel solve; solve time mean {:.3} ms, p50 {:.3} ms, p99 {:.3} ms, \
             max {:.3} ms; heave Wk RMS {:.9} m/s^2",
            st.solves(),
            st.unconstrained,
            100.0 * st.unconstrained as f64 / st.solves().max(1) as f64,
            st.fallbacks(),
            st.iterations as f64 / st.clarabel_solves().max(1) as f64,
            ms(st.mean_s()),
            ms(st.percentile_s(50.0)),
            ms(st.percentile_s(99.0)),
            ms(st.percentile_s(100.0)),
            heave_wk,
        );
    }
    for (label, shortcut) in [("clarabel every step", false), ("unconstrained shortcut", true)] {
        let mut mpc = new_mpc(shortcut, DEFAULT_MPC_FORCE_LIMIT_N);
        let mut u = vec![0.0; plant.n_commands()];
        let mut i = 0;
        c.bench_function(&format!("mpc step, horizon 20, 4 inputs (double-bump-up states), {label}"), |b| {
            b.iter(|| {
                if i == replay.len() {
                    i = 0;
                    mpc.reset();
                }
                let (t, x, y) = &replay[i];
                mpc.update(*t, black_box(x), black_box(y), &mut u);
                i += 1;
                black_box(&u);
            })
        });
    }
}

criterion_group! {
    name = mpc;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(mpc);
