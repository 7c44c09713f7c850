//! `update_outputs` + `do_step` never allocate, for any damper, at the 0.1 ms-or-longer steps
//! the actuator's history is sized for (a delay's history is reserved in `initialize`).
//! A counting global allocator, in its own test binary with a single test.

use fmi_cs_testing::allocations::{self as counter, count_this_thread, CountingAllocator};
use fmu_damper::{
    FrictionDamper, IdealVariableDamper, MRDamper, MRDamperSpencer, Model, Ports, ViscousDamper,
};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations of 3000 steps of a stroke with a changing demand and varying steps.
fn allocations<M: Ports>(name: &str, mut m: M) {
    m.initialize(0.0).unwrap();
    let before = counter::allocations();
    let (mut t, mut acc) = (0.0, 0.0);
    let w = std::f64::consts::TAU * 1.3;
    for k in 0..3000 {
        let h = [1e-3, 2.5e-4, 4e-3][k % 3];
        m.set_ports(
            0.03 * w * (w * t).cos(),
            0.03 * (w * t).sin(),
            -4000.0 * (3.0 * t).cos(),
        );
        m.update_outputs();
        m.do_step(t, h).unwrap();
        acc += m.output_force();
        t += h;
    }
    assert!(acc.is_finite());
    let n = counter::allocations() - before;
    assert_eq!(n, 0, "{name}: stepping allocated {n} times");
}

#[test]
fn stepping_does_not_allocate() {
    count_this_thread();
    let mut spencer_delayed = MRDamperSpencer::default();
    spencer_delayed.delay = 0.02;
    let mut mr_delayed = MRDamper::default();
    mr_delayed.delay = 0.02;
    let mut ideal_delayed = IdealVariableDamper::default();
    ideal_delayed.delay = 0.02;
    allocations("ViscousDamper", ViscousDamper::default());
    allocations("IdealVariableDamper", IdealVariableDamper::default());
    allocations("IdealVariableDamper 20 ms delay", ideal_delayed);
    allocations("FrictionDamper", FrictionDamper::default());
    allocations("MRDamper", MRDamper::default());
    allocations("MRDamper 20 ms delay", mr_delayed);
    allocations("MRDamperSpencer", MRDamperSpencer::default());
    allocations("MRDamperSpencer 20 ms delay", spencer_delayed);
    // the counter works: initialize of a delayed device reserves its history
    let before = counter::allocations();
    let mut d = MRDamperSpencer::default();
    d.delay = 0.02;
    d.initialize(0.0).unwrap();
    assert!(counter::allocations() > before);
}
