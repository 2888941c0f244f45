//! A global allocator that counts, for the tests that show a real-time path allocates nothing
//! (the controller's step and retune, and the C library's entry points).
//!
//! Why a crate: a test binary has one global allocator, declared in the binary itself, so each
//! no-allocation test needs the same few lines of allocator; they live here once. A test
//! declares `#[global_allocator] static A: alloc_count::Counting = alloc_count::Counting;` and
//! compares [`allocations`] before and after the path.
//!
//! The count is per thread (a `const`-initialised thread-local without destructor, which the
//! allocator may touch safely), so the test harness's own threads do not disturb it.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting the allocations (and reallocations) of each thread.
pub struct Counting;

fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to the system allocator, which upholds the
// GlobalAlloc contract; the counter is a plain thread-local Cell that never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: ptr was allocated by System with layout, as the caller guarantees.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr was allocated by System with layout, as the caller guarantees.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Allocations made by this thread so far (when [`Counting`] is the global allocator).
pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}
