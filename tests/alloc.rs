//! No heap allocation inside the simulation step loop: a counting global
//! allocator shows that doubling the number of steps adds no allocation.

use fullcar::control::{Controller, ControllerSpec};
use fullcar::model::build_model;
use fullcar::scenario::Scenario;
use fullcar::sim::{simulate, Integrator, Plant, SimSettings};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only allocations of the thread running the simulation count (the
    // test harness allocates on its own threads).
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if COUNTING.with(|c| c.get()) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(kind: &str, integrator: Integrator, duration_s: f64) -> usize {
    let s = Scenario::load("double-bump-up").unwrap();
    let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator).unwrap()).unwrap();
    let mut built = ControllerSpec::of_kind(kind).build(&plant, &s.vehicle, s.kind, &s.actuator, 1e-3).unwrap();
    let settings = SimSettings { duration_s, dt_s: 1e-3, integrator, log_rate_hz: 100.0, outputs: None };
    let c: &mut dyn Controller = built.controller.as_mut();
    let before = ALLOCS.load(Ordering::Relaxed);
    COUNTING.with(|f| f.set(true));
    let r = simulate(&plant, c, &s.road, &s.limits, &settings, None);
    COUNTING.with(|f| f.set(false));
    let after = ALLOCS.load(Ordering::Relaxed);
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
