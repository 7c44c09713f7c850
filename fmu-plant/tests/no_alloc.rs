//! `do_step` must not allocate: count heap allocations with a wrapping global allocator.

use fmi_cs::Model;
use fmu_plant::{FullCar, HalfCar, HalfTruck, Motorcycle, QuarterCar, Seat};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// Only the test's own thread counts: the test harness's main thread allocates now and then
// while a test runs (seen as 4 stray allocations when the machine is loaded). A `const`
// thread-local `Cell<bool>` needs neither allocation nor a destructor, so the allocator may
// read it.
thread_local! {
    static MEASURING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count_if_measuring() {
    if MEASURING.with(|m| m.get()) {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count_if_measuring();
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count_if_measuring();
        System.realloc(p, l, n)
    }
}

#[global_allocator]
static A: Counting = Counting;

fn no_alloc<M: Model>(mut m: M, drive: fn(&mut M, f64)) {
    m.initialize(0.0).unwrap();
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        drive(&mut m, t);
        m.do_step(t, 1e-3).unwrap();
    }
    assert_eq!(
        ALLOCS.load(Ordering::SeqCst) - before,
        0,
        "{}",
        M::MODEL_IDENTIFIER
    );
}

fn z(t: f64) -> f64 {
    0.05 * (30.0 * t).sin()
}

#[test]
fn do_step_does_not_allocate() {
    MEASURING.with(|m| m.set(true));
    // One test function: the counter is global, parallel tests would disturb it.
    no_alloc(QuarterCar::default(), |m, t| m.plant.inp.z_road[0] = z(t));
    no_alloc(HalfCar::default(), |m, t| m.plant.inp.z_road[1] = z(t));
    no_alloc(Motorcycle::default(), |m, t| m.plant.inp.z_road[0] = z(t));
    no_alloc(FullCar::default(), |m, t| m.plant.inp.z_road[2] = z(t));
    no_alloc(HalfTruck::default(), |m, t| m.plant.inp.z_road[1] = z(t));
    no_alloc(Seat::default(), |m, t| m.plant.inp.z_road[0] = z(t));
}
