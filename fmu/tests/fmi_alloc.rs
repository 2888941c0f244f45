//! The real-time paths of the controller FMU allocate nothing, through either FMI version:
//! fmi2DoStep and fmi3DoStep, the get functions of Reals and Booleans, the set of inputs and
//! the set of tunable parameters (which rebuild the filters) are driven through the export
//! layer's C functions, in process (a global allocator cannot see inside a dlopen'ed library),
//! under a counting global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::ptr::null;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use fmi_export::fmi2::types::{Status, FMI2_CO_SIMULATION};
use fmi_export::fmi3::types::Status as Status3;
use fsic_controller::fmi2_exports::*;
use fsic_controller::fmi3_exports::*;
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

/// The reference, the measurement, the outputs read and the retunes of step `k`: the same
/// workload through both versions.
fn reference(k: u32) -> f64 {
    0.5 * (2.0 * std::f64::consts::PI * 0.7 * f64::from(k) * 1e-3).sin()
}

/// The tunes of `Kp`, `tau_l` and `feedforward` at step `k`, when it retunes.
fn retune(k: u32) -> Option<([f64; 2], bool)> {
    (k % 250 == 100).then(|| {
        let kp = 3.0 + f64::from(k % 7) * 0.1;
        let tau_l = 1.0 / (2.0 * std::f64::consts::PI * (0.6 + f64::from(k % 3) * 0.05));
        ([kp, tau_l], k % 500 != 100)
    })
}

const STEPS: u32 = 2000;
const H: f64 = 1e-3;

fn inputs() -> [u32; 2] {
    [vr::THETA_REF.get(), vr::THETA.get()]
}

fn outputs() -> [u32; 6] {
    [
        vr::TAU.get(),
        vr::D_HAT.get(),
        vr::OMEGA_HAT.get(),
        vr::ERROR.get(),
        vr::U_FB.get(),
        vr::U_FF.get(),
    ]
}

/// The workload through FMI 2.0; `counting` brackets the stepping loop.
fn fmi2_loop(counting: &dyn Fn(bool)) -> [f64; 6] {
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
        let (inputs, outputs) = (inputs(), outputs());
        let mut out = [0.0; 6];
        let mut sat = [0];
        let mut theta = 0.0;
        counting(true);
        for k in 0..STEPS {
            let r = reference(k);
            assert_eq!(
                fmi2SetReal(c, inputs.as_ptr(), 2, [r, theta].as_ptr()),
                Status::Ok
            );
            assert_eq!(fmi2DoStep(c, f64::from(k) * H, H, 1), Status::Ok);
            assert_eq!(
                fmi2GetReal(c, outputs.as_ptr(), 6, out.as_mut_ptr()),
                Status::Ok
            );
            let s = [vr::SATURATED.get()];
            assert_eq!(
                fmi2GetBoolean(c, s.as_ptr(), 1, sat.as_mut_ptr()),
                Status::Ok
            );
            theta += 0.9 * (r - theta) * 0.05;
            if let Some((reals, ff)) = retune(k) {
                let vrs = [pvr("Kp"), pvr("tau_l")];
                assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 2, reals.as_ptr()), Status::Ok);
                let f = [pvr("feedforward")];
                assert_eq!(
                    fmi2SetBoolean(c, f.as_ptr(), 1, [i32::from(ff)].as_ptr()),
                    Status::Ok
                );
            }
        }
        counting(false);
        fmi2FreeInstance(c);
        out
    }
}

/// The same workload through FMI 3.0, with the out-arguments of fmi3DoStep.
fn fmi3_loop(counting: &dyn Fn(bool)) -> [f64; 6] {
    let token = CString::new(
        fmi_export::fmi3::describe::<FsicControllerFmu>(None)
            .unwrap()
            .instantiation_token,
    )
    .unwrap();
    // SAFETY: valid strings, no logger; `c` is used only while alive.
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"ctl".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0),
            Status3::Ok
        );
        assert_eq!(fmi3ExitInitializationMode(c), Status3::Ok);
        let (inputs, outputs) = (inputs(), outputs());
        let mut out = [0.0; 6];
        let mut sat = [0u8];
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let mut theta = 0.0;
        counting(true);
        for k in 0..STEPS {
            let r = reference(k);
            let set = fmi3SetFloat64(c, inputs.as_ptr(), 2, [r, theta].as_ptr(), 2);
            assert_eq!(set, Status3::Ok);
            let t = f64::from(k) * H;
            let step = fmi3DoStep(
                c,
                t,
                H,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert_eq!(step, Status3::Ok);
            assert_eq!(
                fmi3GetFloat64(c, outputs.as_ptr(), 6, out.as_mut_ptr(), 6),
                Status3::Ok
            );
            let s = [vr::SATURATED.get()];
            assert_eq!(
                fmi3GetBoolean(c, s.as_ptr(), 1, sat.as_mut_ptr(), 1),
                Status3::Ok
            );
            theta += 0.9 * (r - theta) * 0.05;
            if let Some((reals, ff)) = retune(k) {
                let vrs = [pvr("Kp"), pvr("tau_l")];
                assert_eq!(
                    fmi3SetFloat64(c, vrs.as_ptr(), 2, reals.as_ptr(), 2),
                    Status3::Ok
                );
                let f = [pvr("feedforward")];
                assert_eq!(
                    fmi3SetBoolean(c, f.as_ptr(), 1, [u8::from(ff)].as_ptr(), 1),
                    Status3::Ok
                );
            }
        }
        counting(false);
        fmi3FreeInstance(c);
        out
    }
}

#[test]
fn step_get_and_set_allocate_nothing() {
    let counting = |on: bool| COUNTING.store(on, Ordering::SeqCst);
    let two = fmi2_loop(&counting);
    assert_eq!(
        ALLOCATIONS.load(Ordering::SeqCst),
        0,
        "the FMI 2.0 real-time paths allocated"
    );
    let three = fmi3_loop(&counting);
    assert_eq!(
        ALLOCATIONS.load(Ordering::SeqCst),
        0,
        "the FMI 3.0 real-time paths allocated"
    );
    assert!(two.iter().all(|x| x.is_finite()));
    assert_eq!(
        two.map(f64::to_bits),
        three.map(f64::to_bits),
        "the same workload, the same bits"
    );
    // The counter sees allocations made in this test binary.
    COUNTING.store(true, Ordering::SeqCst);
    drop(std::hint::black_box(Box::new(1u64)));
    COUNTING.store(false, Ordering::SeqCst);
    assert!(
        ALLOCATIONS.load(Ordering::SeqCst) > 0,
        "the counting allocator is not active"
    );
}
