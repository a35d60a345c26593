//! MPC: equivalence with the discrete LQR when unconstrained, the
//! unconstrained shortcut against clarabel, constraint satisfaction on the
//! built-in bumps, MPC vs saturated LQR, solver-failure fallback, and
//! (ignored, release) solve-time measurement.

use faer::Mat;
use fullcar::control::mpc::DEFAULT_MPC_FORCE_LIMIT_N;
use fullcar::control::*;
use fullcar::lti::{c2d, dare};
use fullcar::model::build_model;
use fullcar::scenario::{run_scenario, Scenario};
use fullcar::sim::{simulate, Plant};
use rand::{Rng, SeedableRng};

const BUMPS: [&str; 4] = ["single-bump-up", "double-bump-up", "single-bump-down", "double-bump-down"];

/// A built-in bump scenario ending 1.25 s after its last rear bump (the
/// built-ins run 2.5-3.5 s longer on a flat road, where the MPC only
/// settles the car: nothing there can reach a limit the bumps did not).
fn bump_scenario(name: &str) -> Scenario {
    let mut s = Scenario::load(name).unwrap();
    s.sim.duration_s = match name {
        "single-bump-up" => 5.8,
        "single-bump-down" => 3.0,
        _ => 4.5,
    };
    s
}

fn plant_of(s: &Scenario) -> Plant {
    Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap()
}

fn unconstrained(horizon: usize) -> MpcOptions {
    MpcOptions { horizon, force_limit_n: 1e7, travel_limit_m: Some(1e3), sample_time_s: Some(1e-3), ..Default::default() }
}

/// The DARE gain of `design` at `dt`, on the plant states (computed here,
/// independently of the MPC).
fn discrete_lqr_gain(design: &LqrDesign, plant: &Plant, dt: f64) -> Mat<f64> {
    let sys = &design.lqr_sys;
    let d = c2d(sys, dt).unwrap();
    let cmd = command_inputs(sys);
    let bu = Mat::from_fn(sys.nx(), cmd.len(), |i, j| d.b[(i, cmd[j])]);
    let w = &design.weights;
    let sol = dare(d.a.as_ref(), bu.as_ref(), w.q.as_ref(), w.r.as_ref(), Some(w.n.as_ref())).unwrap();
    let names = &design.design_sys.state_names;
    let sel = Mat::from_fn(names.len(), plant.sys.nx(), |i, j| {
        if plant.sys.state_names[j] == names[i] {
            1.0
        } else {
            0.0
        }
    });
    match &design.reduction {
        Some(r) => &sol.k * &r.t_left * &sel,
        None => &sol.k * &sel,
    }
}

/// Outputs of `plant` at state `x` on a flat road with no command acting.
fn outputs(plant: &Plant, x: &[f64]) -> Vec<f64> {
    (0..plant.sys.ny()).map(|i| (0..x.len()).map(|j| plant.sys.c[(i, j)] * x[j]).sum()).collect()
}

#[test]
fn unconstrained_mpc_first_move_is_the_discrete_lqr_law() {
    let s = Scenario::load("single-bump-up").unwrap();
    let plant = plant_of(&s);
    let dt = s.sim.dt_s;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for dm in [DesignModel::Full, DesignModel::Reduced(10)] {
        let spec = LqrSpec { design_model: dm, ..Default::default() };
        let design = design_lqr(&s.vehicle, s.kind, &s.actuator, &spec).unwrap();
        let k = discrete_lqr_gain(&design, &plant, dt);
        let mut mpc = Mpc::new("mpc", &plant, &design, &unconstrained(60), s.vehicle.rattle_space_m, dt, None).unwrap();
        let gap = (mpc.lqr_gain() - &k).norm_l2() / k.norm_l2();
        assert!(gap < 1e-9, "{dm:?}: MPC's fallback gain differs from the DARE gain by {gap:e}");
        for trial in 0..5 {
            let x: Vec<f64> = plant
                .sys
                .state_names
                .iter()
                .map(|n| if n.contains("rate") || n.contains("vel") { rng.random_range(-0.3..0.3) } else { rng.random_range(-0.03..0.03) })
                .collect();
            let y = outputs(&plant, &x);
            let mut u = vec![0.0; plant.n_commands()];
            mpc.reset();
            mpc.update(0.0, &x, &y, &mut u);
            let want: Vec<f64> = (0..k.nrows()).map(|i| -(0..x.len()).map(|j| k[(i, j)] * x[j]).sum::<f64>()).collect();
            let norm = want.iter().map(|v| v * v).sum::<f64>().sqrt();
            let err = u.iter().zip(&want).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
            assert_eq!(mpc.stats().solved, 1, "{dm:?} trial {trial}: {:?}", mpc.stats());
            assert_eq!(mpc.stats().unconstrained, 1, "{dm:?} trial {trial}: no bound is active, so no clarabel call");
            assert!(err <= 1e-6 * norm, "{dm:?} trial {trial}: MPC {u:?} vs LQR {want:?} (rel {:e})", err / norm);
        }
    }
}

/// Drives the plant with `fast` (shortcut on) and feeds the same inputs to
/// `slow` (every step solved by clarabel); records, per MPC sample, whether
/// `fast` took the shortcut and the largest command difference, N.
struct Pair {
    fast: Mpc,
    slow: Mpc,
    u_slow: Vec<f64>,
    samples: Vec<(bool, f64)>,
}

impl Controller for Pair {
    fn name(&self) -> &str {
        "pair"
    }
    fn reset(&mut self) {
        self.fast.reset();
        self.slow.reset();
        self.samples.clear();
    }
    fn update(&mut self, t_s: f64, x: &[f64], y: &[f64], u: &mut [f64]) {
        let (solves, shortcuts) = (self.fast.stats().solves(), self.fast.stats().unconstrained);
        self.fast.update(t_s, x, y, u);
        self.slow.update(t_s, x, y, &mut self.u_slow);
        if self.fast.stats().solves() > solves {
            let gap = u.iter().zip(&self.u_slow).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            self.samples.push((self.fast.stats().unconstrained > shortcuts, gap));
        }
    }
}

#[test]
fn unconstrained_shortcut_gives_clarabels_command_and_leaves_active_bounds_to_clarabel() {
    let mut s = Scenario::load("double-bump-up").unwrap();
    s.sim.duration_s = 2.0;
    let plant = plant_of(&s);
    let design = design_lqr(&s.vehicle, s.kind, &s.actuator, &LqrSpec::default()).unwrap();
    // A tight force bound, so that the bumps make it active.
    let opts = MpcOptions { force_limit_n: 800.0, ..Default::default() };
    let slow_opts = MpcOptions { unconstrained_shortcut: false, ..opts.clone() };
    let new = |o: &MpcOptions| Mpc::new("mpc", &plant, &design, o, s.vehicle.rattle_space_m, s.sim.dt_s, Some(&s.road)).unwrap();
    let mut pair = Pair { fast: new(&opts), slow: new(&slow_opts), u_slow: vec![0.0; plant.n_commands()], samples: Vec::new() };
    simulate(&plant, &mut pair, &s.road, &s.limits, &s.sim, None).unwrap();
    let (fast, slow) = (pair.fast.stats(), pair.slow.stats());
    eprintln!("shortcut {} of {} samples, {} clarabel iterations", fast.unconstrained, fast.solves(), fast.iterations);
    assert_eq!(slow.unconstrained, 0, "shortcut off, yet used");
    assert_eq!(slow.fallbacks() + fast.fallbacks(), 0, "{slow:?} {fast:?}");
    assert!(fast.unconstrained > 0, "shortcut never taken");
    assert!(fast.clarabel_solves() > 0, "the bumps never activated a bound");
    let worst = |shortcut: bool| pair.samples.iter().filter(|s| s.0 == shortcut).fold(0.0f64, |m, s| m.max(s.1));
    let (gap_short, gap_clarabel) = (worst(true), worst(false));
    eprintln!("largest command gap to clarabel: shortcut steps {gap_short:e} N, clarabel steps {gap_clarabel:e} N");
    // Clarabel solves to its tolerances (1e-8), which leaves the shortcut's
    // command a few 1e-4 N from clarabel's on this run: 5e-3 N is the
    // margin. On clarabel steps both runs solve the same QP.
    assert!(gap_short <= 5e-3, "shortcut differs from clarabel by {gap_short} N");
    assert!(gap_clarabel <= 1e-9, "clarabel steps differ by {gap_clarabel} N");
}

#[test]
fn an_active_force_bound_is_solved_by_clarabel() {
    let s = Scenario::load("single-bump-up").unwrap();
    let plant = plant_of(&s);
    let design = design_lqr(&s.vehicle, s.kind, &s.actuator, &LqrSpec::default()).unwrap();
    let opts = MpcOptions { force_limit_n: 100.0, sample_time_s: Some(s.sim.dt_s), ..Default::default() };
    let mut mpc = Mpc::new("mpc", &plant, &design, &opts, s.vehicle.rattle_space_m, s.sim.dt_s, None).unwrap();
    let mut x = vec![0.0; plant.sys.nx()];
    x[plant.sys.state_index("heave_rate").unwrap()] = 1.0;
    let k = mpc.lqr_gain();
    let lqr_peak = (0..k.nrows()).map(|i| (0..x.len()).map(|j| k[(i, j)] * x[j]).sum::<f64>().abs()).fold(0.0, f64::max);
    assert!(lqr_peak > 2.0 * opts.force_limit_n, "the state must drive the unconstrained command past the bound: {lqr_peak}");
    let mut u = vec![0.0; plant.n_commands()];
    mpc.update(0.0, &x, &outputs(&plant, &x), &mut u);
    let st = mpc.stats();
    assert_eq!((st.solved, st.unconstrained), (1, 0), "{st:?}");
    let peak = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak <= opts.force_limit_n * (1.0 + 1e-6) && peak >= opts.force_limit_n * (1.0 - 1e-4), "{u:?}");
}

#[test]
fn mpc_respects_the_force_limit_and_the_rattle_space_on_every_bump() {
    for name in BUMPS {
        let s = bump_scenario(name);
        let out = run_scenario(&s, Some(&ControllerSpec::of_kind("mpc"))).unwrap();
        let stats = out.controller_stats.as_ref().unwrap();
        let peak_u = out.result.commands.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let travel = out.summary.get("overall", "susp_travel_peak").unwrap();
        eprintln!(
            "{name}: peak |u| {peak_u:.1} N, travel peak {:.4} m (rattle {:.3}), solved {} failed {} inaccurate {}",
            travel, s.vehicle.rattle_space_m, stats["mpc_solved"], stats["mpc_failed"], stats["mpc_inaccurate"]
        );
        assert!(peak_u <= DEFAULT_MPC_FORCE_LIMIT_N * (1.0 + 1e-6), "{name}: |u| reached {peak_u} N");
        assert!(travel <= s.vehicle.rattle_space_m * (1.0 + 1e-3), "{name}: travel {travel} m");
        assert_eq!(stats["mpc_failed"], 0.0, "{name}: {stats:?}");
    }
}

#[test]
fn mpc_vs_saturated_lqr_on_the_double_bumps() {
    for name in ["double-bump-up", "double-bump-down"] {
        let mut s = bump_scenario(name);
        s.limits.force_limit_n = Some(1000.0);
        let lqr = run_scenario(&s, Some(&ControllerSpec::of_kind("lqr"))).unwrap();
        let mpc = run_scenario(&s, Some(&ControllerSpec::of_kind("mpc"))).unwrap();
        let (a, b) = (lqr.summary.get("heave_accel", "wk_rms").unwrap(), mpc.summary.get("heave_accel", "wk_rms").unwrap());
        let peak_u = mpc.result.commands.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        eprintln!(
            "{name}: heave Wk RMS saturated LQR {a:.4}, MPC {b:.4} m/s^2 ({:+.1} %), MPC clipped by the plant {} times, peak |u| {peak_u:.1}",
            100.0 * (a - b) / a,
            mpc.result.clipped_commands
        );
        assert!(peak_u <= 1000.0 * (1.0 + 1e-6));
        assert!(b < a, "{name}: MPC {b} is not better than saturated LQR {a}");
    }
}

#[test]
fn failed_solves_fall_back_to_the_lqr_law_and_are_counted() {
    let s = Scenario::load("single-bump-up").unwrap();
    let plant = plant_of(&s);
    let design = design_lqr(&s.vehicle, s.kind, &s.actuator, &LqrSpec::default()).unwrap();
    // The 500 N bound is active on these states, so every step reaches
    // clarabel (the unconstrained shortcut would solve the others exactly).
    let opts = MpcOptions { max_iterations: 1, force_limit_n: 500.0, sample_time_s: Some(s.sim.dt_s), ..Default::default() };
    let mut mpc = Mpc::new("mpc", &plant, &design, &opts, s.vehicle.rattle_space_m, s.sim.dt_s, None).unwrap();
    let k = mpc.lqr_gain().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    mpc.reset();
    for step in 0..5 {
        let x: Vec<f64> = (0..plant.sys.nx()).map(|_| rng.random_range(-0.02..0.02)).collect();
        let y = outputs(&plant, &x);
        let mut u = vec![0.0; plant.n_commands()];
        mpc.update(step as f64 * s.sim.dt_s, &x, &y, &mut u);
        for (i, ui) in u.iter().enumerate() {
            let want = (-(0..x.len()).map(|j| k[(i, j)] * x[j]).sum::<f64>()).clamp(-500.0, 500.0);
            assert!((ui - want).abs() <= 1e-9 * want.abs().max(1.0), "step {step} command {i}: {ui} vs LQR {want}");
        }
    }
    let st = mpc.stats();
    assert_eq!(st.failed + st.inaccurate, 5, "{st:?}");
    assert_eq!(st.solved, 0);
    assert_eq!(mpc.stats().to_map()["mpc_failed"], st.failed as f64);
}

/// One MPC run of `single-bump-up` (rear bump 0.3 s after the front one)
/// with a 0.2 s horizon (20 steps of 10 ms), ending 1 s after the rear bump.
fn bump_with_preview(rear_preview: bool, preview_s: f64) -> fullcar::scenario::RunOutput {
    let mut s = Scenario::load("single-bump-up").unwrap();
    s.sim.duration_s = 5.5;
    let spec = ControllerSpec::Mpc(fullcar::control::MpcControllerSpec {
        sample_time_s: Some(0.01),
        rear_preview: Some(rear_preview),
        preview_s: Some(preview_s),
        ..Default::default()
    });
    let out = run_scenario(&s, Some(&spec)).unwrap();
    let st = out.controller_stats.as_ref().unwrap();
    assert_eq!(st["mpc_failed"] + st["mpc_inaccurate"], 0.0, "preview {rear_preview} {preview_s}: {st:?}");
    out
}

#[test]
fn preview_makes_the_mpc_measurably_better_on_a_bump() {
    let metric = |o: &fullcar::scenario::RunOutput, out: &str, m: &str| o.summary.get(out, m).unwrap();
    let none = bump_with_preview(false, 0.0);
    let rear = bump_with_preview(true, 0.0);
    let both = bump_with_preview(true, 0.1);
    for (name, o) in [("no preview", &none), ("rear preview", &rear), ("rear preview + 0.1 s sensor", &both)] {
        eprintln!(
            "{name}: susp travel peak front {:.4} m rear {:.4} m; heave Wk RMS {:.4} m/s^2, pitch We RMS {:.4} rad/s^2",
            metric(o, "susp_defl_fl", "peak_abs"),
            metric(o, "susp_defl_rl", "peak_abs"),
            metric(o, "heave_accel", "wk_rms"),
            metric(o, "pitch_accel", "we_rms"),
        );
    }
    let rear_travel = |o| metric(o, "susp_defl_rl", "peak_abs");
    let front_travel = |o| metric(o, "susp_defl_fl", "peak_abs");
    let heave = |o| metric(o, "heave_accel", "wk_rms");
    let pitch = |o| metric(o, "pitch_accel", "we_rms");
    // Rear preview must reduce heave (Wk) and pitch (We) RMS and the rear
    // travel, and leave the front travel within 1 %; the look-ahead sensor
    // must reduce heave further and the front travel too. The bounds are
    // looser than the effects seen, so that the test checks the direction
    // and rough size, not a snapshot.
    // Rear preview helps the rear axle's bump; it cannot change the front's.
    assert!(heave(&rear) < 0.97 * heave(&none), "rear preview: heave Wk RMS not reduced");
    assert!(pitch(&rear) < 0.95 * pitch(&none), "rear preview: pitch We RMS not reduced");
    assert!(rear_travel(&rear) < rear_travel(&none), "rear preview: rear travel larger");
    assert!((front_travel(&rear) - front_travel(&none)).abs() <= 0.01 * front_travel(&none));
    // The look-ahead sensor lets the front axle prepare too.
    assert!(heave(&both) < 0.8 * heave(&none), "sensor: heave Wk RMS not reduced");
    assert!(front_travel(&both) < 0.98 * front_travel(&none), "sensor: front travel not reduced");
}

/// `cargo test --release -p fullcar --test mpc -- --ignored --nocapture`
/// (prints the solve-time distribution; `benches/mpc.rs` is the benchmark).
#[test]
#[ignore]
fn solve_time_horizon_20() {
    let mut s = Scenario::load("double-bump-up").unwrap();
    s.sim.duration_s = 4.0;
    for design in ["full", "reduced"] {
        let spec = ControllerSpec::Mpc(fullcar::control::MpcControllerSpec { design_model: Some(design.into()), ..Default::default() });
        let out = run_scenario(&s, Some(&spec)).unwrap();
        let st = out.controller_stats.unwrap();
        let ms = |k: &str| 1e3 * st[k];
        eprintln!(
            "{design} design model, horizon 20, 4 inputs: solve time mean {:.3} ms, p50 {:.3} ms, p99 {:.3} ms, \
             max {:.3} ms; {:.1} iterations per clarabel solve; solved {} (unconstrained shortcut {}) inaccurate {} failed {}",
            ms("mpc_solve_time_mean_s"),
            ms("mpc_solve_time_p50_s"),
            ms("mpc_solve_time_p99_s"),
            ms("mpc_solve_time_max_s"),
            st["mpc_iterations_mean"],
            st["mpc_solved"],
            st["mpc_unconstrained"],
            st["mpc_inaccurate"],
            st["mpc_failed"]
        );
    }
}
