//! The C entry points allocate nothing: `fsic_step` on every tick, and `fsic_init`,
//! `fsic_retune` (accepted and refused), `fsic_reset`, `fsic_params_default` and
//! `fsic_error_text`, counted by a global allocator that only this test binary uses (the std
//! build, whose boundary runs each call inside `catch_unwind`).

use std::ffi::c_void;

use alloc_count::allocations;

use fsic_c::ffi::*;
use fsic_c::*;

// The allocator that counts (per thread, so the harness's threads do not disturb it; its own
// test shows that it sees allocations).
#[global_allocator]
static ALLOCATOR: alloc_count::Counting = alloc_count::Counting;

#[repr(C, align(16))]
struct Memory([u8; 8192]);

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
