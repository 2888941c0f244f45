//! The controller's FMI behaviour through its exported C functions, in process: the step must
//! be a whole multiple of Ts (`tests/steps.rs` checks what such a step does), tau is 0 before the
//! first step and holds the new command after it, bad parameters
//! are refused at fmi2ExitInitializationMode (model error) or at fmi2SetReal when tuning (usage
//! error, nothing stored), and q_mode and Ts are fixed.

use std::ffi::CString;
use std::ptr::null;

use fmi_export::fmi2::types::*;
use fsic_controller::fmi2_exports::*;
use fsic_controller::fmu::vr;
use fsic_controller::FsicControllerFmu;

/// The value reference of a parameter, by its FMI name.
fn pvr(name: &str) -> u32 {
    fmi_export::variable::value_reference(&fsic_controller::fmu::VARIABLES, name).expect("declared")
}

fn instance(reals: &[(u32, f64)]) -> Fmi2Component {
    let guid = CString::new(
        fmi_export::fmi2::describe::<FsicControllerFmu>(None)
            .unwrap()
            .guid,
    )
    .unwrap();
    // SAFETY: valid strings and callbacks; arrays of the lengths passed.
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
fn tau_is_zero_before_the_first_step_and_the_step_must_be_a_multiple_of_ts() {
    let c = instance(&[]);
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(real(c, vr::TAU.get()), 0.0);
        assert_eq!(
            fmi2SetReal(c, [vr::THETA_REF.get()].as_ptr(), 1, [0.01].as_ptr()),
            Status::Ok
        );
        for h in [1.5e-3, 0.5e-3, 1e-3 * (1.0 + 1e-8), 2e-3 * (1.0 + 1e-8)] {
            assert_eq!(fmi2DoStep(c, 0.0, h, 1), Status::Error, "h = {h}");
        }
        assert_eq!(
            real(c, vr::TAU.get()),
            0.0,
            "a refused step changed nothing"
        );
        // Within 1e-9 relative of Ts is accepted (fmpy's t_{k+1} - t_k).
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3 * (1.0 + 1e-12), 1), Status::Ok);
        // Bumpless first tick: e_{-1} = e_0, so u_fb = Kp e exactly; u_ff from its steady state.
        assert_eq!(real(c, vr::U_FB.get()), 3.0 * 0.01);
        assert_eq!(real(c, vr::ERROR.get()), 0.01);
        assert!(real(c, vr::TAU.get()) != 0.0, "tau holds the new command");
        fmi2FreeInstance(c);
    }
}

#[test]
fn bad_parameters_are_model_errors_at_exit_initialization() {
    // A value on a strict bound (FMI min/max are inclusive, so fmi2SetReal takes it) is
    // refused when the model is built.
    for (r, x) in [
        (pvr("Ts"), 0.0),
        (pvr("Jn"), 0.0),
        (pvr("tau_q"), 0.0),
        (pvr("tau_f"), 0.0),
    ] {
        let c = instance(&[(r, x)]);
        // SAFETY: `c` is a live instance.
        unsafe {
            assert_eq!(fmi2ExitInitializationMode(c), Status::Error, "vr {r} = {x}");
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), Status::Error);
            fmi2FreeInstance(c);
        }
    }
    // A value below the declared min is refused by fmi2SetReal itself, and stores nothing.
    for (r, x) in [
        (pvr("Ts"), -1e-3),
        (pvr("tau_l"), -0.2),
        (pvr("tau_v"), -1e-3),
    ] {
        let c = instance(&[]);
        // SAFETY: `c` is a live instance; arrays of length 1.
        unsafe {
            let before = real(c, r);
            assert_eq!(fmi2SetReal(c, [r].as_ptr(), 1, [x].as_ptr()), Status::Error);
            assert_eq!(real(c, r), before, "vr {r}: nothing stored");
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            fmi2FreeInstance(c);
        }
    }
    // tau_v = 0 means "no velocity low-pass" and is valid.
    let c = instance(&[(pvr("tau_v"), 0.0)]);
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
        let tau_q = real(c, pvr("tau_q"));
        for bad in [-0.05, 0.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                fmi2SetReal(c, [pvr("tau_q")].as_ptr(), 1, [bad].as_ptr()),
                Status::Error,
                "tau_q = {bad}"
            );
            assert_eq!(real(c, pvr("tau_q")), tau_q, "nothing stored");
        }
        // A valid change next to an invalid one in the same call stores neither.
        assert_eq!(
            fmi2SetReal(
                c,
                [pvr("Kp"), pvr("tau_v")].as_ptr(),
                2,
                [5.0, -1.0].as_ptr()
            ),
            Status::Error
        );
        assert_eq!(real(c, pvr("Kp")), 3.0);
        assert_eq!(
            fmi2SetReal(c, [pvr("Kp")].as_ptr(), 1, [5.0].as_ptr()),
            Status::Ok
        );
        assert_eq!(real(c, pvr("Kp")), 5.0);
        assert_eq!(
            fmi2SetReal(c, [pvr("Ts")].as_ptr(), 1, [2e-3].as_ptr()),
            Status::Error,
            "Ts is fixed"
        );
        assert_eq!(
            fmi2SetInteger(c, [pvr("q_mode")].as_ptr(), 1, [1].as_ptr()),
            Status::Error,
            "q_mode is fixed"
        );
        assert_eq!(
            fmi2SetReal(c, [vr::TAU.get()].as_ptr(), 1, [1.0].as_ptr()),
            Status::Error,
            "outputs are never set"
        );
        // The instance is still stepping normally.
        assert_eq!(fmi2DoStep(c, 1e-3, 1e-3, 1), Status::Ok);
        fmi2FreeInstance(c);
    }
}
