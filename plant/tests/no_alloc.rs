//! The real-time path (step, outputs, save and load of the state) never allocates. A counting
//! global allocator records allocations made by this test's own thread while counting is on,
//! so that the test harness's threads do not disturb the count.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

mod common;

use common::{chirp, pulse, H};
use joint::{Integrator, Plant, PlantModel, PlantParams, StepOutcome, MAX_STATE_LEN};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    // Const-initialised `Cell<bool>`: no destructor and no lazy allocation, so the allocator can
    // read it.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; the bookkeeping touches
// only an atomic and a const-initialised thread-local.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: `ptr` was allocated by `System` (through this allocator) with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by `System` (through this allocator) with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn step_outputs_and_state_io_do_not_allocate() {
    // The counter itself works.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);

    for (model, integrator) in [
        (PlantModel::RigidLinear, Integrator::Adaptive),
        (PlantModel::TwoInertia, Integrator::Adaptive),
        (PlantModel::TwoInertia, Integrator::FixedRk4),
    ] {
        let mut plant = Plant::new(&PlantParams {
            model,
            integrator,
            ..PlantParams::default()
        })
        .unwrap();
        let mut buf = [0.0; MAX_STATE_LEN];
        let n = plant.state_len();
        let mut sum = 0.0;
        let count = allocations_in(|| {
            // The accuracy chirp through the link-torque pulse: backlash contacts (events of the
            // adaptive integrator), stick-slip and rejected steps.
            for k in 0..1400 {
                let outcome = plant.step(H, chirp(k as f64 * H), pulse(k)).unwrap();
                assert_eq!(outcome, StepOutcome::Completed);
                sum += plant.outputs().theta;
                plant.save_state(&mut buf[..n]).unwrap();
                plant.load_state(&buf[..n]).unwrap();
            }
            // Refusals and divergence on the real-time path do not allocate either.
            assert!(plant.step(-1.0, 0.0, 0.0).is_err());
            assert!(plant.step(1e-3, f64::NAN, 0.0).is_err());
            assert!(plant.load_state(&buf[..n - 1]).is_err());
            let _ = plant.step(1e-3, f64::MAX, f64::MAX).unwrap();
            plant.reset();
        });
        assert!(sum.is_finite());
        assert_eq!(count, 0, "{model:?} {integrator:?}: {count} allocations");
    }
}
