//! The C entry points allocate nothing: `fsic_step` on every tick, and `fsic_init`,
//! `fsic_retune` (accepted and refused), `fsic_reset`, `fsic_params_default` and
//! `fsic_error_text`, counted by a global allocator that only this test binary uses (the std
//! build, whose boundary runs each call inside `catch_unwind`).
//!
//! The count is per thread (a `const`-initialised thread-local without destructor, which the
//! allocator may touch safely), so the test harness's own threads do not disturb it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::c_void;

use fsic_c::ffi::*;
use fsic_c::*;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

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

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[repr(C, align(16))]
struct Memory([u8; 8192]);

#[test]
fn the_counter_sees_allocations() {
    let before = allocations();
    let v = std::hint::black_box(vec![1.0f64; 16]);
    assert!(allocations() > before);
    drop(v);
}

#[test]
fn no_entry_point_allocates() {
    assert!(fsic_size() <= 8192);
    let mut mem = Box::new(Memory([0; 8192]));
    let ctl: *mut c_void = mem.0.as_mut_ptr().cast();
    let mut out = FsicOutputs::default();
    let mut p = FsicParams::from_params(&fsic::ControllerParams::DEFAULT);
    let mut sum = 0.0;
    let before = allocations();
    // SAFETY: ctl is fsic_size() bytes aligned to 16 (fsic_align() <= 16), p and out are valid,
    // and nothing else refers to them.
    unsafe {
        for q_mode in 0..4 {
            assert_eq!(fsic_params_default(&mut p), FSIC_OK);
            p.q_mode = q_mode;
            assert_eq!(fsic_init(ctl, &p), FSIC_OK);
            let tuned = FsicParams {
                Kp: 4.0,
                tau_q: p.tau_q * 1.3,
                tau_l: p.tau_l * 0.9,
                tau_qi: p.tau_qi * 1.2,
                tau_f: p.tau_f * 2.0,
                tau_v: 2e-3,
                ..p
            };
            for k in 0..3000 {
                let t = k as f64 * 1e-3;
                let code = fsic_step(
                    ctl,
                    0.5 * (2.0 * t).sin(),
                    0.45 * (2.0 * t - 0.1).sin(),
                    &mut out,
                );
                assert_eq!(code, FSIC_OK);
                sum += out.tau;
                if k % 500 == 250 {
                    let q = if k % 1000 == 250 { &tuned } else { &p };
                    assert_eq!(fsic_retune(ctl, q), FSIC_OK);
                }
                if k == 2500 {
                    assert_eq!(fsic_reset(ctl), FSIC_OK);
                }
            }
            // Refusals allocate nothing either, nor do their texts.
            let bad = FsicParams { tau_q: -1.0, ..p };
            assert_eq!(fsic_retune(ctl, &bad), FSIC_E_PARAM - 5);
            assert_eq!(fsic_init(ctl, &bad), FSIC_E_PARAM - 5);
            assert_eq!(fsic_step(ctl, f64::NAN, 0.0, &mut out), FSIC_E_INPUT);
            assert!(!fsic_error_text(FSIC_E_PARAM - 5).is_null());
        }
    }
    let after = allocations();
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "{} allocations", after - before);
}
