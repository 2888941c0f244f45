//! The real-time paths of the controller FMU allocate nothing: fmi2DoStep, fmi2GetReal/
//! Boolean, fmi2SetReal of inputs and fmi2SetReal/Boolean of tunable parameters (which rebuild
//! the filters) are driven through the export layer's C functions, in process (a global
//! allocator cannot see inside a dlopen'ed library), under a counting global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::ptr::null;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use fmi_export::fmi2::types::{Status, FMI2_CO_SIMULATION};
use fsic_controller::fmi2_exports::*;
use fsic_controller::fmu::vr;
use fsic_controller::FsicControllerFmu;

/// The value reference of a parameter, by its FMI name.
fn pvr(name: &str) -> u32 {
    fmi_export::variable::value_reference(&fsic_controller::fmu::VARIABLES, name).expect("declared")
}

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_get_and_set_allocate_nothing() {
    let guid = CString::new(
        fmi_export::fmi2::describe::<FsicControllerFmu>(None)
            .unwrap()
            .guid,
    )
    .unwrap();
    // SAFETY: valid strings and callbacks; `c` is used only while alive.
    unsafe {
        let c = fmi2Instantiate(
            c"ctl".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            null(),
            &fmi_import::ffi::silent_callbacks(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);

        let inputs = [vr::THETA_REF.get(), vr::THETA.get()];
        let outputs = [
            vr::TAU.get(),
            vr::D_HAT.get(),
            vr::OMEGA_HAT.get(),
            vr::ERROR.get(),
            vr::U_FB.get(),
            vr::U_FF.get(),
        ];
        let mut out = [0.0; 6];
        let mut sat = [0];
        let h = 1e-3;
        let mut theta = 0.0;

        COUNTING.store(true, Ordering::SeqCst);
        for k in 0..2000u32 {
            let t = f64::from(k) * h;
            let r = 0.5 * (2.0 * std::f64::consts::PI * 0.7 * t).sin();
            assert_eq!(
                fmi2SetReal(c, inputs.as_ptr(), 2, [r, theta].as_ptr()),
                Status::Ok
            );
            assert_eq!(fmi2DoStep(c, t, h, 1), Status::Ok);
            assert_eq!(
                fmi2GetReal(c, outputs.as_ptr(), 6, out.as_mut_ptr()),
                Status::Ok
            );
            assert_eq!(
                fmi2GetBoolean(c, [vr::SATURATED.get()].as_ptr(), 1, sat.as_mut_ptr()),
                Status::Ok
            );
            theta += 0.9 * (r - theta) * 0.05;
            if k % 250 == 100 {
                // Retuning between steps rebuilds the filters.
                let kp = 3.0 + f64::from(k % 7) * 0.1;
                let tau_l = 1.0 / (2.0 * std::f64::consts::PI * (0.6 + f64::from(k % 3) * 0.05));
                assert_eq!(
                    fmi2SetReal(
                        c,
                        [pvr("Kp"), pvr("tau_l")].as_ptr(),
                        2,
                        [kp, tau_l].as_ptr()
                    ),
                    Status::Ok
                );
                let ff = i32::from(k % 500 != 100);
                assert_eq!(
                    fmi2SetBoolean(c, [pvr("feedforward")].as_ptr(), 1, [ff].as_ptr()),
                    Status::Ok
                );
            }
        }
        COUNTING.store(false, Ordering::SeqCst);
        assert_eq!(
            ALLOCATIONS.load(Ordering::SeqCst),
            0,
            "the real-time paths allocated"
        );
        assert!(out.iter().all(|x| x.is_finite()));
        // The counter sees allocations made in this test binary.
        COUNTING.store(true, Ordering::SeqCst);
        drop(std::hint::black_box(Box::new(1u64)));
        COUNTING.store(false, Ordering::SeqCst);
        assert!(
            ALLOCATIONS.load(Ordering::SeqCst) > 0,
            "the counting allocator is not active"
        );
        fmi2FreeInstance(c);
    }
}
