//! The bodies of the FMI 3.0 functions the FMUs implement, one per C function and with its C
//! signature, so that every forwarder [`export_fmi3!`](crate::export_fmi3) emits is the same
//! one line: each turns its C arguments into slices and strings and runs the safe
//! [`crate::Instance`] method inside the panic boundary ([`guarded`]). The FMU-state functions
//! are [`crate::c::state`]'s, FreeInstance is [`crate::c::raw::free_instance`], the functions
//! of undeclared capabilities are [`super::unsupported`]'s.
//!
//! Every function here returns `fmi3Status` (the core's [`crate::Status`] converted), except
//! the Instantiate functions (NULL on failure), fmi3GetVersion and the two text exports.

use std::ffi::{c_char, c_void};

use super::types::{
    is_true, ClockUpdateCallback, Fmi3Boolean, Fmi3Float64, Fmi3Instance, Fmi3String,
    Fmi3ValueReference, IntermediateUpdateCallback, LockPreemptionCallback, LogMessageCallback,
    Status, UnlockPreemptionCallback, FMI3_FALSE, FMI3_TRUE,
};
use super::value::ValueType;
use super::{Fmi3, Instance, InstantiateArgs, Interface, LogCallback, ModelToken};
use crate::c::raw::{export_text, guarded, null_array, slice, slice_mut, string, Component};
use crate::describe::generation_time_now;
use crate::machine::Call;
use crate::surface::Surface;
use crate::{Category, Logger, Model};

/// The body of a function that returns `fmi3Status`, on the instance behind `c`.
///
/// # Safety
/// `c` a live instance (as [`crate::c::raw::instance_ptr`]).
pub(crate) unsafe fn status<M: Model>(
    c: Fmi3Instance,
    function: &'static str,
    body: impl FnOnce(&mut Instance<M>) -> crate::Status,
) -> Status {
    // SAFETY: forwarded contract.
    Status::from(unsafe { guarded::<M, Fmi3, crate::Status>(c, function, body) })
}

/// fmi3GetVersion.
pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// The shared body of the three Instantiate functions. Refused with NULL: a NULL
/// `instanceName` or one with no character other than white space, an interface other than
/// co-simulation without event mode, a wrong or NULL token; each is logged when the importer
/// gave a logger.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated; `log_message`, when given, a valid
/// `fmi3LogMessageCallback` for the life of the instance.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: Model>(
    token_cell: &ModelToken<M>,
    interface: Interface,
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    resource_path: Fmi3String,
    visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    environment: *mut c_void,
    log_message: Option<LogMessageCallback>,
) -> Fmi3Instance {
    let make = || {
        let logger = LogCallback::new(log_message, environment);
        // SAFETY: per the contract of this function.
        let Some(name) = (unsafe { string(instance_name) }) else {
            Logger::new(logger, "", false).log(
                crate::Status::Error,
                Category::StatusError,
                format_args!(
                    "{}: instanceName is NULL; FMI 3.0 requires a name",
                    interface.function()
                ),
            );
            return None;
        };
        // SAFETY: as above.
        let token = unsafe { string(instantiation_token) };
        // SAFETY: as above.
        let resources = unsafe { string(resource_path) };
        let inst = Instance::<M>::instantiate(InstantiateArgs {
            instance_name: &name,
            interface,
            token: token.as_deref(),
            expected_token: token_cell.get(),
            resource_path: resources.as_deref(),
            logger,
            visible: is_true(visible),
            logging_on: is_true(logging_on),
        })
        .ok()?;
        Some(Component::into_raw(inst))
    };
    crate::boundary::guard(make, |_| {}).unwrap_or(std::ptr::null_mut())
}

/// fmi3InstantiateCoSimulation. `earlyReturnAllowed` changes nothing (no step returns early);
/// the required intermediate variables and `intermediateUpdate` are not used, since the model
/// description declares `providesIntermediateUpdate="false"`.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated; `log_message`, when given, a valid
/// `fmi3LogMessageCallback` for the life of the instance.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    token_cell: &ModelToken<M>,
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    resource_path: Fmi3String,
    visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required_intermediate_variables: *const Fmi3ValueReference,
    _n_required_intermediate_variables: usize,
    environment: *mut c_void,
    log_message: Option<LogMessageCallback>,
    _intermediate_update: Option<IntermediateUpdateCallback>,
) -> Fmi3Instance {
    let interface = Interface::CoSimulation {
        event_mode_used: is_true(event_mode_used),
    };
    // SAFETY: forwarded contract.
    unsafe {
        instantiate(
            token_cell,
            interface,
            instance_name,
            instantiation_token,
            resource_path,
            visible,
            logging_on,
            environment,
            log_message,
        )
    }
}

/// fmi3InstantiateModelExchange: NULL, after logging why.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated; `log_message`, when given, a valid
/// `fmi3LogMessageCallback` for the life of the instance.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_model_exchange<M: Model>(
    token_cell: &ModelToken<M>,
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    resource_path: Fmi3String,
    visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    environment: *mut c_void,
    log_message: Option<LogMessageCallback>,
) -> Fmi3Instance {
    // SAFETY: forwarded contract.
    unsafe {
        instantiate(
            token_cell,
            Interface::ModelExchange,
            instance_name,
            instantiation_token,
            resource_path,
            visible,
            logging_on,
            environment,
            log_message,
        )
    }
}

/// fmi3InstantiateScheduledExecution: NULL, after logging why.
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated; `log_message`, when given, a valid
/// `fmi3LogMessageCallback` for the life of the instance.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_scheduled_execution<M: Model>(
    token_cell: &ModelToken<M>,
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    resource_path: Fmi3String,
    visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    environment: *mut c_void,
    log_message: Option<LogMessageCallback>,
    _clock_update: Option<ClockUpdateCallback>,
    _lock_preemption: Option<LockPreemptionCallback>,
    _unlock_preemption: Option<UnlockPreemptionCallback>,
) -> Fmi3Instance {
    // SAFETY: forwarded contract.
    unsafe {
        instantiate(
            token_cell,
            Interface::ScheduledExecution,
            instance_name,
            instantiation_token,
            resource_path,
            visible,
            logging_on,
            environment,
            log_message,
        )
    }
}

/// fmi3SetDebugLogging.
///
/// # Safety
/// `c` a live instance; `categories` NULL or `n` valid strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n: usize,
    categories: *const Fmi3String,
) -> Status {
    let f = Fmi3::NAMES.set_debug_logging;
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
            inst.set_debug_logging(is_true(logging_on), &refs)
        })
    }
}

/// fmi3EnterInitializationMode: the start and stop times and the tolerance, then
/// initialisation mode.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Fmi3Instance,
    tolerance_defined: Fmi3Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi3Boolean,
    stop_time: f64,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, Fmi3::NAMES.enter_initialization_mode, |inst| {
            inst.enter_initialization_mode_at(
                is_true(tolerance_defined).then_some(tolerance),
                start_time,
                is_true(stop_time_defined).then_some(stop_time),
            )
        })
    }
}

/// fmi3ExitInitializationMode.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi3Instance) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, Fmi3::NAMES.exit_initialization_mode, |inst| {
            inst.exit_initialization_mode()
        })
    }
}

/// fmi3Terminate.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn terminate<M: Model>(c: Fmi3Instance) -> Status {
    // SAFETY: forwarded contract.
    unsafe { status::<M>(c, Fmi3::NAMES.terminate, |inst| inst.terminate()) }
}

/// fmi3Reset: as fmi2Reset, back to the state right after instantiation.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn reset<M: Model>(c: Fmi3Instance) -> Status {
    // SAFETY: forwarded contract.
    unsafe { status::<M>(c, Fmi3::NAMES.reset, |inst| inst.reset()) }
}

/// The shared body of the get and set functions: a NULL array of non-zero length is refused
/// (`valueReferences[]` first), and so is an `nValues` other than the number of value
/// references (every variable is a scalar); then `body` runs with the value references, whose
/// number is also that of the values.
///
/// # Safety
/// `c` a live instance; `vr` NULL or `nvr` valid elements.
unsafe fn with_arrays<M: Model, T>(
    c: Fmi3Instance,
    function: &'static str,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: usize,
    body: impl FnOnce(&mut Instance<M>, &[u32]) -> crate::Status,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, function, move |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return null_array(inst, function, "valueReferences[]", nvr);
            };
            if n_values != nvr {
                return inst.scalars_refused(function, nvr, n_values);
            }
            if nvr > 0 && values.is_null() {
                return null_array(inst, function, "values[]", nvr);
            }
            body(inst, vrs)
        })
    }
}

/// `fmi3Get{Float64,Int32,Boolean}`: the get function of the value type `V`
/// ([`super::value`]).
///
/// # Safety
/// `c` a live instance; `vr` NULL or `nvr` valid elements, `values` NULL or `n_values`
/// writable ones.
pub unsafe fn get<M: Model, V: ValueType>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut V::C,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract; `values` holds `nvr` elements unless NULL, and is not NULL
    // when `nvr > 0` (checked first).
    unsafe {
        with_arrays::<M, _>(c, V::GET, vr, nvr, values, n_values, move |inst, vrs| {
            inst.get::<V>(vrs, slice_mut(values, nvr).unwrap_or(&mut []))
        })
    }
}

/// `fmi3Set{Float64,Int32,Boolean}`: the set function of the value type `V`
/// ([`super::value`]).
///
/// # Safety
/// `c` a live instance; `vr` NULL or `nvr` valid elements, `values` NULL or `n_values`
/// valid ones.
pub unsafe fn set<M: Model, V: ValueType>(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const V::C,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract; `values` holds `nvr` elements unless NULL, and is not NULL
    // when `nvr > 0` (checked first).
    unsafe {
        with_arrays::<M, _>(c, V::SET, vr, nvr, values, n_values, move |inst, vrs| {
            inst.set::<V>(vrs, slice(values, nvr).unwrap_or(&[]))
        })
    }
}

/// The get function named `function` of a type no variable has (Float32, the integer types
/// but Int32, String): any value reference is refused; the values are never touched.
///
/// # Safety
/// `c` a live instance; `vr` NULL or `nvr` valid elements.
pub unsafe fn absent_get<M: Model, T>(
    function: &'static str,
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { absent::<M, T>(function, Call::GetValues, c, vr, nvr, values, n_values) }
}

/// The set function named `function` of a type no variable has, as [`absent_get`].
///
/// # Safety
/// `c` a live instance; `vr` NULL or `nvr` valid elements.
pub unsafe fn absent_set<M: Model, T>(
    function: &'static str,
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { absent::<M, T>(function, Call::SetValues, c, vr, nvr, values, n_values) }
}

/// # Safety
/// `c` a live instance; `vr` NULL or `nvr` valid elements.
unsafe fn absent<M: Model, T>(
    function: &'static str,
    call: Call,
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_arrays::<M, _>(c, function, vr, nvr, values, n_values, |inst, vrs| {
            inst.absent_type_access(function, call, vrs)
        })
    }
}

/// fmi3DoStep. The four out-arguments are written on every call with non-NULL ones, a step
/// that panics included: `eventHandlingNeeded` and `earlyReturn` false, `terminateSimulation`
/// true only after a discarded step that cannot be continued, `lastSuccessfulTime` the time
/// the FMU reached. A NULL out-argument is a usage error and nothing is stepped.
///
/// # Safety
/// `c` a live instance; each out-argument NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: Fmi3Instance,
    t: f64,
    h: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut Fmi3Float64,
) -> Status {
    let f = Fmi3::NAMES.do_step;
    let out = &StepOut {
        event_handling_needed,
        terminate_simulation,
        early_return,
        last_successful_time,
    };
    // SAFETY: forwarded contract.
    unsafe {
        status::<M>(c, f, move |inst| {
            if let Some(name) = out.null() {
                return null_array(inst, f, name, 1);
            }
            // Written before the step, so that a step that panics leaves them saying where
            // the FMU stood; the step changes the last two only.
            out.start(inst.time());
            let (status, reached) = inst.do_step_reporting(t, h);
            out.reached(reached.terminate_simulation, reached.last_successful_time);
            status
        })
    }
}

/// The out-arguments of fmi3DoStep.
struct StepOut {
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut Fmi3Float64,
}

impl StepOut {
    /// The first out-argument that is NULL, if any.
    #[inline]
    fn null(&self) -> Option<&'static str> {
        if self.event_handling_needed.is_null() {
            Some("eventHandlingNeeded")
        } else if self.terminate_simulation.is_null() {
            Some("terminateSimulation")
        } else if self.early_return.is_null() {
            Some("earlyReturn")
        } else if self.last_successful_time.is_null() {
            Some("lastSuccessfulTime")
        } else {
            None
        }
    }

    /// Write the out-arguments before the step: no event, no early return, the simulation can
    /// go on, the FMU stands at `time`.
    ///
    /// # Safety
    /// Every pointer non-NULL ([`StepOut::null`]) and writable.
    #[inline]
    unsafe fn start(&self, time: f64) {
        // SAFETY: per the contract.
        unsafe {
            *self.event_handling_needed = FMI3_FALSE;
            *self.early_return = FMI3_FALSE;
            *self.terminate_simulation = FMI3_FALSE;
            *self.last_successful_time = time;
        }
    }

    /// Write what the step changed: whether the simulation must end, and the time reached.
    ///
    /// # Safety
    /// As [`StepOut::start`].
    #[inline]
    unsafe fn reached(&self, terminate: bool, time: f64) {
        // SAFETY: per the contract.
        unsafe {
            *self.terminate_simulation = if terminate { FMI3_TRUE } else { FMI3_FALSE };
            *self.last_successful_time = time;
        }
    }
}

/// `fmi3rs_model_description`: the FMI 3.0 XML out of the binary, as FMI 2.0's
/// `fmi2rs_model_description` ([`crate::c::raw::export_text`]). Not an `fmi3` name: the
/// binary exports exactly the standard's 75 of those.
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
pub unsafe fn model_description_export<M: Model>(buf: *mut c_char, len: usize) -> usize {
    let now = generation_time_now();
    let make = || super::describe::<M>(Some(&now)).ok().map(|md| md.to_xml());
    // SAFETY: forwarded contract.
    unsafe { export_text(make, buf, len) }
}

/// `fmi3rs_documentation`: `documentation/index.html` of the FMI 3.0 archive, as
/// [`model_description_export`].
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
pub unsafe fn documentation_export<M: Model>(buf: *mut c_char, len: usize) -> usize {
    let make = || super::documentation_html::<M>().ok();
    // SAFETY: forwarded contract.
    unsafe { export_text(make, buf, len) }
}
