//! `do_step` never allocates, for any profile (the harmonics are built in `initialize`).
//! A counting global allocator, in its own test binary with a single test.

use fmi_cs::Model;
use fmi_cs_testing::allocations::{allocations, count_this_thread, CountingAllocator};
use fmu_road::{Road, PROFILE};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn do_step_does_not_allocate() {
    count_this_thread();
    for p in PROFILE.items.iter().map(|it| it.name) {
        let mut r = Road {
            profile: fmu_road::profile(p),
            offset: 1.0,
            ..Road::default()
        };
        r.initialize(0.0).unwrap();
        let before = allocations();
        let mut acc = 0.0;
        for k in 0..2000 {
            r.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            acc += r.z_road + r.dz_road;
        }
        let after = allocations();
        assert!(acc.is_finite());
        assert_eq!(
            after,
            before,
            "{p}: do_step allocated {} times",
            after - before
        );
    }
    // the counter works: initialize of a harmonic road does allocate
    let before = allocations();
    let mut r = Road {
        profile: fmu_road::profile("iso8608"),
        ..Road::default()
    };
    r.initialize(0.0).unwrap();
    assert!(allocations() > before);
}
