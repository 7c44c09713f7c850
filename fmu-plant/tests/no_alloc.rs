//! `do_step` must not allocate: count heap allocations with a wrapping global allocator.

use fmi_cs::Model;
use fmi_cs_testing::allocations::{allocations, count_this_thread, CountingAllocator};
use fmu_plant::{FullCar, HalfCar, HalfTruck, Motorcycle, QuarterCar, Seat};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn no_alloc<M: Model>(mut m: M, drive: fn(&mut M, f64)) {
    m.initialize(0.0).unwrap();
    let before = allocations();
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        drive(&mut m, t);
        m.do_step(t, 1e-3).unwrap();
    }
    assert_eq!(allocations() - before, 0, "{}", M::MODEL_IDENTIFIER);
}

fn z(t: f64) -> f64 {
    0.05 * (30.0 * t).sin()
}

#[test]
fn do_step_does_not_allocate() {
    count_this_thread();
    // One test function: the counter is global, parallel tests would disturb it.
    no_alloc(QuarterCar::default(), |m, t| m.plant.inp.z_road[0] = z(t));
    no_alloc(HalfCar::default(), |m, t| m.plant.inp.z_road[1] = z(t));
    no_alloc(Motorcycle::default(), |m, t| m.plant.inp.z_road[0] = z(t));
    no_alloc(FullCar::default(), |m, t| m.plant.inp.z_road[2] = z(t));
    no_alloc(HalfTruck::default(), |m, t| m.plant.inp.z_road[1] = z(t));
    no_alloc(Seat::default(), |m, t| m.plant.inp.z_road[0] = z(t));
}
