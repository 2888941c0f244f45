//! The plant's FMI behaviour through its exported C functions, in process: a state that stops
//! being finite gives fmi2Discard with LastSuccessfulTime and Terminated = true; a step that
//! would need more than 10^7 substeps is refused and changes nothing; a non-physical
//! parameter is a model error at fmi2ExitInitializationMode; all parameters are fixed.

use std::ffi::CString;
use std::ptr::null;

use fmi2::types::*;
use joint_plant::fmi2_exports::*;
use joint_plant::fmu::vr;
use joint_plant::JointPlantFmu;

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

/// An instance in initialisation mode with the given Real and Integer parameters set.
fn instance(reals: &[(u32, f64)], ints: &[(u32, i32)]) -> Fmi2Component {
    let guid = CString::new(fmi2::describe::<JointPlantFmu>(None).unwrap().guid).unwrap();
    // SAFETY: valid strings and callbacks; arrays of the lengths passed.
    unsafe {
        let c = fmi2Instantiate(
            c"plant".as_ptr(),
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
    let c = instance(&[(vr::J, 1e-300)], &[]);
    // SAFETY: `c` is a live instance; out-pointers are valid.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(
            fmi2SetReal(c, [vr::TAU].as_ptr(), 1, [1.0].as_ptr()),
            Status::Ok
        );
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), Status::Ok);
        assert_eq!(
            fmi2SetReal(c, [vr::TAU].as_ptr(), 1, [1e300].as_ptr()),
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
            fmi2GetReal(c, [vr::THETA].as_ptr(), 1, theta.as_mut_ptr()),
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
    let c = instance(&[(vr::H_MAX, 1e-8)], &[(vr::MODEL, 1)]);
    // SAFETY: `c` is a live instance; out-pointers are valid.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(
            fmi2SetReal(c, [vr::TAU].as_ptr(), 1, [0.5].as_ptr()),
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
            fmi2GetReal(c, [vr::OMEGA].as_ptr(), 1, theta.as_mut_ptr()),
            Status::Ok
        );
        assert!(theta[0] > 0.0, "the motor started to turn");
        fmi2FreeInstance(c);
    }
}

#[test]
fn non_physical_parameters_are_model_errors_at_exit_initialization() {
    for (reals, ints) in [
        (vec![(vr::J, 0.0)], vec![]),
        (vec![(vr::B, -0.1)], vec![]),
        (vec![(vr::J_M, -1.0)], vec![(vr::MODEL, 1)]),
        (vec![(vr::DROOP, 0.34)], vec![(vr::MODEL, 1)]),
        (vec![], vec![(vr::COUNTS, -1), (vr::MODEL, 1)]),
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

#[test]
fn every_plant_parameter_is_fixed() {
    let c = instance(&[], &[]);
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        for r in [vr::J, vr::B, vr::THETA0, vr::K_BELT, vr::H_MAX] {
            assert_eq!(
                fmi2SetReal(c, [r].as_ptr(), 1, [1.0].as_ptr()),
                Status::Error
            );
        }
        assert_eq!(
            fmi2SetInteger(c, [vr::MODEL].as_ptr(), 1, [1].as_ptr()),
            Status::Error
        );
        assert_eq!(
            fmi2SetReal(c, [vr::TAU_EXT].as_ptr(), 1, [0.1].as_ptr()),
            Status::Ok
        );
        fmi2FreeInstance(c);
    }
}
