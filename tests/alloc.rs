//! No heap allocation inside the simulation step loop: a counting global
//! allocator shows that doubling the number of steps adds no allocation,
//! and that `simulate_into` writing into an earlier result allocates no
//! memory that grows with the run.

use fullcar::control::ControllerSpec;
use fullcar::model::build_model;
use fullcar::scenario::Scenario;
use fullcar::sim::{simulate, Integrator, Plant, SimSettings};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Only allocations of the thread running the simulation count (the
    // test harness and the other tests allocate on their own threads).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

fn count(bytes: usize) {
    if COUNTING.with(|c| c.get()) {
        ALLOCS.with(|a| a.set(a.get() + 1));
        BYTES.with(|b| b.set(b.get() + bytes));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count(l.size());
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count(n);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(kind: &str, integrator: Integrator, duration_s: f64) -> usize {
    let s = Scenario::load("double-bump-up").unwrap();
    let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let mut built = ControllerSpec::of_kind(kind).build(&plant, &s.vehicle, s.kind, &s.actuator, 1e-3).unwrap();
    let settings = SimSettings { duration_s, dt_s: 1e-3, integrator, log_rate_hz: 100.0, outputs: None, initial_state: Vec::new() };
    let c = built.controller.as_mut();
    let before = ALLOCS.with(Cell::get);
    COUNTING.with(|f| f.set(true));
    let r = simulate(&plant, c, &s.road, &s.limits, &settings, None);
    COUNTING.with(|f| f.set(false));
    let after = ALLOCS.with(Cell::get);
    let r = r.unwrap();
    drop(r);
    after - before
}

#[test]
fn step_loop_does_not_allocate() {
    for kind in ["passive", "lqr", "lqg"] {
        for integ in [Integrator::Zoh, Integrator::Rk4] {
            let _warm_up = allocations(kind, integ, 0.5); // one-time lazy initialisation
            let short = allocations(kind, integ, 1.0);
            let long = allocations(kind, integ, 2.0);
            assert_eq!(short, long, "{kind} {integ:?}: {short} allocations for 1000 steps, {long} for 2000");
        }
    }
}

/// Allocations of one nonlinear-plant run (RK4 on the nonlinear rhs) with bump stops.
fn nonlinear_allocations(kind: &str, duration_s: f64) -> usize {
    let mut s = Scenario::load("double-bump-up").unwrap();
    s.vehicle.bump_stop_front = Some(fullcar::params::BumpStop { compression_clearance_m: Some(0.01), rebound_clearance_m: None, stiffness_n_per_m: 1e5, cubic_n_per_m3: 0.0, damping_ns_per_m: 100.0, force_table: None });
    // The rear as a force-deflection table (the other law).
    let table = vec![[0.0, 0.0], [0.01, 1000.0], [0.02, 4000.0]];
    s.vehicle.bump_stop_rear = Some(fullcar::params::BumpStop { stiffness_n_per_m: 0.0, force_table: Some(table), ..s.vehicle.bump_stop_front.clone().unwrap() });
    let plant = Plant::of(&s.vehicle, s.kind, &s.actuator, fullcar::sim::PlantModel::Nonlinear).unwrap();
    let mut built = ControllerSpec::of_kind(kind).build(&plant, &s.vehicle, s.kind, &s.actuator, 1e-3).unwrap();
    let settings = SimSettings { duration_s, dt_s: 1e-3, integrator: Integrator::Rk4, log_rate_hz: 100.0, outputs: None, initial_state: Vec::new() };
    let before = ALLOCS.with(Cell::get);
    COUNTING.with(|f| f.set(true));
    let r = simulate(&plant, built.controller.as_mut(), &s.road, &s.limits, &settings, None);
    COUNTING.with(|f| f.set(false));
    let after = ALLOCS.with(Cell::get);
    let r = r.unwrap();
    // (The first bump is at 1 s: the warm-up run stops before it.)
    for c in ["fl", "rl"] {
        assert!(duration_s < 1.0 || r.output(&format!("bump_stop_force_{c}")).unwrap().iter().any(|f| *f != 0.0), "the run reaches the {c} stop");
    }
    after - before
}

#[test]
fn nonlinear_step_loop_does_not_allocate() {
    for kind in ["passive", "lqr", "lqg"] {
        let _warm_up = nonlinear_allocations(kind, 0.5);
        let (short, long) = (nonlinear_allocations(kind, 3.0), nonlinear_allocations(kind, 6.0));
        assert_eq!(short, long, "{kind}: {short} allocations for 3000 steps, {long} for 6000");
    }
}

/// Bytes allocated by one run of `duration_s` written into `out`.
fn bytes_into(out: &mut fullcar::sim::SimResult, duration_s: f64) -> usize {
    let s = Scenario::load("double-bump-up").unwrap();
    let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let mut built = ControllerSpec::of_kind("lqr").build(&plant, &s.vehicle, s.kind, &s.actuator, 1e-3).unwrap();
    let settings = SimSettings { duration_s, dt_s: 1e-3, integrator: Integrator::Zoh, log_rate_hz: 100.0, outputs: None, initial_state: Vec::new() };
    let before = BYTES.with(Cell::get);
    COUNTING.with(|f| f.set(true));
    let r = fullcar::sim::simulate_into(&plant, built.controller.as_mut(), &s.road, &s.limits, &settings, None, out);
    COUNTING.with(|f| f.set(false));
    let after = BYTES.with(Cell::get);
    r.unwrap();
    after - before
}

#[test]
fn simulate_into_reuses_the_series_memory() {
    let mut out = fullcar::sim::SimResult::default();
    // The first run into an empty result allocates its series (49 outputs,
    // 4 commands, 4 road heights, time) of 2,001 samples.
    let first = bytes_into(&mut out, 2.0);
    let series = out.outputs.len() + out.commands.len() + 5;
    assert_eq!(series, 58);
    assert!(first >= series * 2001 * 8, "{first} bytes");
    // Later runs as long or shorter allocate the same bytes whatever their length.
    let (long, short) = (bytes_into(&mut out, 2.0), bytes_into(&mut out, 1.0));
    assert_eq!(long, short, "{long} bytes for 2,000 steps, {short} for 1,000");
    assert!(long + series * 2001 * 8 <= first, "{long} bytes after reuse, {first} the first time");
    assert_eq!(out.time_s.len(), 1001);
}
