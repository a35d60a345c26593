//! Criterion benchmarks of the core paths: model assembly, CARE on the full
//! car (n = 14) and with the electro-hydraulic actuator (n = 22), balanced
//! truncation 14 -> 10, c2d, and a whole 10 s scenario at 1 kHz.
//! `cargo bench --bench core`; speed claims are ratios measured in one run.

use criterion::{criterion_group, criterion_main, Criterion};
use fullcar::control::{design_lqr, ControllerSpec, LqrSpec};
use fullcar::lti::{balred, c2d, care, BalredMethod, ReductionOrder};
use fullcar::model::{build_model, ModelKind};
use fullcar::params::{Actuator, VehicleParams};
use fullcar::scenario::{run_scenario, Scenario};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let v = VehicleParams::thesis();
    c.bench_function("build_model full ideal", |b| b.iter(|| build_model(black_box(&v), ModelKind::Full, &Actuator::Ideal)));
    for (name, act) in [("care n=14", Actuator::Ideal), ("care n=22 (EH)", Actuator::ElectroHydraulic(Default::default()))] {
        let d = design_lqr(&v, ModelKind::Full, &act, &LqrSpec::default()).expect("design");
        let cmd = fullcar::control::command_inputs(&d.lqr_sys);
        let bm = fullcar::faer::Mat::from_fn(d.lqr_sys.nx(), cmd.len(), |i, j| d.lqr_sys.b[(i, cmd[j])]);
        let w = d.weights.clone();
        let a = d.lqr_sys.a.clone();
        c.bench_function(name, |b| b.iter(|| care(a.as_ref(), bm.as_ref(), w.q.as_ref(), w.r.as_ref(), Some(w.n.as_ref()))));
    }
    let sys = build_model(&v, ModelKind::Full, &Actuator::Ideal).expect("model").select_outputs(&["heave", "pitch", "roll"]).expect("outputs");
    c.bench_function("balred 14 -> 10", |b| b.iter(|| balred(black_box(&sys), ReductionOrder::Order(10), BalredMethod::Truncate)));
    c.bench_function("c2d n=14 dt=1ms", |b| b.iter(|| c2d(black_box(&sys), 1e-3)));
    let mut s = Scenario::load("single-bump-up").expect("scenario");
    s.sim.duration_s = 10.0;
    for kind in ["passive", "lqr", "lqg"] {
        let spec = ControllerSpec::of_kind(kind);
        c.bench_function(&format!("scenario 10 s at 1 kHz, {kind}"), |b| b.iter(|| run_scenario(black_box(&s), Some(&spec))));
    }
}

criterion_group! {
    name = core;
    config = Criterion::default().sample_size(10);
    targets = benches
}
criterion_main!(core);
