//! `do_step` never allocates, for any profile (the harmonics are built in `initialize`).
//! A counting global allocator, in its own test binary with a single test.

use fmi_cs::Model;
use fmu_road::{Road, PROFILE};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        System.realloc(ptr, layout, size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn do_step_does_not_allocate() {
    for p in PROFILE.items.iter().map(|it| it.name) {
        let mut r = Road {
            profile: fmu_road::profile(p),
            offset: 1.0,
            ..Road::default()
        };
        r.initialize(0.0).unwrap();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let mut acc = 0.0;
        for k in 0..2000 {
            r.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            acc += r.z_road + r.dz_road;
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(acc.is_finite());
        assert_eq!(
            after,
            before,
            "{p}: do_step allocated {} times",
            after - before
        );
    }
    // the counter works: initialize of a harmonic road does allocate
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut r = Road {
        profile: fmu_road::profile("iso8608"),
        ..Road::default()
    };
    r.initialize(0.0).unwrap();
    assert!(ALLOCATIONS.load(Ordering::SeqCst) > before);
}
