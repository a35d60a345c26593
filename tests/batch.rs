//! `run_batch` and the structure-of-arrays engine `simulate_batch` give the
//! one-by-one results.

use fullcar::control::ControllerSpec;
use fullcar::model::build_model;
use fullcar::scenario::{run_batch, run_scenario, Scenario};
use fullcar::sim::batch::{simulate_batch, BatchRun};
use fullcar::sim::{simulate, Plant};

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

/// Runs 4 and 5 have no limits (their divergent gains must reach the state).
/// Runs 0..4 with an active force limit (so that the batch takes the
/// general lanes: limits on a lane), the others without.
fn limits_of(i: usize, s: &Scenario) -> fullcar::sim::ActuatorLimits {
    if i >= 4 { fullcar::sim::ActuatorLimits::default() } else { fullcar::sim::ActuatorLimits { force_limit_n: Some(1500.0), ..s.limits } }
}

#[test]
fn soa_lanes_equal_one_by_one_simulations() {
    // Six runs: one full batch of four lanes and a partial one (padding
    // lanes); run 4 is given a NaN gain so that it diverges alone, run 5 a
    // finite positive heave feedback (it passes the divergence limit while
    // every state is still finite). Runs 0..4 are force-limited (the LQR
    // runs clip on the bumps), which keeps the batch on the general lanes.
    let runs = runs();
    let built: Vec<(Plant, fullcar::faer::Mat<f64>)> = runs
        .iter()
        .map(|s| {
            let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
            let law = s.controller.build(&plant, &s.vehicle, s.kind, &s.actuator, s.sim.dt_s).unwrap();
            let k = law.controller.static_gain(&plant).unwrap();
            (plant, k)
        })
        .collect();
    let nan_gain = fullcar::faer::Mat::from_fn(4, 14, |_, j| if j == 0 { f64::NAN } else { 0.0 });
    let unstable_gain = fullcar::faer::Mat::from_fn(4, 14, |_, j| if j == 0 { -1e6 } else { 0.0 });
    let gain_of = |i: usize, k: &fullcar::faer::Mat<f64>| match i {
        4 => nan_gain.clone(),
        5 => unstable_gain.clone(),
        _ => k.clone(),
    };
    let batch: Vec<BatchRun<'_>> = built
        .iter()
        .zip(&runs)
        .enumerate()
        .map(|(i, ((plant, k), s))| BatchRun {
            plant,
            gain: match i {
                4 => &nan_gain,
                5 => &unstable_gain,
                _ => k,
            },
            road: &s.road,
            limits: limits_of(i, s),
        })
        .collect();
    // One duration and step for all (a batch shares its settings).
    let settings = runs[0].sim.clone();
    let results = simulate_batch(&batch, &settings).unwrap();
    assert_eq!(results.len(), runs.len());
    for (i, (r, ((plant, k), s))) in results.iter().zip(built.iter().zip(&runs)).enumerate() {
        let mut law = fullcar::control::StateFeedback::new("k", gain_of(i, k));
        let one = simulate(plant, &mut law, &s.road, &limits_of(i, s), &settings, None);
        if i >= 4 {
            let e1 = r.as_ref().err().map(|e| e.to_string()).unwrap_or_default();
            let e2 = one.err().map(|e| e.to_string()).unwrap_or_default();
            assert!(e1.contains("diverged") && e2.contains("diverged"), "{e1} / {e2}");
            // the finite blow-up is named as such, at the same step by both engines
            let unstable = |e: &str| e.contains("the closed loop is unstable");
            assert_eq!((unstable(&e1), unstable(&e2)), (i == 5, i == 5), "{e1} / {e2}");
            let at = |e: &str| e.split(" s:").next().unwrap_or_default().to_string();
            assert_eq!(at(&e1), at(&e2), "{e1} / {e2}");
            continue;
        }
        let (r, one) = (r.as_ref().unwrap(), one.unwrap());
        assert_eq!(r.time_s, one.time_s);
        assert_eq!(r.road, one.road);
        for (name, (x, y)) in one.output_names.iter().zip(r.outputs.iter().zip(&one.outputs)) {
            let d = max_rel_diff(x, y);
            assert!(d < 1.0, "run {i} output {name}: difference {d:e} x (1e-12 peak + 1e-13)");
        }
        for (x, y) in r.commands.iter().zip(&one.commands) {
            assert!(max_rel_diff(x, y) < 1.0, "run {i} commands");
        }
    }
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

/// Without limits every run of a batch takes the lean lanes (eight runs
/// stepped as vectors, each lane logged as the one-by-one lean loop logs):
/// eleven runs (a full batch of eight and a partial one of three) of
/// passive and LQR laws over masses and two roads, run 4 with a NaN gain
/// (it diverges alone at once) and run 9 with a finite unstable feedback;
/// on the ideal car, with tyre damping (road-rate inputs) and with two
/// outputs recorded. Each equals its one-by-one `simulate` up to rounding
/// (the lanes fuse their multiply-adds), a failure fails alone with the
/// same message up to the state's value.
#[test]
fn lean_lanes_equal_one_by_one_simulations() {
    use fullcar::sim::SimSettings;
    let mut scen: Vec<Scenario> = runs().into_iter().chain(runs()).take(11).collect();
    for (i, s) in scen.iter_mut().enumerate() {
        s.vehicle.sprung_mass_kg += 13.0 * i as f64;
    }
    let two = Some(vec!["heave_accel".to_string(), "susp_defl_*".to_string()]);
    for (damped, outputs) in [(false, None), (true, None), (false, two)] {
        let built: Vec<(Plant, fullcar::faer::Mat<f64>)> = scen
            .iter()
            .map(|s| {
                let mut v = s.vehicle.clone();
                if damped {
                    v.tyre_damping_front_ns_per_m = 300.0;
                    v.tyre_damping_rear_ns_per_m = 250.0;
                }
                let plant = Plant::new(build_model(&v, s.kind, &s.actuator).unwrap()).unwrap();
                let law = s.controller.build(&plant, &v, s.kind, &s.actuator, s.sim.dt_s).unwrap();
                let k = law.controller.static_gain(&plant).unwrap();
                (plant, k)
            })
            .collect();
        assert_eq!(built[0].0.road_rate_inputs.len(), if damped { 4 } else { 0 });
        let nx = built[0].0.sys.nx();
        let nan_gain = fullcar::faer::Mat::from_fn(4, nx, |_, j| if j == 0 { f64::NAN } else { 0.0 });
        let unstable_gain = fullcar::faer::Mat::from_fn(4, nx, |_, j| if j == 0 { -1e6 } else { 0.0 });
        let gain = |i: usize| match i {
            4 => &nan_gain,
            9 => &unstable_gain,
            _ => &built[i].1,
        };
        let batch: Vec<BatchRun<'_>> = (0..scen.len())
            .map(|i| BatchRun { plant: &built[i].0, gain: gain(i), road: &scen[i].road, limits: Default::default() })
            .collect();
        // Over the bumps (from 4 s): 74 whole blocks of 64 samples and a
        // partial one.
        let settings = SimSettings { duration_s: 4.75, outputs: outputs.clone(), ..scen[0].sim.clone() };
        let results = simulate_batch(&batch, &settings).unwrap();
        assert_eq!(results.len(), scen.len());
        let mut differs = false;
        for (i, r) in results.iter().enumerate() {
            let mut law = fullcar::control::StateFeedback::new("k", gain(i).clone());
            let one = simulate(&built[i].0, &mut law, &scen[i].road, &Default::default(), &settings, None);
            if i == 4 || i == 9 {
                let e1 = r.as_ref().err().map(|e| e.to_string()).unwrap_or_default();
                let e2 = one.err().map(|e| e.to_string()).unwrap_or_default();
                assert!(e1.contains("diverged") && e2.contains("diverged"), "{e1} / {e2}");
                let unstable = |e: &str| e.contains("the closed loop is unstable");
                assert_eq!((unstable(&e1), unstable(&e2)), (i == 9, i == 9), "{e1} / {e2}");
                // The same time and state (the value may differ in its last digits).
                let at = |e: &str| e.split(" = ").take(2).collect::<Vec<_>>().join(" = ");
                assert_eq!(at(&e1), at(&e2), "{e1} / {e2}");
                continue;
            }
            let (r, one) = (r.as_ref().unwrap(), one.unwrap());
            assert_eq!((r.time_s.len(), r.outputs.len()), (4751, if outputs.is_some() { 5 } else { one.outputs.len() }));
            assert_eq!(r.time_s, one.time_s);
            assert_eq!(r.road, one.road);
            assert_eq!((&r.output_names, &r.command_names, r.clipped_commands), (&one.output_names, &one.command_names, 0));
            for (name, (x, y)) in one.output_names.iter().zip(r.outputs.iter().zip(&one.outputs)) {
                let d = max_rel_diff(x, y);
                assert!(d < 1.0, "damped {damped} run {i} output {name}: difference {d:e} x (1e-12 peak + 1e-13)");
            }
            for (x, y) in r.commands.iter().zip(&one.commands) {
                assert!(max_rel_diff(x, y) < 1.0, "damped {damped} run {i} commands");
            }
            differs |= r.outputs != one.outputs;
        }
        // The lanes are not the one-by-one loop: their products round
        // differently (so the comparison is between two computations).
        assert!(differs, "damped {damped}: every lane gave the one-by-one bits");
    }
}

/// A road that turns NaN at 0.5 s (a broken measured profile).
struct BreaksAtHalf;

impl fullcar::sim::RoadSource for BreaksAtHalf {
    fn sample(&self, t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]) {
        let v = if t_s >= 0.5 { f64::NAN } else { 0.01 * t_s };
        *heights = [v; 4];
        *rates = [0.0; 4];
    }
}

/// A lean lane whose road turns NaN fails alone, once, with the
/// one-by-one error (time and state); its neighbours are unaffected and
/// equal their one-by-one runs.
#[test]
fn a_lean_lane_whose_road_breaks_fails_alone_with_the_one_by_one_error() {
    let s = &runs()[1];
    let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let law = s.controller.build(&plant, &s.vehicle, s.kind, &s.actuator, s.sim.dt_s).unwrap();
    let k = law.controller.static_gain(&plant).unwrap();
    let broken = BreaksAtHalf;
    let roads: [&(dyn fullcar::sim::RoadSource + Sync); 3] = [&s.road, &broken, &s.road];
    let batch: Vec<BatchRun<'_>> = roads.iter().map(|&road| BatchRun { plant: &plant, gain: &k, road, limits: Default::default() }).collect();
    let settings = fullcar::sim::SimSettings { duration_s: 1.0, ..s.sim.clone() };
    let results = simulate_batch(&batch, &settings).unwrap();
    for (i, (r, &road)) in results.iter().zip(&roads).enumerate() {
        let mut law = fullcar::control::StateFeedback::new("k", k.clone());
        let one = simulate(&plant, &mut law, road, &Default::default(), &settings, None);
        match (r, one) {
            (Err(e1), Err(e2)) => {
                assert_eq!(i, 1);
                assert_eq!(e1.to_string(), e2.to_string());
                assert!(e1.to_string().contains("diverged at t = 0.5010 s"), "{e1}");
            }
            (Ok(r), Ok(one)) => {
                assert_ne!(i, 1);
                for (x, y) in r.outputs.iter().zip(&one.outputs) {
                    assert!(max_rel_diff(x, y) < 1.0, "run {i}");
                }
            }
            (r, one) => panic!("run {i}: batch ok {}, one by one ok {}", r.is_ok(), one.is_ok()),
        }
    }
}
