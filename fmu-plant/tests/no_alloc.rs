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
fn do_step_does_not_allocate_and_a_new_instance_copies_a_heap_free_default() {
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

/// A new instance's plant is a copy of one built once per loaded library ([`Model::fresh`]),
/// kept for as long as the library stays loaded: it must hold no heap memory, or a master
/// that unloads the library after each instance (FMPy) would leave one allocation behind per
/// load. Also the copy must be what `Default` builds, bit for bit.
fn fresh_is_heap_free_and_the_default<M: Model + std::fmt::Debug>() {
    let first = M::fresh(); // builds the library's copy (allocating while it solves)
    let before = allocations();
    let copy = M::fresh();
    assert_eq!(allocations() - before, 0, "{}", M::MODEL_IDENTIFIER);
    // Debug prints every f64 so that it reads back to the same bits (and -0.0 as such)
    let text = |m: &M| format!("{m:?}");
    assert_eq!(text(&copy), text(&M::default()), "{}", M::MODEL_IDENTIFIER);
    assert_eq!(text(&first), text(&copy), "{}", M::MODEL_IDENTIFIER);
}
