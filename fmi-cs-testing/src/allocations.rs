//! A counting global allocator for the "no allocation per step" tests of the FMU crates:
//! each such test binary installs [`CountingAllocator`] and compares [`allocations`] around
//! the calls that must not allocate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting the allocations (and reallocations) of the threads that
/// called [`count_this_thread`].
pub struct CountingAllocator;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// Only the test's own thread counts: the test harness's main thread allocates now and then
// while a test runs (seen as 4 stray allocations when the machine is loaded). A `const`
// thread-local `Cell<bool>` needs neither allocation nor a destructor, so the allocator may
// read it.
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count_if_counting() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

// SAFETY: every call is forwarded to the system allocator unchanged.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_if_counting();
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        count_if_counting();
        System.realloc(ptr, layout, size)
    }
}

/// Count the allocations of the calling thread from now on.
pub fn count_this_thread() {
    COUNTING.with(|c| c.set(true));
}

/// Allocations counted so far (by every thread that called [`count_this_thread`]).
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::SeqCst)
}
