//! The bodies of the FMI 2.0 functions, one per C function and with its C signature, so that
//! every forwarder [`export_fmi2!`](crate::export_fmi2) emits is the same one line: each turns
//! its C arguments into slices and strings, and runs the safe [`crate::Instance`] method
//! inside the panic boundary ([`guarded`]). The FMU-state functions are [`crate::c::state`]'s,
//! FreeInstance is [`crate::c::raw::free_instance`].
//!
//! Every function here returns `fmi2Status` (the core's [`crate::Status`] converted), except
//! fmi2Instantiate (NULL on failure) and the two platform strings.

use std::ffi::{c_char, c_int};

use super::types::{
    CallbackFunctions, Fmi2Boolean, Fmi2Component, Fmi2Real, Fmi2StatusKind, Fmi2String,
    Fmi2ValueReference, Status,
};
use super::value::ValueType;
use super::{Fmi2, Instance, InstantiateArgs, LogCallback, ModelGuid};
use crate::c::raw::{export_text, guarded, null_array, slice, slice_mut, string, Component};
use crate::describe::generation_time_now;
use crate::machine::Call;
use crate::surface::Surface;
use crate::{Category, Logger, Model};

/// The body of a function that returns `fmi2Status`, on the instance behind `c`.
///
/// # Safety
/// `c` a live instance (as [`crate::c::raw::instance_ptr`]).
unsafe fn status<M: Model>(
    c: Fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance<M>) -> crate::Status,
) -> Status {
    // SAFETY: forwarded contract.
    Status::from(unsafe { guarded::<M, Fmi2, crate::Status>(c, function, body) })
}

/// fmi2GetTypesPlatform.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate. `guid_cell` is the model's GUID, derived once per process (a `static`
/// emitted by [`export_fmi2!`](crate::export_fmi2)).
///
/// Refused with NULL (FMI 2.0, section 2.1.5): a NULL `functions` or `functions->logger`
/// (silently: there is nothing to log through), a NULL `instanceName` or one with no
/// character other than white space (logged), and everything [`Instance::instantiate`]
/// refuses (logged).
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated; `functions` NULL or a valid struct.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    guid_cell: &ModelGuid<M>,
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let make = || {
        if functions.is_null() {
            return None;
        }
        // SAFETY: a non-NULL `functions` points to a valid struct (contract); it is copied,
        // because the importer's struct is only guaranteed for the duration of this call.
        let callbacks = unsafe { functions.read() };
        let logger = LogCallback::from_callbacks(&callbacks)?;
        // SAFETY: per the contract of this function.
        let Some(name) = (unsafe { string(instance_name) }) else {
            Logger::new(Some(logger), "", false).log(
                crate::Status::Error,
                Category::StatusError,
                format_args!("fmi2Instantiate: instanceName is NULL; FMI 2.0 requires a name"),
            );
            return None;
        };
        // SAFETY: as above.
        let guid = unsafe { string(guid) };
        // SAFETY: as above.
        let resources = unsafe { string(resource_location) };
        let inst = Instance::<M>::instantiate(InstantiateArgs {
            instance_name: &name,
            fmu_type,
            guid: guid.as_deref(),
            expected_guid: guid_cell.get(),
            resource_location: resources.as_deref(),
            logger: Some(logger),
            visible: visible != 0,
            logging_on: logging_on != 0,
        })
        .ok()?;
        Some(Component::into_raw(inst))
    };
    crate::boundary::guard(make, |_| {}).unwrap_or(std::ptr::null_mut())
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// `c` a live instance; `categories` NULL or `n` valid strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Status {
    let f = Fmi2::NAMES.set_debug_logging;
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, f, |inst| {
            let Some(list) = slice(categories, n) else {
                return null_array(inst, f, "categories[]", n);
            };
            let names: Vec<String> = list
                .iter()
                .map(|p| string(*p).map(|s| s.into_owned()).unwrap_or_default())
                .collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            inst.set_debug_logging(on != 0, &refs)
        })
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, Fmi2::NAMES.setup_experiment, |inst| {
            inst.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start_time,
                (stop_time_defined != 0).then_some(stop_time),
            )
        })
    }
}

/// The functions whose only argument is the component, each a call of one instance method.
macro_rules! component_only {
    ($($(#[$doc:meta])* $name:ident => $method:ident;)+) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance.
        pub unsafe fn $name<M: Model>(c: Fmi2Component) -> Status {
            // SAFETY: forwarded contract.
            unsafe { status::<M>(c, Fmi2::NAMES.$name, |inst| inst.$method()) }
        }
    )+};
}

component_only! {
    /// fmi2EnterInitializationMode.
    enter_initialization_mode => enter_initialization_mode;
    /// fmi2ExitInitializationMode.
    exit_initialization_mode => exit_initialization_mode;
    /// fmi2Terminate.
    terminate => terminate;
    /// fmi2Reset.
    reset => reset;
}

/// The shared body of the functions that take `vr[]` and `value[]` of `nvr` elements: a NULL
/// array of non-zero length is refused (`vr[]` first), then `body` runs with the value
/// references.
///
/// # Safety
/// `c` a live instance; `vr` NULL or `nvr` valid elements.
unsafe fn with_arrays<M: Model, T>(
    c: Fmi2Component,
    function: &'static str,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const T,
    body: impl FnOnce(&mut Instance<M>, &[u32]) -> crate::Status,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, function, move |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return null_array(inst, function, "vr[]", nvr);
            };
            if nvr > 0 && value.is_null() {
                return null_array(inst, function, "value[]", nvr);
            }
            body(inst, vrs)
        })
    }
}

/// `fmi2Get{Real,Integer,Boolean}`: the get function of the value type `V` ([`super::value`]).
///
/// # Safety
/// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
pub unsafe fn get<M: Model, V: ValueType>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut V::C,
) -> Status {
    // SAFETY: forwarded contract; `value` is not NULL when `nvr > 0` (checked first).
    unsafe {
        with_arrays::<M, _>(c, V::GET, vr, nvr, value, move |inst, vrs| {
            inst.get::<V>(vrs, slice_mut(value, nvr).unwrap_or(&mut []))
        })
    }
}

/// `fmi2Set{Real,Integer,Boolean}`: the set function of the value type `V` ([`super::value`]).
///
/// # Safety
/// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
pub unsafe fn set<M: Model, V: ValueType>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const V::C,
) -> Status {
    // SAFETY: forwarded contract; `value` is not NULL when `nvr > 0` (checked first).
    unsafe {
        with_arrays::<M, _>(c, V::SET, vr, nvr, value, move |inst, vrs| {
            inst.set::<V>(vrs, slice(value, nvr).unwrap_or(&[]))
        })
    }
}

/// fmi2GetString (no String variables: any value reference is refused).
///
/// # Safety
/// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
pub unsafe fn get_string<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Status {
    const F: &str = "fmi2GetString";
    // SAFETY: forwarded contract.
    unsafe {
        with_arrays::<M, _>(c, F, vr, nvr, value, |inst, vrs| {
            inst.absent_type_access(F, Call::GetValues, vrs)
        })
    }
}

/// fmi2SetString (no String variables: any value reference is refused).
///
/// # Safety
/// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
pub unsafe fn set_string<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2String,
) -> Status {
    const F: &str = "fmi2SetString";
    // SAFETY: forwarded contract.
    unsafe {
        with_arrays::<M, _>(c, F, vr, nvr, value, |inst, vrs| {
            inst.absent_type_access(F, Call::SetValues, vrs)
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn do_step<M: Model>(
    c: Fmi2Component,
    t: f64,
    h: f64,
    _no_set_prior: Fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { status::<M>(c, Fmi2::NAMES.do_step, move |inst| inst.do_step(t, h)) }
}

/// The shared body of the status queries: check the out-pointer, ask, write the answer.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
unsafe fn status_query<M: Model, T>(
    c: Fmi2Component,
    function: &'static str,
    value: *mut T,
    query: impl FnOnce(&Instance<M>) -> Result<T, crate::Status>,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, function, |inst| {
            if value.is_null() {
                return null_array(inst, function, "value", 1);
            }
            match query(inst) {
                Ok(x) => {
                    // SAFETY: `value` is non-NULL and writable per the contract.
                    *value = x;
                    crate::Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// fmi2GetStatus.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
pub unsafe fn get_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut c_int,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status_query::<M, _>(c, "fmi2GetStatus", value, |i| {
            i.get_status(kind).map(|s| Status::from(s).to_c())
        })
    }
}

/// fmi2GetRealStatus.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
pub unsafe fn get_real_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Real,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { status_query::<M, _>(c, "fmi2GetRealStatus", value, |i| i.get_real_status(kind)) }
}

/// fmi2GetBooleanStatus.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
pub unsafe fn get_boolean_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status_query::<M, _>(c, "fmi2GetBooleanStatus", value, |i| {
            i.get_boolean_status(kind).map(Fmi2Boolean::from)
        })
    }
}

/// fmi2GetIntegerStatus.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn get_integer_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut c_int,
) -> Status {
    const F: &str = "fmi2GetIntegerStatus";
    // SAFETY: forwarded contract.
    unsafe { status::<M>(c, F, |inst| inst.other_status(F, kind)) }
}

/// fmi2GetStringStatus.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn get_string_status<M: Model>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    _value: *mut Fmi2String,
) -> Status {
    const F: &str = "fmi2GetStringStatus";
    // SAFETY: forwarded contract.
    unsafe { status::<M>(c, F, |inst| inst.other_status(F, kind)) }
}

/// The functions of capabilities the FMU does not claim: each refuses with the capability the
/// model description declares, whatever its other arguments.
macro_rules! unsupported {
    ($($(#[$doc:meta])* $name:ident($($arg:ident: $ty:ty),*) => $call:ident, $fname:literal,
        $capability:literal;)+) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance.
        pub unsafe fn $name<M: Model>(c: Fmi2Component, $(_: $ty),*) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                status::<M>(c, $fname, |inst| inst.unsupported($fname, Call::$call, $capability))
            }
        }
    )+};
}

unsupported! {
    /// fmi2GetDirectionalDerivative.
    get_directional_derivative(unknown: *const Fmi2ValueReference, n_unknown: usize,
        known: *const Fmi2ValueReference, n_known: usize, dv_known: *const Fmi2Real,
        dv_unknown: *mut Fmi2Real)
        => GetDirectionalDerivative, "fmi2GetDirectionalDerivative",
        "providesDirectionalDerivative=\"false\"";
    /// fmi2SetRealInputDerivatives.
    set_real_input_derivatives(vr: *const Fmi2ValueReference, nvr: usize, order: *const c_int,
        value: *const Fmi2Real)
        => SetRealInputDerivatives, "fmi2SetRealInputDerivatives",
        "canInterpolateInputs=\"false\"";
    /// fmi2GetRealOutputDerivatives.
    get_real_output_derivatives(vr: *const Fmi2ValueReference, nvr: usize, order: *const c_int,
        value: *mut Fmi2Real)
        => GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives",
        "maxOutputDerivativeOrder=\"0\"";
    /// fmi2CancelStep.
    cancel_step() => CancelStep, "fmi2CancelStep",
        "canRunAsynchronuously=\"false\" (steps never stay in progress)";
}

/// `fmi2rs_model_description`: the packager reads the XML out of the binary it ships. Writes
/// the NUL-terminated XML into `buf` when `len` is large enough and returns its length in
/// bytes (without the NUL); 0 if the description cannot be built.
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
pub unsafe fn model_description_export<M: Model>(buf: *mut c_char, len: usize) -> usize {
    let now = generation_time_now();
    let make = || super::describe::<M>(Some(&now)).ok().map(|md| md.to_xml());
    // SAFETY: forwarded contract.
    unsafe { export_text(make, buf, len) }
}

/// `fmi2rs_documentation`: `documentation/index.html`, as [`model_description_export`].
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
pub unsafe fn documentation_export<M: Model>(buf: *mut c_char, len: usize) -> usize {
    let make = || super::documentation_html::<M>().ok();
    // SAFETY: forwarded contract.
    unsafe { export_text(make, buf, len) }
}
