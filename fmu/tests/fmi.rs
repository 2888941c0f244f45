//! The controller's FMI behaviour through its exported C functions, in process: the step must
//! equal Ts, tau is 0 before the first step and holds the new command after it, bad parameters
//! are refused at fmi2ExitInitializationMode (model error) or at fmi2SetReal when tuning (usage
//! error, nothing stored), and q_mode and Ts are fixed.

use std::ffi::CString;
use std::ptr::null;

use fmi2::types::*;
use fsic_controller::fmi2_exports::*;
use fsic_controller::fmu::vr;
use fsic_controller::FsicControllerFmu;

/// Callbacks whose logger (the harness's C shim, with no environment) drops every message:
/// fmi2Instantiate requires a logger.
fn quiet_callbacks() -> fmi2::types::CallbackFunctions {
    fmi2::types::CallbackFunctions {
        logger: Some(harness::loader::ffi::harness_fmi2_logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

fn instance(reals: &[(u32, f64)]) -> Fmi2Component {
    let guid = CString::new(fmi2::describe::<FsicControllerFmu>(None).unwrap().guid).unwrap();
    // SAFETY: valid strings and callbacks; arrays of the lengths passed.
    unsafe {
        let c = fmi2Instantiate(
            c"ctl".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            null(),
            &quiet_callbacks(),
            0,
            0,
        );
        assert!(!c.is_null());
        for (r, x) in reals {
            assert_eq!(fmi2SetReal(c, r, 1, x), Status::Ok);
        }
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        c
    }
}

/// fmi2GetReal of one variable.
///
/// # Safety
/// `c` must be a live instance.
unsafe fn real(c: Fmi2Component, r: u32) -> f64 {
    let mut x = [f64::NAN];
    // SAFETY: per the contract; arrays of length 1.
    assert_eq!(
        unsafe { fmi2GetReal(c, [r].as_ptr(), 1, x.as_mut_ptr()) },
        Status::Ok
    );
    x[0]
}

#[test]
fn tau_is_zero_before_the_first_step_and_the_step_must_equal_ts() {
    let c = instance(&[]);
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(real(c, vr::TAU), 0.0);
        assert_eq!(
            fmi2SetReal(c, [vr::THETA_REF].as_ptr(), 1, [0.01].as_ptr()),
            Status::Ok
        );
        for h in [2e-3, 0.5e-3, 1e-3 * (1.0 + 1e-8)] {
            assert_eq!(fmi2DoStep(c, 0.0, h, 1), Status::Error, "h = {h}");
        }
        assert_eq!(real(c, vr::TAU), 0.0, "a refused step changed nothing");
        // Within 1e-9 relative of Ts is accepted (fmpy's t_{k+1} - t_k).
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3 * (1.0 + 1e-12), 1), Status::Ok);
        // Bumpless first tick: e_{-1} = e_0, so u_fb = Kp e exactly; u_ff from its steady state.
        assert_eq!(real(c, vr::U_FB), 3.0 * 0.01);
        assert_eq!(real(c, vr::ERROR), 0.01);
        assert!(real(c, vr::TAU) != 0.0, "tau holds the new command");
        fmi2FreeInstance(c);
    }
}

#[test]
fn bad_parameters_are_model_errors_at_exit_initialization() {
    for (r, x) in [
        (vr::TS, 0.0),
        (vr::TS, -1e-3),
        (vr::JN, 0.0),
        (vr::TAU_Q, 0.0),
        (vr::TAU_L, -0.2),
        (vr::TAU_V, -1e-3),
        (vr::TAU_F, 0.0),
    ] {
        let c = instance(&[(r, x)]);
        // SAFETY: `c` is a live instance.
        unsafe {
            assert_eq!(fmi2ExitInitializationMode(c), Status::Error, "vr {r} = {x}");
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), Status::Error);
            fmi2FreeInstance(c);
        }
    }
    // tau_v = 0 means "no velocity low-pass" and is valid.
    let c = instance(&[(vr::TAU_V, 0.0)]);
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn tuning_checks_before_storing_and_fixed_parameters_stay_fixed() {
    let c = instance(&[]);
    // SAFETY: `c` is a live instance; arrays of the lengths passed.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), Status::Ok);
        let tau_q = real(c, vr::TAU_Q);
        for bad in [-0.05, 0.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                fmi2SetReal(c, [vr::TAU_Q].as_ptr(), 1, [bad].as_ptr()),
                Status::Error,
                "tau_q = {bad}"
            );
            assert_eq!(real(c, vr::TAU_Q), tau_q, "nothing stored");
        }
        // A valid change next to an invalid one in the same call stores neither.
        assert_eq!(
            fmi2SetReal(c, [vr::KP, vr::TAU_V].as_ptr(), 2, [5.0, -1.0].as_ptr()),
            Status::Error
        );
        assert_eq!(real(c, vr::KP), 3.0);
        assert_eq!(
            fmi2SetReal(c, [vr::KP].as_ptr(), 1, [5.0].as_ptr()),
            Status::Ok
        );
        assert_eq!(real(c, vr::KP), 5.0);
        assert_eq!(
            fmi2SetReal(c, [vr::TS].as_ptr(), 1, [2e-3].as_ptr()),
            Status::Error,
            "Ts is fixed"
        );
        assert_eq!(
            fmi2SetInteger(c, [vr::Q_MODE].as_ptr(), 1, [1].as_ptr()),
            Status::Error,
            "q_mode is fixed"
        );
        assert_eq!(
            fmi2SetReal(c, [vr::TAU].as_ptr(), 1, [1.0].as_ptr()),
            Status::Error,
            "outputs are never set"
        );
        // The instance is still stepping normally.
        assert_eq!(fmi2DoStep(c, 1e-3, 1e-3, 1), Status::Ok);
        fmi2FreeInstance(c);
    }
}
