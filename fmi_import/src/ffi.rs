//! The C side of FMI 2.0 co-simulation as seen by an importer: the types of
//! `fmi2TypesPlatform.h` and the callback struct (re-exported from `fmi2_types`), the C
//! logger shim, and the table of the 34 common and co-simulation functions resolved from the
//! binary.
//!
//! Which functions must be there. The standard asks every FMU to export all of them, and
//! fmpy binds every one. A third-party FMU that omits one tied to a capability it does not
//! claim still runs under this importer, which never calls such a function, so those are
//! optional here: missing, they give a warning (or an error when the model description claims
//! the capability). The other 24 are required, and every missing one is named in one error.
//!
//! | optional function | needed when the model description claims |
//! |---|---|
//! | fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate | canGetAndSetFMUstate |
//! | fmi2SerializedFMUstateSize, fmi2SerializeFMUstate, fmi2DeSerializeFMUstate | canSerializeFMUstate |
//! | fmi2GetDirectionalDerivative | providesDirectionalDerivative |
//! | fmi2SetRealInputDerivatives | canInterpolateInputs |
//! | fmi2GetRealOutputDerivatives | maxOutputDerivativeOrder > 0 |
//! | fmi2CancelStep | canRunAsynchronuously |

use std::ffi::{c_char, c_int, c_void};

use libloading::Library;
use model_description::CoSimulation;

// The C types of the FMI 2.0 headers are defined once for the workspace, in `fmi2_types`
// (shared with the export layer). A status returned by the FMU is a plain `c_int` in every
// signature below and is decoded with `Status::from_c`, so an out-of-range value is no UB.
pub use fmi2_types::{
    CallbackFunctions, CallbackLogger, Fmi2Boolean, Fmi2Component, Fmi2FmuState, Fmi2StatusC,
    Fmi2StatusKind, FMI2_CO_SIMULATION, FMI2_DO_STEP_STATUS, FMI2_FALSE, FMI2_LAST_SUCCESSFUL_TIME,
    FMI2_PENDING_STATUS, FMI2_TERMINATED, FMI2_TRUE,
};

/// The dispatcher the C logger shim calls with the formatted message and the
/// `componentEnvironment` the FMU passed (see [`super::log`]).
pub type LogDispatchFn = unsafe extern "C" fn(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
);

extern "C" {
    /// The variadic logger of `logger_shim.c`: formats, then calls the installed dispatcher.
    pub fn fmi_import_fmi2_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: Fmi2StatusC,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    /// A variadic logger that drops every message.
    pub fn fmi_import_fmi2_silent_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: Fmi2StatusC,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    /// Installs the dispatcher of [`fmi_import_fmi2_logger`].
    pub fn fmi_import_set_log_dispatch(dispatch: Option<LogDispatchFn>);
    pub fn fmi_import_fmi2_allocate_memory(count: usize, size: usize) -> *mut c_void;
    pub fn fmi_import_fmi2_free_memory(pointer: *mut c_void);
}

/// Callbacks whose logger drops every message: for callers (tests, benches) that must pass a
/// logger to fmi2Instantiate and want no log.
pub fn silent_callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(fmi_import_fmi2_silent_logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

macro_rules! function_table {
    (
        required { $($rname:ident : $rsym:literal : fn($($rarg:ty),*) $(-> $rret:ty)?;)* }
        optional { $($oname:ident : $osym:literal : $claim:literal : fn($($oarg:ty),*) $(-> $oret:ty)?;)* }
    ) => {
        /// The fmi2 functions of one binary. Optional ones are `None` when not exported.
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(pub $rname: unsafe extern "C" fn($($rarg),*) $(-> $rret)?,)*
            $(pub $oname: Option<unsafe extern "C" fn($($oarg),*) $(-> $oret)?>,)*
        }

        /// Every function name, required first, in the standard's order within each group.
        pub const ALL_FUNCTIONS: &[&str] = &[$($rsym,)* $($osym,)*];

        /// The names of the required functions.
        pub const REQUIRED_FUNCTIONS: &[&str] = &[$($rsym,)*];

        /// Optional functions with the capability that makes each necessary.
        pub const OPTIONAL_FUNCTIONS: &[(&str, &str)] = &[$(($osym, $claim),)*];

        /// What resolving the table found.
        pub struct Resolution {
            pub functions: Option<Functions>,
            /// Required functions not exported.
            pub missing_required: Vec<&'static str>,
            /// Optional functions not exported, with their capability.
            pub missing_optional: Vec<(&'static str, &'static str)>,
        }

        impl Functions {
            /// Looks up every function in `library`.
            ///
            /// # Safety
            /// `library` must be an FMI 2.0 binary, so that each exported symbol of these
            /// names has the signature of the standard's header.
            pub unsafe fn resolve(library: &Library) -> Resolution {
                let mut missing_required = Vec::new();
                let mut missing_optional = Vec::new();
                $(
                    // SAFETY: the caller guarantees the symbol has this signature.
                    let $rname = unsafe {
                        library
                            .get::<unsafe extern "C" fn($($rarg),*) $(-> $rret)?>($rsym)
                            .map(|s| *s)
                            .ok()
                    };
                    if $rname.is_none() {
                        missing_required.push($rsym);
                    }
                )*
                $(
                    // SAFETY: as above.
                    let $oname = unsafe {
                        library
                            .get::<unsafe extern "C" fn($($oarg),*) $(-> $oret)?>($osym)
                            .map(|s| *s)
                            .ok()
                    };
                    if $oname.is_none() {
                        missing_optional.push(($osym, $claim));
                    }
                )*
                let functions = (|| {
                    Some(Functions {
                        $($rname: $rname?,)*
                        $($oname,)*
                    })
                })();
                Resolution { functions, missing_required, missing_optional }
            }
        }
    };
}

function_table! {
    required {
        get_types_platform: "fmi2GetTypesPlatform": fn() -> *const c_char;
        get_version: "fmi2GetVersion": fn() -> *const c_char;
        set_debug_logging: "fmi2SetDebugLogging":
            fn(Fmi2Component, Fmi2Boolean, usize, *const *const c_char) -> Fmi2StatusC;
        instantiate: "fmi2Instantiate": fn(
            *const c_char, c_int, *const c_char, *const c_char,
            *const CallbackFunctions, Fmi2Boolean, Fmi2Boolean
        ) -> Fmi2Component;
        free_instance: "fmi2FreeInstance": fn(Fmi2Component);
        setup_experiment: "fmi2SetupExperiment":
            fn(Fmi2Component, Fmi2Boolean, f64, f64, Fmi2Boolean, f64) -> Fmi2StatusC;
        enter_initialization_mode: "fmi2EnterInitializationMode":
            fn(Fmi2Component) -> Fmi2StatusC;
        exit_initialization_mode: "fmi2ExitInitializationMode":
            fn(Fmi2Component) -> Fmi2StatusC;
        terminate: "fmi2Terminate": fn(Fmi2Component) -> Fmi2StatusC;
        reset: "fmi2Reset": fn(Fmi2Component) -> Fmi2StatusC;
        get_real: "fmi2GetReal":
            fn(Fmi2Component, *const u32, usize, *mut f64) -> Fmi2StatusC;
        get_integer: "fmi2GetInteger":
            fn(Fmi2Component, *const u32, usize, *mut c_int) -> Fmi2StatusC;
        get_boolean: "fmi2GetBoolean":
            fn(Fmi2Component, *const u32, usize, *mut Fmi2Boolean) -> Fmi2StatusC;
        get_string: "fmi2GetString":
            fn(Fmi2Component, *const u32, usize, *mut *const c_char) -> Fmi2StatusC;
        set_real: "fmi2SetReal":
            fn(Fmi2Component, *const u32, usize, *const f64) -> Fmi2StatusC;
        set_integer: "fmi2SetInteger":
            fn(Fmi2Component, *const u32, usize, *const c_int) -> Fmi2StatusC;
        set_boolean: "fmi2SetBoolean":
            fn(Fmi2Component, *const u32, usize, *const Fmi2Boolean) -> Fmi2StatusC;
        set_string: "fmi2SetString":
            fn(Fmi2Component, *const u32, usize, *const *const c_char) -> Fmi2StatusC;
        do_step: "fmi2DoStep": fn(Fmi2Component, f64, f64, Fmi2Boolean) -> Fmi2StatusC;
        get_status: "fmi2GetStatus":
            fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2StatusC) -> Fmi2StatusC;
        get_real_status: "fmi2GetRealStatus":
            fn(Fmi2Component, Fmi2StatusKind, *mut f64) -> Fmi2StatusC;
        get_integer_status: "fmi2GetIntegerStatus":
            fn(Fmi2Component, Fmi2StatusKind, *mut c_int) -> Fmi2StatusC;
        get_boolean_status: "fmi2GetBooleanStatus":
            fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Boolean) -> Fmi2StatusC;
        get_string_status: "fmi2GetStringStatus":
            fn(Fmi2Component, Fmi2StatusKind, *mut *const c_char) -> Fmi2StatusC;
    }
    optional {
        get_fmu_state: "fmi2GetFMUstate": "canGetAndSetFMUstate":
            fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2StatusC;
        set_fmu_state: "fmi2SetFMUstate": "canGetAndSetFMUstate":
            fn(Fmi2Component, Fmi2FmuState) -> Fmi2StatusC;
        free_fmu_state: "fmi2FreeFMUstate": "canGetAndSetFMUstate":
            fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2StatusC;
        serialized_fmu_state_size: "fmi2SerializedFMUstateSize": "canSerializeFMUstate":
            fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2StatusC;
        serialize_fmu_state: "fmi2SerializeFMUstate": "canSerializeFMUstate":
            fn(Fmi2Component, Fmi2FmuState, *mut u8, usize) -> Fmi2StatusC;
        deserialize_fmu_state: "fmi2DeSerializeFMUstate": "canSerializeFMUstate":
            fn(Fmi2Component, *const u8, usize, *mut Fmi2FmuState) -> Fmi2StatusC;
        get_directional_derivative: "fmi2GetDirectionalDerivative":
            "providesDirectionalDerivative":
            fn(Fmi2Component, *const u32, usize, *const u32, usize, *const f64, *mut f64)
                -> Fmi2StatusC;
        set_real_input_derivatives: "fmi2SetRealInputDerivatives": "canInterpolateInputs":
            fn(Fmi2Component, *const u32, usize, *const c_int, *const f64) -> Fmi2StatusC;
        get_real_output_derivatives: "fmi2GetRealOutputDerivatives":
            "maxOutputDerivativeOrder > 0":
            fn(Fmi2Component, *const u32, usize, *const c_int, *mut f64) -> Fmi2StatusC;
        cancel_step: "fmi2CancelStep": "canRunAsynchronuously": fn(Fmi2Component) -> Fmi2StatusC;
    }
}

/// Whether the model description claims the capability that makes an optional function
/// necessary.
pub fn capability_claimed(cs: &CoSimulation, capability: &str) -> bool {
    match capability {
        "canGetAndSetFMUstate" => cs.can_get_and_set_fmu_state,
        "canSerializeFMUstate" => cs.can_serialize_fmu_state,
        "providesDirectionalDerivative" => cs.provides_directional_derivative,
        "canInterpolateInputs" => cs.can_interpolate_inputs,
        "maxOutputDerivativeOrder > 0" => cs.max_output_derivative_order > 0,
        "canRunAsynchronuously" => cs.can_run_asynchronuously,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_the_34_functions_once_each() {
        assert_eq!(ALL_FUNCTIONS.len(), 34);
        assert_eq!(REQUIRED_FUNCTIONS.len(), 24);
        let mut names = ALL_FUNCTIONS.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 34);
        assert!(names.iter().all(|n| n.starts_with("fmi2")));
    }

    #[test]
    fn every_optional_capability_is_known() {
        let all = CoSimulation {
            model_identifier: "m".into(),
            can_interpolate_inputs: true,
            max_output_derivative_order: 1,
            can_run_asynchronuously: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: true,
            ..CoSimulation::default()
        };
        for (name, capability) in OPTIONAL_FUNCTIONS {
            assert!(capability_claimed(&all, capability), "{name}");
            assert!(!capability_claimed(&CoSimulation::default(), capability));
        }
    }
}
