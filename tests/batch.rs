//! The batched engine gives the one-by-one results.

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
    runs[1].sim.integrator = fullcar::sim::Integrator::Rk4; // not batchable: runs one by one
    runs[2].vehicle.sprung_mass_kg = -5.0; // invalid: its design fails
    let batch = run_batch(&runs);
    assert!(batch[2].is_err(), "the invalid vehicle must fail");
    assert!(batch[1].is_ok() && batch[0].is_ok() && batch[3].is_ok());
    let one = run_scenario(&runs[1], None).unwrap();
    assert_eq!(batch[1].as_ref().unwrap().summary, one.summary);
}
