//! The simulation engine: ZOH vs RK4 vs an independent reference, step checks,
//! divergence detection.

use faer::Mat;
use fullcar::control::{Law, Passive, StateFeedback};
use fullcar::model::{build_model, ModelKind};
use fullcar::params::{Actuator, VehicleParams};
use fullcar::sim::{simulate, ActuatorLimits, FlatRoad, Integrator, Plant, RoadSource, SimSettings};

/// A 5 cm cosine bump under both front wheels at 0.5 s, rear 0.3 s later,
/// written out here independently of the library's road module.
struct TestBump;

fn bump(t: f64) -> (f64, f64) {
    let (h, t0, w) = (0.05, 0.5, 0.25);
    if (t0..=t0 + w).contains(&t) {
        let p = 2.0 * std::f64::consts::PI * (t - t0) / w;
        (h / 2.0 * (1.0 - p.cos()), h / 2.0 * p.sin() * 2.0 * std::f64::consts::PI / w)
    } else {
        (0.0, 0.0)
    }
}

impl RoadSource for TestBump {
    fn sample(&self, t: f64, h: &mut [f64; 4], r: &mut [f64; 4]) {
        let (f, rr) = (bump(t), bump(t - 0.3));
        *h = [f.0, f.0, rr.0, rr.0];
        *r = [f.1, f.1, rr.1, rr.1];
    }
}

fn plant(act: Actuator) -> Plant {
    Plant::new(build_model(&VehicleParams::thesis(), ModelKind::Full, &act).unwrap()).unwrap()
}

fn settings(integrator: Integrator, dt: f64) -> SimSettings {
    SimSettings { duration_s: 3.0, dt_s: dt, integrator, log_rate_hz: 100.0, outputs: None, initial_state: Vec::new() }
}

/// Very fine classic RK4 of x' = A x + B w(t) (no control), written here.
fn reference_heave(p: &Plant, t_end: f64, dt: f64) -> Vec<(f64, f64)> {
    let sys = &p.sys;
    let n = sys.nx();
    let road = TestBump;
    let f = |t: f64, x: &[f64]| -> Vec<f64> {
        let (mut h, mut r) = ([0.0; 4], [0.0; 4]);
        road.sample(t, &mut h, &mut r);
        let mut w = vec![0.0; sys.nu()];
        for (i, name) in sys.input_names.iter().enumerate() {
            for (c, cn) in ["fl", "fr", "rl", "rr"].iter().enumerate() {
                if name == &format!("road_{cn}") {
                    w[i] = h[c];
                }
            }
        }
        (0..n)
            .map(|i| (0..n).map(|j| sys.a[(i, j)] * x[j]).sum::<f64>() + (0..sys.nu()).map(|j| sys.b[(i, j)] * w[j]).sum::<f64>())
            .collect()
    };
    let mut x = vec![0.0; n];
    let mut out = vec![(0.0, 0.0)];
    let steps = (t_end / dt).round() as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        let k1 = f(t, &x);
        let x2: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * dt * k1[i]).collect();
        let k2 = f(t + 0.5 * dt, &x2);
        let x3: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * dt * k2[i]).collect();
        let k3 = f(t + 0.5 * dt, &x3);
        let x4: Vec<f64> = (0..n).map(|i| x[i] + dt * k3[i]).collect();
        let k4 = f(t + dt, &x4);
        for i in 0..n {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out.push(((k + 1) as f64 * dt, x[0]));
    }
    out
}

#[test]
fn zoh_and_rk4_agree_with_a_fine_reference_on_a_passive_bump() {
    let p = plant(Actuator::Ideal);
    let limits = ActuatorLimits::default();
    let zoh = simulate(&p, &mut Passive, &TestBump, &limits, &settings(Integrator::Zoh, 1e-3), None).unwrap();
    let rk4 = simulate(&p, &mut Passive, &TestBump, &limits, &settings(Integrator::Rk4, 1e-3), None).unwrap();
    let reference = reference_heave(&p, 3.0, 2e-5);
    let hz = zoh.output("heave").unwrap();
    let hr = rk4.output("heave").unwrap();
    let peak = hz.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 0.01, "the bump must lift the car, peak {peak}");
    let mut worst_zoh = 0.0f64;
    let mut worst_rk4 = 0.0f64;
    for (k, &t) in zoh.time_s.iter().enumerate() {
        let r = reference[(t / 2e-5).round() as usize].1;
        worst_zoh = worst_zoh.max((hz[k] - r).abs());
        worst_rk4 = worst_rk4.max((hr[k] - r).abs());
    }
    assert!(worst_zoh < 1e-4 * peak, "ZOH error {worst_zoh:e} vs peak {peak}");
    assert!(worst_rk4 < 1e-4 * peak, "RK4 error {worst_rk4:e} vs peak {peak}");
}

#[test]
fn unstable_rk4_step_is_refused_with_the_largest_stable_step() {
    let p = plant(Actuator::ElectroHydraulic(Default::default()));
    let s = SimSettings { duration_s: 1.0, dt_s: 0.02, integrator: Integrator::Rk4, log_rate_hz: 10.0, outputs: None, initial_state: Vec::new() };
    let err = simulate(&p, &mut Passive, &FlatRoad, &ActuatorLimits::default(), &s, None).unwrap_err().to_string();
    assert!(err.starts_with("sim.dt_s is an unstable RK4 step"), "{err}");
    assert!(err.contains("the largest stable dt_s is"), "{err}");
    // The step it names must work.
    let num: f64 = err.split("the largest stable dt_s is ").nth(1).unwrap().split(',').next().unwrap().trim().parse().unwrap();
    let ok = SimSettings { dt_s: num * 0.999, ..s };
    simulate(&p, &mut Passive, &FlatRoad, &ActuatorLimits::default(), &ok, None).unwrap();
}

/// The error of a ZOH run from 1 cm of heave under the heave feedback
/// `u_i = -gain z` at every corner (positive feedback for a negative gain).
fn heave_feedback_run(gain: f64, duration_s: f64) -> String {
    let p = plant(Actuator::Ideal);
    let mut k = Mat::zeros(4, 14);
    for i in 0..4 {
        k[(i, 0)] = gain;
    }
    let mut c = StateFeedback::new("unstable", k);
    let x0: Vec<f64> = (0..14).map(|i| if i == 0 { 0.01 } else { 0.0 }).collect();
    let s = SimSettings { duration_s, dt_s: 1e-3, integrator: Integrator::Zoh, log_rate_hz: 10.0, outputs: None, initial_state: Vec::new() };
    simulate(&p, &mut c, &FlatRoad, &ActuatorLimits::default(), &s, Some(&x0)).unwrap_err().to_string()
}

#[test]
fn divergence_is_reported_with_time_and_state() {
    // Positive feedback on heave: an unstable closed loop.
    let err = heave_feedback_run(-5e7, 20.0);
    assert!(err.contains("simulation diverged at t = "), "{err}");
    assert!(err.contains("state "), "{err}");
    // a gain this large overflows within a step or two of passing the limit
    // or lands on a finite value: either way the message names the state
}

/// An unstable loop that stays finite for the whole run (a pole near
/// +15 rad/s: e^146 after 10 s) fails as diverged once a state passes
/// `DIVERGENCE_LIMIT`, instead of returning huge numbers as results.
#[test]
fn finite_blow_up_is_reported_as_divergence() {
    // positive heave feedback, 4 x 1e5 N/m against the springs
    let err = heave_feedback_run(-1e5, 10.0);
    assert!(err.contains("simulation diverged at t = "), "{err}");
    assert!(err.contains("(|x| > 1e9: the closed loop is unstable)"), "{err}");
    let t: f64 = err.split("at t = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    // 0.01 m growing at ~14-15 rad/s passes 1e9 after about 1.7 s
    assert!(t > 0.5 && t < 4.0, "{err}");
    let value: f64 = err.split(" = ").nth(2).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(value.is_finite() && value.abs() > fullcar::sim::DIVERGENCE_LIMIT, "{err}");
}

#[test]
fn saturation_limits_every_command() {
    let p = plant(Actuator::Ideal);
    let mut k = Mat::zeros(4, 14);
    for i in 0..4 {
        k[(i, 7)] = 1e5; // strong heave-rate damping: large forces on the bump
    }
    let mut c = StateFeedback::new("sky", k);
    let limits = ActuatorLimits { force_limit_n: Some(300.0), rate_limit_n_per_s: Some(1e5) };
    let r = simulate(&p, &mut c, &TestBump, &limits, &settings(Integrator::Rk4, 1e-3), None).unwrap();
    assert!(r.clipped_commands > 0);
    for series in &r.commands {
        for w in series.windows(2) {
            assert!(w[1].abs() <= 300.0 + 1e-9);
            assert!((w[1] - w[0]).abs() <= 1e5 * 1e-3 + 1e-9);
        }
    }
    let f = r.output("actuator_force_fl").unwrap();
    assert!(f.iter().any(|v| (v.abs() - 300.0).abs() < 1e-9), "the limit should be reached");
}

#[test]
fn bad_settings_are_rejected() {
    let p = plant(Actuator::Ideal);
    let bad = SimSettings { duration_s: -1.0, ..settings(Integrator::Zoh, 1e-3) };
    let e = simulate(&p, &mut Passive, &FlatRoad, &ActuatorLimits::default(), &bad, None).unwrap_err();
    assert_eq!(e.to_string(), "sim.duration_s must be > 0, got -1");
    let bad = SimSettings { log_rate_hz: 5000.0, ..settings(Integrator::Zoh, 1e-3) };
    let e = simulate(&p, &mut Passive, &FlatRoad, &ActuatorLimits::default(), &bad, None).unwrap_err();
    assert!(e.to_string().starts_with("sim.log_rate_hz must be <= 1 / sim.dt_s"), "{e}");
    let e = simulate(&p, &mut Passive, &FlatRoad, &ActuatorLimits { force_limit_n: Some(-3.0), rate_limit_n_per_s: None }, &settings(Integrator::Zoh, 1e-3), None).unwrap_err();
    assert_eq!(e.to_string(), "actuator.force_limit_n must be > 0, got -3");
}

#[test]
fn a_static_gain_of_the_wrong_shape_is_an_error_not_a_panic() {
    let s = fullcar::scenario::Scenario::load("single-bump-up").unwrap();
    let plant = fullcar::sim::Plant::new(fullcar::model::build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let settings = fullcar::sim::SimSettings { duration_s: 0.1, ..Default::default() };
    for (rows, cols) in [(5, 14), (4, 15), (4, 13), (3, 14)] {
        let mut law = fullcar::control::StateFeedback::new("k", fullcar::faer::Mat::zeros(rows, cols));
        let e = fullcar::sim::simulate(&plant, &mut law, &s.road, &s.limits, &settings, None).unwrap_err();
        assert!(e.to_string().contains(&format!("{rows}x{cols}")), "{e}");
    }
}

/// State feedback hidden behind the plain `Controller` interface (no static
/// gain declared), so the loop takes the unfolded ZOH step.
struct Opaque(StateFeedback);

impl fullcar::control::Controller for Opaque {
    fn name(&self) -> &str {
        "opaque"
    }
    fn reset(&mut self) {}
    fn update(&mut self, _t_s: f64, x: &[f64], _y: &[f64], u: &mut [f64]) {
        self.0.command(x, u);
    }
    fn reads_outputs(&self) -> bool {
        false
    }
}

fn max_rel_diff(a: &fullcar::sim::SimResult, b: &fullcar::sim::SimResult) -> f64 {
    let mut worst = 0.0f64;
    for (sa, sb) in a.outputs.iter().chain(&a.commands).zip(b.outputs.iter().chain(&b.commands)) {
        let peak = sb.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if peak > 1e-9 {
            worst = sa.iter().zip(sb).fold(worst, |m, (x, y)| m.max((x - y).abs() / peak));
        }
    }
    worst
}

#[test]
fn folded_static_gain_step_matches_the_unfolded_step_with_and_without_limits() {
    use fullcar::control::LawMut;
    let p = plant(Actuator::Ideal);
    let mut k = Mat::zeros(4, 14);
    for i in 0..4 {
        k[(i, 7)] = 3e4; // heave-rate damping
        k[(i, 0)] = 2e4;
    }
    let cases = [
        ActuatorLimits::default(),
        ActuatorLimits { force_limit_n: Some(300.0), rate_limit_n_per_s: Some(1e5) },
    ];
    for limits in cases {
        let mut folded = StateFeedback::new("k", k.clone());
        assert!(matches!(LawMut::from(&mut folded), LawMut::StaticGain(_)));
        let mut plain = Opaque(StateFeedback::new("k", k.clone()));
        let s = settings(Integrator::Zoh, 1e-3);
        let a = simulate(&p, &mut folded, &TestBump, &limits, &s, None).unwrap();
        let b = simulate(&p, &mut plain, &TestBump, &limits, &s, None).unwrap();
        assert_eq!(a.clipped_commands, b.clipped_commands, "{limits:?}");
        if limits.force_limit_n.is_some() {
            assert!(a.clipped_commands > 100, "the limits must act on this bump: {}", a.clipped_commands);
        }
        let d = max_rel_diff(&a, &b);
        assert!(d < 1e-11, "{limits:?}: folded vs unfolded differ by {d:e} of the peak");
    }
}

#[test]
fn selected_outputs_are_the_full_runs_series_and_unknown_ones_are_named() {
    let p = plant(Actuator::Ideal);
    let limits = ActuatorLimits::default();
    let full = simulate(&p, &mut Passive, &TestBump, &limits, &settings(Integrator::Zoh, 1e-3), None).unwrap();
    let pick = SimSettings { outputs: Some(vec!["susp_defl_*".into(), "heave_accel".into()]), ..settings(Integrator::Zoh, 1e-3) };
    let some = simulate(&p, &mut Passive, &TestBump, &limits, &pick, None).unwrap();
    // Model order, each once, nothing else.
    let want: Vec<&String> = full.output_names.iter().filter(|n| n.starts_with("susp_defl_") || *n == "heave_accel").collect();
    assert_eq!(want.len(), 5);
    assert_eq!(some.output_names.iter().collect::<Vec<_>>(), want);
    for n in &some.output_names {
        assert_eq!(some.output(n).unwrap(), full.output(n).unwrap(), "{n}");
    }
    assert_eq!(some.commands, full.commands);
    assert_eq!(some.road, full.road);
    assert_eq!(some.time_s, full.time_s);
    let e = some.output("heave").unwrap_err().to_string();
    assert!(e.contains("heave"), "{e}");

    let bad = SimSettings { outputs: Some(vec!["heave_accel".into(), "heave_acc".into()]), ..settings(Integrator::Zoh, 1e-3) };
    let e = simulate(&p, &mut Passive, &TestBump, &limits, &bad, None).unwrap_err().to_string();
    assert!(e.starts_with("unknown sim.outputs entry (an output name or a prefix ending in *) 'heave_acc'"), "{e}");
    assert!(e.contains("susp_defl_fl"), "the error lists the outputs: {e}");
    let empty = SimSettings { outputs: Some(vec![]), ..settings(Integrator::Zoh, 1e-3) };
    let e = simulate(&p, &mut Passive, &TestBump, &limits, &empty, None).unwrap_err().to_string();
    assert!(e.starts_with("sim.outputs must name at least one output"), "{e}");
}

#[test]
fn a_summary_of_selected_outputs_leaves_out_what_was_not_recorded() {
    let v = VehicleParams::thesis();
    let p = plant(Actuator::Ideal);
    let limits = ActuatorLimits::default();
    let full = simulate(&p, &mut Passive, &TestBump, &limits, &settings(Integrator::Zoh, 1e-3), None).unwrap();
    let pick = SimSettings { outputs: Some(vec!["heave_accel".into()]), ..settings(Integrator::Zoh, 1e-3) };
    let some = simulate(&p, &mut Passive, &TestBump, &limits, &pick, None).unwrap();
    let (sf, ss) = (fullcar::metrics::summarize(&full, &v).unwrap(), fullcar::metrics::summarize(&some, &v).unwrap());
    assert_eq!(ss.metrics["heave_accel"], sf.metrics["heave_accel"]);
    assert_eq!(ss.get("overall", "comfort_wk_rms"), sf.get("overall", "comfort_wk_rms"));
    assert_eq!(ss.get("overall", "rattle_space_m"), Some(v.rattle_space_m));
    // No travel, tyre or actuator output recorded: no such figure (not 0).
    for key in ["susp_travel_peak", "tyre_load_ratio_peak", "actuator_force_peak", "actuator_power_mean_abs_w"] {
        assert!(sf.get("overall", key).is_some(), "{key} in the full summary");
        assert_eq!(ss.get("overall", key), None, "{key}");
    }
    assert_eq!(ss.metrics.len(), 2, "heave_accel and overall: {:?}", ss.metrics.keys().collect::<Vec<_>>());
}

/// A law behind the plain `Controller` interface that reads every output
/// (no `measured_outputs`), so the loop forms all of `y`.
struct ReadsAll(Box<dyn fullcar::control::Controller>);

impl fullcar::control::Controller for ReadsAll {
    fn name(&self) -> &str {
        "reads-all"
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn update(&mut self, t_s: f64, x: &[f64], y: &[f64], u: &mut [f64]) {
        self.0.update(t_s, x, y, u);
    }
    fn applied(&mut self, u: &[f64]) {
        self.0.applied(u);
    }
}

#[test]
fn laws_that_read_some_outputs_run_as_if_every_output_were_formed() {
    use fullcar::control::ControllerSpec;
    let s = fullcar::scenario::Scenario::load("double-bump-up").unwrap();
    let p = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let sim = SimSettings { duration_s: 3.0, ..Default::default() };
    for kind in ["lqg", "skyhook", "pid", "fuzzy"] {
        let Law::Dynamic(mut some) = ControllerSpec::of_kind(kind).build(&p, &s.vehicle, s.kind, &s.actuator, 1e-3).unwrap().controller else { panic!("{kind} is a dynamic law") };
        let rows = some.measured_outputs().map(<[usize]>::to_vec).unwrap_or_default();
        assert!(!rows.is_empty() && rows.len() < p.sys.ny(), "{kind} reads {} of {} outputs", rows.len(), p.sys.ny());
        let Law::Dynamic(all) = ControllerSpec::of_kind(kind).build(&p, &s.vehicle, s.kind, &s.actuator, 1e-3).unwrap().controller else { panic!("{kind} is a dynamic law") };
        let mut all = ReadsAll(all);
        let a = simulate(&p, some.as_mut(), &s.road, &s.limits, &sim, None).unwrap();
        let b = simulate(&p, &mut all, &s.road, &s.limits, &sim, None).unwrap();
        let d = max_rel_diff(&a, &b);
        assert!(d < 1e-10, "{kind}: selected vs all outputs formed differ by {d:e} of the peak");
        let peak = a.commands[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak > 1.0, "{kind} must act on the bumps (peak force {peak} N)");
    }
}

#[test]
fn a_command_held_over_several_steps_is_held_by_the_folded_step_too() {
    // Control at 100 Hz on a 1 kHz plant (the caller owns the loop), and an
    // `advance` before the first `control`: the folded static-gain step
    // must hold the command like the plain ZOH step does.
    use fullcar::sim::ClosedLoop;
    let p = plant(Actuator::Ideal);
    let mut k = Mat::zeros(4, 14);
    for i in 0..4 {
        k[(i, 7)] = 3e4;
        k[(i, 0)] = 2e4;
    }
    let limits = ActuatorLimits { force_limit_n: Some(500.0), rate_limit_n_per_s: None };
    let mut folded = StateFeedback::new("k", k.clone());
    let mut plain = Opaque(StateFeedback::new("k", k.clone()));
    let mut a = ClosedLoop::new(&p, &mut folded, limits, Integrator::Zoh, 1e-3, None).unwrap();
    let mut b = ClosedLoop::new(&p, &mut plain, limits, Integrator::Zoh, 1e-3, None).unwrap();
    let (mut h, mut r) = ([0.0; 4], [0.0; 4]);
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    for step in 0..2000 {
        let t = step as f64 * 1e-3;
        if step % 10 == 5 {
            TestBump.sample(t, &mut h, &mut r);
            a.control(t, &h, &r);
            b.control(t, &h, &r);
        }
        a.advance(t, &TestBump).unwrap();
        b.advance(t, &TestBump).unwrap();
        for (x, y) in a.state().iter().zip(b.state()) {
            worst = worst.max((x - y).abs());
            peak = peak.max(y.abs());
        }
    }
    assert!(a.clipped_commands() > 0, "the limit must act");
    assert!(peak > 1e-3, "the bump must move the car: {peak}");
    assert!(worst < 1e-11 * peak, "held commands: folded vs plain differ by {worst:e} (peak {peak:e})");
}

/// `simulate` samples the road a block of steps at a time; a loop over
/// `ClosedLoop` sampling step by step (what `simulate` documents) must give
/// the same bits, for the library's road (its own block evaluation) and for
/// a source with only `sample` (the default block sampling), under ZOH and
/// RK4, over a length that is not a whole number of blocks.
#[test]
fn block_sampled_road_gives_the_step_by_step_loops_bits() {
    use fullcar::sim::ClosedLoop;
    let s = fullcar::scenario::Scenario::load("single-bump-up").unwrap();
    let p = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let k = Mat::from_fn(4, 14, |i, j| if j == 7 || j == 0 { 2e4 + 1e3 * i as f64 } else { 0.0 });
    let roads: [&dyn RoadSource; 2] = [&s.road, &TestBump];
    for (which, road, integrator) in [(0, roads[0], Integrator::Zoh), (1, roads[1], Integrator::Zoh), (0, roads[0], Integrator::Rk4)] {
        let settings = SimSettings { duration_s: 4.6543, dt_s: 1e-3, integrator, log_rate_hz: 100.0, outputs: None, initial_state: Vec::new() };
        let mut law = StateFeedback::new("k", k.clone());
        let got = simulate(&p, &mut law, road, &s.limits, &settings, None).unwrap();
        let mut law = StateFeedback::new("k", k.clone());
        let mut cl = ClosedLoop::new(&p, &mut law, s.limits, integrator, 1e-3, None).unwrap();
        let steps = settings.steps();
        assert_eq!(got.time_s.len(), steps + 1);
        assert!(steps % 64 != 63, "the run must end inside a block");
        let (mut h, mut r) = ([0.0; 4], [0.0; 4]);
        let mut nonzero = 0;
        for step in 0..=steps {
            let t = step as f64 * 1e-3;
            road.sample(t, &mut h, &mut r);
            let u = cl.control(t, &h, &r).to_vec();
            assert_eq!(got.time_s[step], t);
            for c in 0..4 {
                assert_eq!(got.road[c][step], h[c], "road {which}, corner {c}, step {step}");
                assert_eq!(got.commands[c][step], u[c], "road {which}, command {c}, step {step}");
            }
            nonzero += usize::from(u.iter().any(|v| *v != 0.0));
            // Every output, summed as the log sums it (ascending, states
            // first, zero coefficients skipped): the states agree too.
            let (x, w) = (cl.state(), cl.inputs());
            for (i, series) in got.outputs.iter().enumerate() {
                let mut y = 0.0;
                for (j, xj) in x.iter().enumerate() {
                    if p.sys.c[(i, j)] != 0.0 {
                        y += p.sys.c[(i, j)] * xj;
                    }
                }
                for (j, wj) in w.iter().enumerate() {
                    if p.sys.d[(i, j)] != 0.0 {
                        y += p.sys.d[(i, j)] * wj;
                    }
                }
                assert_eq!(series[step], y, "road {which}, output {i}, step {step}");
            }
            if step < steps {
                cl.advance(t, road).unwrap();
            }
        }
        assert!(nonzero > 500, "the bump must excite the law: {nonzero} steps");
    }
}

/// Under ZOH without limits a static-gain law runs lean (`simulate` steps
/// the states alone and forms the commands, inputs and outputs a block at a
/// time): every series must be the bits of stepping `ClosedLoop` with the
/// law itself, for every actuator model (14, 18 and 22 states), the passive
/// law and state feedback, from an initial state, with all outputs and
/// with a selection; and an unstable loop must fail at the same step with
/// the same message.
#[test]
fn lean_runs_give_the_stepped_loops_bits_and_errors() {
    use fullcar::sim::ClosedLoop;
    let actuators = [Actuator::Ideal, Actuator::FirstOrder { bandwidth_hz: 10.0 }, Actuator::ElectroHydraulic(Default::default())];
    // With tyre damping the plant has road-rate inputs (8 road values).
    let mut damped = VehicleParams::thesis();
    damped.tyre_damping_front_ns_per_m = 300.0;
    damped.tyre_damping_rear_ns_per_m = 250.0;
    let plants = actuators
        .iter()
        .map(|act| (format!("{act:?}"), plant(act.clone())))
        .chain(std::iter::once(("damped tyres".to_string(), Plant::new(build_model(&damped, ModelKind::Full, &Actuator::Ideal).unwrap()).unwrap())));
    for (act, p) in plants {
        let nx = p.sys.nx();
        if act == "damped tyres" {
            let rate_cols: Vec<usize> = (0..p.sys.nu()).filter(|&j| p.sys.input_names[j].starts_with("road_rate_")).collect();
            assert_eq!(rate_cols.len(), 4);
            assert!((0..p.sys.ny()).any(|i| rate_cols.iter().any(|&j| p.sys.d[(i, j)] != 0.0)), "some output must read a road rate");
        }
        let k = Mat::from_fn(4, nx, |i, j| match j {
            0 => 2e4 + 1e3 * i as f64,
            7 => 3e4,
            _ => 0.0,
        });
        let x0: Vec<f64> = (0..nx).map(|j| if j < 2 { 0.01 } else { 0.0 }).collect();
        let laws: [(&str, Box<dyn Fn() -> Law>); 2] =
            [("passive", Box::new(|| Law::passive(&p))), ("k", Box::new(|| Law::StaticGain(StateFeedback::new("k", k.clone()))))];
        for (name, law) in &laws {
            // A run ending inside a block, runs shorter than a block, and runs
            // whose sample count or step count is a whole number of blocks.
            let runs = [(1.2345, None), (0.010, None), (0.063, None), (0.064, None), (0.127, None), (0.128, None), (1.2345, Some(vec!["heave_accel".to_string(), "susp_defl_*".to_string()]))];
            for (duration_s, outputs) in runs {
                let s = SimSettings { duration_s, dt_s: 1e-3, integrator: Integrator::Zoh, log_rate_hz: 100.0, outputs: outputs.clone(), initial_state: Vec::new() };
                let rows = s.output_rows(&p.sys.output_names).unwrap();
                let mut a = law();
                let got = simulate(&p, a.as_mut(), &TestBump, &ActuatorLimits::default(), &s, Some(&x0)).unwrap();
                let mut b = law();
                let mut cl = ClosedLoop::new(&p, b.as_mut(), ActuatorLimits::default(), Integrator::Zoh, 1e-3, Some(&x0)).unwrap();
                let steps = s.steps();
                assert_eq!((got.time_s.len(), got.outputs.len()), (steps + 1, rows.len()));
                let (mut h, mut r) = ([0.0; 4], [0.0; 4]);
                for step in 0..=steps {
                    let t = step as f64 * 1e-3;
                    TestBump.sample(t, &mut h, &mut r);
                    let u = cl.control(t, &h, &r).to_vec();
                    let at = format!("{act} {name} {duration_s} s {outputs:?} step {step}");
                    assert_eq!(got.time_s[step], t, "{at}");
                    for c in 0..4 {
                        assert_eq!(got.road[c][step], h[c], "{at}: road {c}");
                        assert_eq!(got.commands[c][step].to_bits(), u[c].to_bits(), "{at}: command {c}");
                    }
                    let (x, w) = (cl.state(), cl.inputs());
                    for (series, &i) in got.outputs.iter().zip(&rows) {
                        let mut y = 0.0;
                        for (j, xj) in x.iter().enumerate().filter(|(j, _)| p.sys.c[(i, *j)] != 0.0) {
                            y += p.sys.c[(i, j)] * xj;
                        }
                        for (j, wj) in w.iter().enumerate().filter(|(j, _)| p.sys.d[(i, *j)] != 0.0) {
                            y += p.sys.d[(i, j)] * wj;
                        }
                        assert_eq!(series[step].to_bits(), y.to_bits(), "{at}: output {i}");
                    }
                    if step < steps {
                        cl.advance(t, &TestBump).unwrap();
                    }
                }
                if *name == "k" && duration_s > 1.0 {
                    assert!(got.commands[0].iter().any(|v| v.abs() > 1.0), "the law must act");
                }
            }
        }
        // Positive heave feedback: the lean run and the stepped loop fail
        // at the same step with the same message (or both run through).
        let kd = Mat::from_fn(4, nx, |_, j| if j == 0 { -1e5 } else { 0.0 });
        let s = SimSettings { duration_s: 10.0, dt_s: 1e-3, integrator: Integrator::Zoh, log_rate_hz: 10.0, outputs: None, initial_state: Vec::new() };
        let lean = simulate(&p, &mut StateFeedback::new("u", kd.clone()), &FlatRoad, &ActuatorLimits::default(), &s, Some(&x0)).err().map(|e| e.to_string());
        let mut law = StateFeedback::new("u", kd);
        let mut cl = ClosedLoop::new(&p, &mut law, ActuatorLimits::default(), Integrator::Zoh, 1e-3, Some(&x0)).unwrap();
        let stepped = (0..s.steps()).find_map(|step| {
            let t = step as f64 * 1e-3;
            cl.control(t, &[0.0; 4], &[0.0; 4]);
            cl.advance(t, &FlatRoad).err().map(|e| e.to_string())
        });
        if act == "Ideal" {
            assert!(lean.as_deref().is_some_and(|e| e.contains("simulation diverged at t = ")), "{lean:?}");
        }
        assert_eq!(lean, stepped, "{act}");
    }
}

/// `simulate_into` gives `simulate`'s result bit for bit whatever the
/// result it writes into held before: a longer run with every output, a
/// quarter car (one command, other outputs), a run that failed; on the
/// lean path (static gain, no limits) and the stepped one (limits, RK4).
#[test]
fn simulate_into_gives_simulates_bits_whatever_it_reuses() {
    use fullcar::sim::{simulate_into, SimResult};
    let full = plant(Actuator::Ideal);
    let quarter = Plant::new(build_model(&VehicleParams::thesis(), ModelKind::Quarter, &Actuator::Ideal).unwrap()).unwrap();
    let gain = Mat::from_fn(4, 14, |i, j| if j == 0 || j == 1 + i % 3 { 800.0 + 10.0 * (i + j) as f64 } else { 0.0 });
    let limited = ActuatorLimits { force_limit_n: Some(30.0), ..ActuatorLimits::default() };
    let few = |integrator, duration_s| SimSettings {
        duration_s,
        outputs: Some(vec!["heave_accel".into(), "susp_defl_*".into()]),
        ..settings(integrator, 1e-3)
    };
    let run = |p: &Plant, limits: &ActuatorLimits, s: &SimSettings, out: Option<&mut SimResult>| {
        let nc = p.n_commands();
        let mut law = StateFeedback::new("k", Mat::from_fn(nc, p.sys.nx(), |i, j| gain[(i % 4, j % 14)]));
        match out {
            Some(out) => simulate_into(p, &mut law, &TestBump, limits, s, None, out).map(|()| out.clone()),
            None => simulate(p, &mut law, &TestBump, limits, s, None),
        }
    };
    let open = ActuatorLimits::default();
    // What `out` holds before each run.
    let longer = run(&full, &open, &settings(Integrator::Zoh, 1e-3), None).unwrap();
    let quarter_run = run(&quarter, &open, &few(Integrator::Zoh, 0.7), None).unwrap();
    assert_eq!(quarter_run.commands.len(), 1);
    let befores = [SimResult::default(), longer, quarter_run];
    for (limits, integrator) in [(&open, Integrator::Zoh), (&limited, Integrator::Zoh), (&open, Integrator::Rk4)] {
        for s in [few(integrator, 1.3), settings(integrator, 1e-3)] {
            let want = run(&full, limits, &s, None).unwrap();
            for before in &befores {
                let mut out = before.clone();
                let got = run(&full, limits, &s, Some(&mut out)).unwrap();
                assert_eq!(got, want, "{limits:?} {integrator:?} {:?} after a run of {} samples", s.outputs, before.time_s.len());
            }
        }
    }
    // A refused run leaves `out` as it was; one that diverges leaves it
    // empty; the next run fills it as usual either way.
    let mut out = befores[1].clone();
    let bad = SimSettings { dt_s: -1.0, ..settings(Integrator::Zoh, 1e-3) };
    assert!(run(&full, &open, &bad, Some(&mut out)).is_err());
    assert_eq!(out, befores[1]);
    // (Refused by the loop's set-up: an initial state of the wrong length.)
    let mut law = StateFeedback::new("k", gain.clone());
    assert!(simulate_into(&full, &mut law, &TestBump, &open, &few(Integrator::Zoh, 0.5), Some(&[0.0; 3]), &mut out).is_err());
    assert_eq!(out, befores[1]);
    let mut unstable = StateFeedback::new("unstable", Mat::from_fn(4, 14, |_, j| if j == 0 { -5e7 } else { 0.0 }));
    let x0: Vec<f64> = (0..14).map(|i| if i == 0 { 0.01 } else { 0.0 }).collect();
    let err = simulate_into(&full, &mut unstable, &FlatRoad, &open, &settings(Integrator::Zoh, 1e-3), Some(&x0), &mut out).unwrap_err();
    assert!(err.to_string().contains("diverged"), "{err}");
    assert_eq!(out, SimResult::default());
    let s = few(Integrator::Zoh, 0.5);
    assert_eq!(run(&full, &open, &s, Some(&mut out)).unwrap(), run(&full, &open, &s, None).unwrap());
}

/// A built law is a static gain exactly for the passive car (the zero
/// gain, named `passive`) and LQR (the design's gain in plant coordinates);
/// every other kind is a dynamic law. The passive car's static gain gives
/// the bits of `Passive` called as a dynamic law under RK4 (the same
/// closed loop stepped the same way, the command `-0 x` summed from +0),
/// and agrees with it to rounding under ZOH (the lean loop against the
/// plain stepped loop), with and without limits.
#[test]
fn built_laws_are_static_gains_exactly_for_passive_and_lqr() {
    use fullcar::control::{design_lqr, ControllerSpec, LqrSpec, CONTROLLER_KINDS};
    let s = fullcar::scenario::Scenario::load("single-bump-up").unwrap();
    let p = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    for kind in CONTROLLER_KINDS {
        let ctx = fullcar::control::BuildContext { limits: s.limits, road: Some(&s.road) };
        let built = ControllerSpec::of_kind(kind).build_in(&p, &s.vehicle, s.kind, &s.actuator, 1e-3, &ctx).unwrap();
        match (*kind, &built.controller) {
            ("passive", Law::StaticGain(k)) => {
                assert_eq!(k.name(), "passive");
                assert_eq!((k.gain().nrows(), k.gain().ncols()), (4, 14));
                assert!((0..4).all(|i| (0..14).all(|j| k.gain()[(i, j)] == 0.0)));
            }
            ("lqr", Law::StaticGain(k)) => {
                let d = design_lqr(&s.vehicle, s.kind, &s.actuator, &LqrSpec::default()).unwrap();
                assert_eq!(k.gain(), d.controller("lqr", &p).unwrap().gain());
                assert_eq!(k.name(), "lqr");
            }
            ("passive" | "lqr", Law::Dynamic(_)) => panic!("{kind} must build to a static gain"),
            (_, Law::StaticGain(_)) => panic!("{kind} must build to a dynamic law"),
            (_, Law::Dynamic(c)) => assert!(!c.name().is_empty(), "{kind}"),
        }
    }
    let limited = ActuatorLimits { force_limit_n: Some(300.0), rate_limit_n_per_s: Some(1e5) };
    for limits in [ActuatorLimits::default(), limited] {
        let rk4 = settings(Integrator::Rk4, 1e-3);
        let a = simulate(&p, &mut Law::passive(&p), &TestBump, &limits, &rk4, None).unwrap();
        let b = simulate(&p, &mut Passive, &TestBump, &limits, &rk4, None).unwrap();
        assert_eq!(a, b, "{limits:?}");
        assert!(a.commands.iter().flatten().all(|u| u.to_bits() == 0), "+0 commands");
        let zoh = settings(Integrator::Zoh, 1e-3);
        let a = simulate(&p, &mut Law::passive(&p), &TestBump, &limits, &zoh, None).unwrap();
        let b = simulate(&p, &mut Passive, &TestBump, &limits, &zoh, None).unwrap();
        let d = max_rel_diff(&a, &b);
        assert!(d < 1e-12, "{limits:?}: lean passive vs stepped differ by {d:e} of the peak");
        assert!(a.output("heave_accel").unwrap().iter().any(|v| v.abs() > 0.1), "the bump must move the car");
    }
}
