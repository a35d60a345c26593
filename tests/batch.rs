//! `run_batch` (shared designs, runs one by one in parallel) gives the
//! results of `run_scenario` on each scenario.

use fullcar::control::ControllerSpec;
use fullcar::scenario::{run_batch, run_scenario, Scenario};

fn runs() -> Vec<Scenario> {
    let mut out = Vec::new();
    for (i, (mass_kg, kind)) in
        [(1000.0, "passive"), (1000.0, "lqr"), (1200.0, "lqr"), (1100.0, "passive"), (1100.0, "lqr"), (900.0, "lqr")].iter().enumerate()
    {
        let mut s = Scenario::load(if i % 2 == 0 { "single-bump-up" } else { "double-bump-up" }).unwrap();
        s.sim.duration_s = 2.0;
        s.vehicle.sprung_mass_kg = *mass_kg;
        s.controller = ControllerSpec::of_kind(kind);
        out.push(s);
    }
    out
}

/// Largest difference over `1e-12 peak + 1e-13`: below 1 means equal up to
/// rounding, also for signals that are zero up to rounding (roll on a
/// symmetric road, ~1e-15).
fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / (1e-12 * peak + 1e-13)
}

#[test]
fn batched_runs_equal_one_by_one_runs() {
    let runs = runs();
    let batch = run_batch(&runs);
    assert_eq!(batch.len(), runs.len());
    for (i, (s, b)) in runs.iter().zip(&batch).enumerate() {
        let one = run_scenario(s, None).unwrap();
        let b = b.as_ref().unwrap();
        assert_eq!(b.controller, one.controller);
        assert_eq!(b.result.output_names, one.result.output_names);
        for (name, (x, y)) in one.result.output_names.iter().zip(b.result.outputs.iter().zip(&one.result.outputs)) {
            let d = max_rel_diff(x, y);
            assert!(d < 1.0, "run {i} output {name}: difference {d:e} x (1e-12 peak + 1e-13)");
        }
        for (x, y) in b.result.commands.iter().zip(&one.result.commands) {
            assert!(max_rel_diff(x, y) < 1.0);
        }
        assert_eq!(b.result.road, one.result.road);
        for (output, metrics) in &one.summary.metrics {
            // Timing metrics of a signal that is zero up to rounding (roll on
            // a symmetric road) are noise; skip those outputs.
            if metrics.get("peak_abs").is_some_and(|p| *p < 1e-9) {
                continue;
            }
            for (metric, v) in metrics {
                let w = b.summary.get(output, metric).unwrap();
                assert!((w - v).abs() <= 1e-9 * v.abs() + 1e-12, "run {i} {output}.{metric}: {w} vs {v}");
            }
        }
    }
}

#[test]
fn a_diverging_or_failing_run_fails_alone() {
    let mut runs = runs();
    runs[1].sim.integrator = fullcar::sim::Integrator::Rk4; // a static gain stepped by RK4
    runs[2].vehicle.sprung_mass_kg = -5.0; // invalid: its design fails
    let batch = run_batch(&runs);
    assert!(batch[2].is_err(), "the invalid vehicle must fail");
    assert!(batch[1].is_ok() && batch[0].is_ok() && batch[3].is_ok());
    let one = run_scenario(&runs[1], None).unwrap();
    assert_eq!(batch[1].as_ref().unwrap().summary, one.summary);
}

#[test]
fn laws_without_a_static_gain_run_as_run_scenario_in_a_batch() {
    let mut runs = Vec::new();
    // The last spec cannot be built (an unknown kind can no longer be held by a spec).
    let bad_pid: ControllerSpec = toml::from_str("kind = \"pid\"\nkp = -1.0").unwrap();
    for spec in [ControllerSpec::of_kind("lqg"), ControllerSpec::of_kind("skyhook"), ControllerSpec::of_kind("lqr"), bad_pid] {
        let mut s = Scenario::load("double-bump-up").unwrap();
        s.sim.duration_s = 1.5;
        s.controller = spec;
        runs.push(s);
    }
    let batch = run_batch(&runs);
    for (s, b) in runs.iter().zip(&batch) {
        match (run_scenario(s, None), b) {
            (Ok(one), Ok(b)) => {
                assert_eq!(b.controller, one.controller);
                assert_eq!(b.result.outputs, one.result.outputs, "{}", one.controller);
                assert_eq!(b.summary, one.summary, "{}", one.controller);
            }
            (Err(e1), Err(e2)) => assert_eq!(e1.to_string(), e2.to_string()),
            (one, b) => panic!("run_scenario {:?} vs run_batch {:?}", one.map(|o| o.controller), b.as_ref().map(|o| &o.controller)),
        }
    }
    assert!(batch[3].as_ref().unwrap_err().to_string().contains("controller.kp must be >= 0, got -1"));
}

/// `Series::Drop` gives every run's summary, bit for bit, with an empty
/// result, for static-gain runs after runs of every kind (a longer one,
/// one through `run_scenario` (LQG), a failed one) whose memory they
/// reuse; a failing run still fails alone.
#[test]
fn dropping_the_series_keeps_every_summary() {
    use fullcar::scenario::{run_batch_with, Series};
    let mut runs = runs();
    runs[3].controller = ControllerSpec::of_kind("lqg");
    runs[4].sim.duration_s = 0.5;
    runs[5].sim.outputs = Some(vec!["heave_accel".into(), "susp_defl_*".into()]);
    let mut bad = runs[0].clone();
    bad.vehicle.sprung_mass_kg = -5.0;
    runs.insert(1, bad);
    let kept = run_batch(&runs);
    // One thread (rayon still splits the batch into a few jobs): a run
    // reuses the memory of the run before it in its job.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let dropped = pool.install(|| run_batch_with(&runs, Series::Drop));
    assert_eq!(dropped.len(), runs.len());
    for (i, (k, d)) in kept.iter().zip(&dropped).enumerate() {
        match (k, d) {
            (Ok(k), Ok(d)) => {
                assert_eq!(d.summary, k.summary, "run {i}");
                assert_eq!((d.controller.as_str(), d.design.is_some()), (k.controller.as_str(), k.design.is_some()), "run {i}");
                assert_eq!(d.result, fullcar::sim::SimResult::default(), "run {i}");
                assert!(!k.result.time_s.is_empty());
            }
            (Err(k), Err(d)) => assert_eq!(k.to_string(), d.to_string(), "run {i}"),
            _ => panic!("run {i}: kept {:?}, dropped {:?}", k.is_ok(), d.is_ok()),
        }
    }
    assert!(dropped[1].is_err());
}
