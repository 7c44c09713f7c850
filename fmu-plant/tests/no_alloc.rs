//! `do_step` must not allocate: count heap allocations with a wrapping global allocator.

use fmi_cs::Model;
use fmi_cs_testing::allocations::{allocations, count_this_thread, CountingAllocator};
use fmu_plant::{FullCar, HalfCar, HalfTruck, Motorcycle, QuarterCar, Seat};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// 500 steps of `m` driven by `drive`, counted from the first: the counted window holds
/// the sub-stepped steps, the build of the composed step (at the 4th step) and composed
/// steps (`composed_steps` reads how many; at least one is required).
fn no_alloc<M: Model>(mut m: M, drive: fn(&mut M, f64), composed_steps: fn(&M) -> u64) {
    m.initialize(0.0).unwrap();
    let before = allocations();
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        drive(&mut m, t);
        m.do_step(t, 1e-3).unwrap();
    }
    assert_eq!(allocations() - before, 0, "{}", M::MODEL_IDENTIFIER);
    assert!(
        composed_steps(&m) > 0,
        "{}: no step composed",
        M::MODEL_IDENTIFIER
    );
}

fn z(t: f64) -> f64 {
    0.05 * (30.0 * t).sin()
}

#[test]
fn do_step_does_not_allocate_and_a_new_instance_is_heap_free() {
    count_this_thread();
    // One test function: the counter is global, parallel tests would disturb it.
    no_alloc(
        QuarterCar::default(),
        |m, t| m.plant.inp.z_road[0] = z(t),
        |m| m.plant.composed_steps,
    );
    no_alloc(
        HalfCar::default(),
        |m, t| m.plant.inp.z_road[1] = z(t),
        |m| m.plant.composed_steps,
    );
    no_alloc(
        Motorcycle::default(),
        |m, t| m.plant.inp.z_road[0] = z(t),
        |m| m.plant.composed_steps,
    );
    no_alloc(
        FullCar::default(),
        |m, t| m.plant.inp.z_road[2] = z(t),
        |m| m.plant.composed_steps,
    );
    no_alloc(
        HalfTruck::default(),
        |m, t| m.plant.inp.z_road[1] = z(t),
        |m| m.plant.composed_steps,
    );
    no_alloc(
        Seat::default(),
        |m, t| m.plant.inp.z_road[0] = z(t),
        |m| m.plant.composed_steps,
    );
    fresh_is_heap_free_and_the_default::<QuarterCar>();
    fresh_is_heap_free_and_the_default::<HalfCar>();
    fresh_is_heap_free_and_the_default::<Motorcycle>();
    fresh_is_heap_free_and_the_default::<FullCar>();
    fresh_is_heap_free_and_the_default::<HalfTruck>();
    fresh_is_heap_free_and_the_default::<Seat>();
}

/// A new instance's plant ([`Model::fresh`]) is its parameters alone, built when
/// initialization ends: `fmi2Instantiate` allocates nothing beyond the instance itself and
/// solves nothing, and once initialized the plant is what `Default` builds, bit for bit.
fn fresh_is_heap_free_and_the_default<M: Model + std::fmt::Debug>() {
    let before = allocations();
    let mut fresh = M::fresh();
    assert_eq!(allocations() - before, 0, "{}", M::MODEL_IDENTIFIER);
    fresh.initialize(0.0).unwrap();
    // Debug prints every f64 so that it reads back to the same bits (and -0.0 as such)
    let text = |m: &M| format!("{m:?}");
    assert_eq!(text(&fresh), text(&M::default()), "{}", M::MODEL_IDENTIFIER);
}
