//! The plant's FMI behaviour through its exported C functions, in process: a state that stops
//! being finite gives fmi2Discard with LastSuccessfulTime and Terminated = true; a step that
//! would need more than 10^7 substeps is refused and changes nothing; a non-physical
//! parameter is a model error at fmi2ExitInitializationMode; all parameters are fixed.

use std::ffi::CString;
use std::ptr::null;

use fmi_export::fmi2::types::*;
use joint_plant::fmi2_exports::*;
use joint_plant::fmu::vr;
use joint_plant::JointPlantFmu;

/// The value reference of a parameter, by its FMI name.
fn pvr(name: &str) -> u32 {
    fmi_export::variable::value_reference(&joint_plant::fmu::VARIABLES, name).expect("declared")
}

/// An instance in initialisation mode with the given Real and Integer parameters set.
fn instance(reals: &[(u32, f64)], ints: &[(u32, i32)]) -> Fmi2Component {
    let guid = CString::new(
        fmi_export::fmi2::describe::<JointPlantFmu>(None)
            .unwrap()
            .guid,
    )
    .unwrap();
    // SAFETY: valid strings and callbacks; arrays of the lengths passed.
    unsafe {
        let c = fmi2Instantiate(
            c"plant".as_ptr(),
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
        for (r, x) in ints {
            assert_eq!(fmi2SetInteger(c, r, 1, x), Status::Ok);
        }
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        c
    }
}

#[test]
fn a_state_that_stops_being_finite_is_discarded_and_terminated() {
    let c = instance(&[(pvr("J"), 1e-300)], &[]);
    // SAFETY: `c` is a live instance; out-pointers are valid.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(
            fmi2SetReal(c, [vr::TAU.get()].as_ptr(), 1, [1.0].as_ptr()),
            Status::Ok
        );
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), Status::Ok);
        assert_eq!(
            fmi2SetReal(c, [vr::TAU.get()].as_ptr(), 1, [1e300].as_ptr()),
            Status::Ok
        );
        assert_eq!(fmi2DoStep(c, 1e-3, 1.0, 1), Status::Discard);
        let mut t = -1.0;
        assert_eq!(
            fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t),
            Status::Ok
        );
        assert_eq!(t, 1e-3, "the plant stays at the last finite state");
        let mut terminated = 0;
        assert_eq!(
            fmi2GetBooleanStatus(c, FMI2_TERMINATED, &mut terminated),
            Status::Ok
        );
        assert_eq!(terminated, FMI2_TRUE);
        let mut theta = [f64::NAN];
        assert_eq!(
            fmi2GetReal(c, [vr::THETA.get()].as_ptr(), 1, theta.as_mut_ptr()),
            Status::Ok
        );
        assert!(
            theta[0].is_finite(),
            "outputs stay at the last good substep"
        );
        assert_eq!(
            fmi2DoStep(c, 1e-3, 1e-3, 1),
            Status::Error,
            "stepFailed takes no step"
        );
        assert_eq!(fmi2Terminate(c), Status::Ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn too_many_substeps_are_refused_without_change() {
    // The fixed-step RK4 (integrator = 0) at h_max = 10 ns.
    let c = instance(
        &[(pvr("h_max"), 1e-8)],
        &[(pvr("model"), 1), (pvr("integrator"), 0)],
    );
    // SAFETY: `c` is a live instance; out-pointers are valid.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(
            fmi2SetReal(c, [vr::TAU.get()].as_ptr(), 1, [0.5].as_ptr()),
            Status::Ok
        );
        // 1 s / 1e-8 s = 1e8 substeps > 1e7.
        assert_eq!(fmi2DoStep(c, 0.0, 1.0, 1), Status::Error);
        let mut status = -1;
        assert_eq!(
            fmi2GetStatus(c, FMI2_DO_STEP_STATUS, &mut status),
            Status::Ok
        );
        assert_eq!(
            status,
            Status::Ok as i32,
            "the refused step left the last status"
        );
        // The instance is still usable: a short step goes through.
        assert_eq!(fmi2DoStep(c, 0.0, 1e-4, 1), Status::Ok);
        let mut theta = [0.0];
        assert_eq!(
            fmi2GetReal(c, [vr::OMEGA.get()].as_ptr(), 1, theta.as_mut_ptr()),
            Status::Ok
        );
        assert!(theta[0] > 0.0, "the motor started to turn");
        fmi2FreeInstance(c);
    }
}

#[test]
fn non_physical_parameters_are_model_errors_at_exit_initialization() {
    // Values on a strict bound (FMI min/max are inclusive, so fmi2SetReal takes them) and
    // combinations too stiff to integrate are refused when the plant is built.
    for (reals, ints) in [
        (vec![(pvr("J"), 0.0)], vec![]),
        (vec![(pvr("J_m"), 0.0)], vec![(pvr("model"), 1)]),
        (vec![(pvr("droop"), 1.0 / 3.0)], vec![(pvr("model"), 1)]),
        (
            vec![(pvr("k_belt"), 1e300), (pvr("J_m"), 1e-300)],
            vec![(pvr("model"), 1)],
        ),
    ] {
        let c = instance(&reals, &ints);
        // SAFETY: `c` is a live instance.
        unsafe {
            assert_eq!(
                fmi2ExitInitializationMode(c),
                Status::Error,
                "{reals:?} {ints:?}"
            );
            assert_eq!(
                fmi2DoStep(c, 0.0, 1e-3, 1),
                Status::Error,
                "error state takes no step"
            );
            assert_eq!(
                fmi2Terminate(c),
                Status::Error,
                "fmi2Terminate is illegal in error"
            );
            assert_eq!(fmi2Reset(c), Status::Ok, "reset recovers");
            fmi2FreeInstance(c);
        }
    }
}

/// Values outside the declared min/max are refused by the Set call itself, and store nothing.
#[test]
fn values_outside_min_max_are_refused_when_set() {
    let c = instance(&[], &[]);
    // SAFETY: `c` is a live instance; arrays of length 1.
    unsafe {
        for (r, x) in [(pvr("B"), -0.1), (pvr("J_m"), -1.0), (pvr("droop"), 0.34)] {
            assert_eq!(fmi2SetReal(c, [r].as_ptr(), 1, [x].as_ptr()), Status::Error);
        }
        for (r, x) in [(pvr("counts"), -1), (pvr("model"), 2), (pvr("model"), -1)] {
            assert_eq!(
                fmi2SetInteger(c, [r].as_ptr(), 1, [x].as_ptr()),
                Status::Error
            );
        }
        assert_eq!(
            fmi2ExitInitializationMode(c),
            Status::Ok,
            "nothing was stored"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn every_plant_parameter_is_fixed() {
    let c = instance(&[], &[]);
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        for r in [
            pvr("J"),
            pvr("B"),
            pvr("theta0"),
            pvr("k_belt"),
            pvr("h_max"),
            pvr("tol"),
        ] {
            assert_eq!(
                fmi2SetReal(c, [r].as_ptr(), 1, [1.0].as_ptr()),
                Status::Error
            );
        }
        for r in [pvr("model"), pvr("integrator")] {
            assert_eq!(
                fmi2SetInteger(c, [r].as_ptr(), 1, [1].as_ptr()),
                Status::Error
            );
        }
        assert_eq!(
            fmi2SetReal(c, [vr::TAU_EXT.get()].as_ptr(), 1, [0.1].as_ptr()),
            Status::Ok
        );
        fmi2FreeInstance(c);
    }
}

/// Inside initialisation mode the outputs are computed from the current start values, as the
/// InitialUnknowns declare: an engine that copies outputs only there starts the controller
/// from the right angle. With the encoder, `theta` is `theta0` quantised to 2 pi/counts.
#[test]
fn outputs_in_initialisation_mode_follow_theta0() {
    let get = |c: Fmi2Component, r: u32| {
        let mut x = [f64::NAN];
        // SAFETY: `c` is a live instance; arrays of length 1.
        assert_eq!(
            unsafe { fmi2GetReal(c, [r].as_ptr(), 1, x.as_mut_ptr()) },
            Status::Ok
        );
        x[0]
    };
    for (model, counts) in [(0, 0), (1, 0), (1, 1000)] {
        let c = instance(
            &[(pvr("theta0"), 0.05), (pvr("omega0"), 0.25)],
            &[(pvr("model"), model), (pvr("counts"), counts)],
        );
        let quantum = 2.0 * std::f64::consts::PI / 1000.0;
        let theta = if counts == 0 {
            0.05
        } else {
            (0.05 / quantum).round() * quantum
        };
        let (th, omega) = (get(c, vr::THETA.get()), get(c, vr::OMEGA.get()));
        assert!(
            (th - theta).abs() < 1e-15,
            "model {model}, counts {counts}: {th}"
        );
        assert_eq!(omega, 0.25, "model {model}");
        assert_eq!(get(c, vr::THETA_LINK.get()), 0.05, "model {model}");
        // A Set inside initialisation mode is seen by the next Get.
        // SAFETY: `c` is a live instance; arrays of length 1.
        unsafe {
            assert_eq!(
                fmi2SetReal(c, [pvr("theta0")].as_ptr(), 1, [-0.02].as_ptr()),
                Status::Ok
            );
        }
        assert!((get(c, vr::THETA_LINK.get()) + 0.02).abs() < 1e-15);
        // SAFETY: `c` is a live instance.
        unsafe {
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            fmi2FreeInstance(c);
        }
    }
}
