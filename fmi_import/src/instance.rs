//! A safe co-simulation instance: it owns the library (through an `Arc`) and the callback
//! struct and log buffer (boxed, so their addresses stay fixed while the FMU keeps pointers
//! to them), and calls fmi2FreeInstance in `Drop` before any of them goes away.
//!
//! After any instance of an FMU returns fmi2Fatal, the flag shared by all instances of that
//! binary is set: every later call on any of them is refused without reaching the FMU, and
//! `Drop` no longer calls fmi2FreeInstance (the standard allows no call at all after
//! fmi2Fatal). [`Instance::mark_fatal`] sets the same flag by hand.

use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::NonNull;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use crate::canary::{checked_get, pointer_canary, unwritten, Checked, Unwritten};
use crate::ffi::{self, CallbackFunctions, Fmi2Component, Fmi2FmuState, Functions};
use crate::fmu::Shared;
use crate::log::{decode_status, text, Calling, OwnedContext};

pub use crate::log::{LineHandler, LogLine};
pub use fmi2_types::Status;

/// How an instance is created.
#[derive(Clone)]
pub struct InstanceOptions {
    /// fmi2Instantiate's `visible`.
    pub visible: bool,
    /// fmi2Instantiate's `loggingOn`.
    pub logging_on: bool,
    /// How many of the most recent log lines are kept for error reports.
    pub keep_lines: usize,
    pub on_line: Option<LineHandler>,
}

impl Default for InstanceOptions {
    fn default() -> Self {
        InstanceOptions {
            visible: false,
            logging_on: false,
            keep_lines: 32,
            on_line: None,
        }
    }
}

/// Why an instance call failed.
#[derive(Debug, thiserror::Error)]
pub enum InstanceError {
    #[error("{instance}: {function} returned {status}")]
    Call {
        instance: String,
        function: &'static str,
        status: Status,
    },
    #[error("{instance}: {function} not called: an instance of this FMU returned fmi2Fatal")]
    AfterFatal {
        instance: String,
        function: &'static str,
    },
    #[error("{instance}: {function} is not exported by the FMU")]
    NotExported {
        instance: String,
        function: &'static str,
    },
    #[error("{instance}: {function}: {reason}")]
    Argument {
        instance: String,
        function: &'static str,
        reason: String,
    },
    #[error("{instance}: fmi2Instantiate returned NULL (GUID {guid}){}", last_line(.log))]
    Instantiate {
        instance: String,
        guid: String,
        log: Vec<LogLine>,
    },
    #[error("{instance}: the FMU can be instantiated only once per process")]
    OnlyOnce { instance: String },
    /// A get returned a status that is not a failure but left values unwritten (found by a
    /// canary bit pattern in the buffer, checked by a second call when a written value could
    /// be the canary).
    #[error("{instance}: {function} returned {status} but left {count} of the {asked} values asked for unwritten (the first at index {first})")]
    Unwritten {
        instance: String,
        function: &'static str,
        /// `fmi2OK`, `fmi3Warning`.
        status: &'static str,
        count: usize,
        asked: usize,
        first: usize,
    },
    /// An FMI 3.0 call returned fmi3Discard, fmi3Error or fmi3Fatal.
    #[error("{instance}: {function} returned {status}")]
    Call3 {
        instance: String,
        function: &'static str,
        status: fmi3_types::Status,
    },
    #[error("{instance}: {function} not called: an instance of this FMU returned fmi3Fatal")]
    AfterFatal3 {
        instance: String,
        function: &'static str,
    },
    #[error("{instance}: fmi3InstantiateCoSimulation returned NULL (instantiationToken {token}){}", last_line(.log))]
    Instantiate3 {
        instance: String,
        token: String,
        log: Vec<LogLine>,
    },
}

fn last_line(log: &[LogLine]) -> String {
    log.last()
        .map(|l| format!(": {}", l.message))
        .unwrap_or_default()
}

impl InstanceError {
    /// The fmi2Status behind the failure, if the FMU returned one.
    pub fn status(&self) -> Option<Status> {
        match self {
            InstanceError::Call { status, .. } => Some(*status),
            _ => None,
        }
    }
}

/// A saved FMU state, valid only with the instance that made it.
#[derive(Debug)]
pub struct FmuState {
    ptr: Fmi2FmuState,
}

/// One FMU instance.
pub struct Instance {
    component: NonNull<c_void>,
    shared: Arc<Shared>,
    // The FMU may keep these pointers until fmi2FreeInstance: boxed for stable addresses,
    // dropped only after Drop::drop has freed the instance.
    _callbacks: Box<CallbackFunctions>,
    /// The registered `componentEnvironment`, freed after fmi2FreeInstance.
    log: OwnedContext,
    name: String,
    states: Vec<Fmi2FmuState>,
    bool_scratch: Vec<c_int>,
    string_scratch: Vec<*const c_char>,
}

/// The result of a call: the status when it is fmi2OK, fmi2Warning or fmi2Pending.
pub type CallResult<T = Status> = Result<T, InstanceError>;

impl Instance {
    pub(crate) fn instantiate(
        shared: Arc<Shared>,
        name: &str,
        guid: &str,
        resource_uri: &str,
        options: &InstanceOptions,
    ) -> CallResult<Instance> {
        let argument = |reason: String| InstanceError::Argument {
            instance: name.to_string(),
            function: "fmi2Instantiate",
            reason,
        };
        let c_name = CString::new(name).map_err(|_| argument("NUL in the name".into()))?;
        let c_guid = CString::new(guid).map_err(|_| argument("NUL in the GUID".into()))?;
        let c_uri = CString::new(resource_uri)
            .map_err(|_| argument("NUL in the resource location".into()))?;
        if shared.fatal.load(Ordering::SeqCst) {
            return Err(InstanceError::AfterFatal {
                instance: name.to_string(),
                function: "fmi2Instantiate",
            });
        }
        let log = OwnedContext::new(
            shared.label.clone(),
            options.keep_lines,
            options.on_line.clone(),
        );
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(ffi::fmi_import_fmi2_logger),
            allocate_memory: Some(ffi::fmi_import_fmi2_allocate_memory),
            free_memory: Some(ffi::fmi_import_fmi2_free_memory),
            step_finished: None,
            component_environment: log.environment(),
        });
        let calling = Calling::new(&log);
        // SAFETY: every pointer argument is a NUL-terminated string or the boxed callback
        // struct, all alive for the call; the callbacks and the log context stay alive (and
        // in place) until after fmi2FreeInstance.
        let component = unsafe {
            (shared.functions.instantiate)(
                c_name.as_ptr(),
                ffi::FMI2_CO_SIMULATION,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                fmi2_bool(options.visible),
                fmi2_bool(options.logging_on),
            )
        };
        drop(calling);
        match NonNull::new(component) {
            Some(component) => Ok(Instance {
                component,
                shared,
                _callbacks: callbacks,
                log,
                name: name.to_string(),
                states: Vec::new(),
                bool_scratch: Vec::new(),
                string_scratch: Vec::new(),
            }),
            None => Err(InstanceError::Instantiate {
                instance: name.to_string(),
                guid: guid.to_string(),
                log: log.recent(),
            }),
        }
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The most recent log lines, oldest first.
    pub fn recent_log(&self) -> Vec<LogLine> {
        self.log.recent()
    }

    /// The last line the FMU logged with fmi2Discard, fmi2Error or fmi2Fatal, if any is kept.
    pub fn last_error_log(&self) -> Option<LogLine> {
        self.log.last_error()
    }

    /// Marks every instance of this FMU as dead after fmi2Fatal: no further call reaches the
    /// FMU, and `Drop` skips fmi2FreeInstance.
    pub fn mark_fatal(&self) {
        self.shared.fatal.store(true, Ordering::SeqCst);
    }

    /// Whether an instance of this FMU returned fmi2Fatal (or was marked so).
    pub fn is_fatal(&self) -> bool {
        self.shared.fatal.load(Ordering::SeqCst)
    }

    /// Runs one FMI call unless the FMU is dead, and maps its status.
    fn call(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&Functions, Fmi2Component) -> ffi::Fmi2StatusC,
    ) -> CallResult {
        if self.is_fatal() {
            return Err(InstanceError::AfterFatal {
                instance: self.name.clone(),
                function,
            });
        }
        let status = {
            let _calling = Calling::new(&self.log);
            decode_status(f(&self.shared.functions, self.component.as_ptr()))
        };
        match status {
            Status::Ok | Status::Warning | Status::Pending => Ok(status),
            Status::Fatal => {
                self.mark_fatal();
                Err(self.call_error(function, status))
            }
            Status::Discard | Status::Error => Err(self.call_error(function, status)),
        }
    }

    fn call_error(&self, function: &'static str, status: Status) -> InstanceError {
        InstanceError::Call {
            instance: self.name.clone(),
            function,
            status,
        }
    }

    fn argument(&self, function: &'static str, reason: String) -> InstanceError {
        InstanceError::Argument {
            instance: self.name.clone(),
            function,
            reason,
        }
    }

    fn same_length(&self, function: &'static str, vrs: usize, values: usize) -> CallResult<()> {
        if vrs == values {
            Ok(())
        } else {
            Err(self.argument(
                function,
                format!("{vrs} value references but {values} values"),
            ))
        }
    }

    /// The status of a get, or the failure of one that left values unwritten.
    fn written(
        &self,
        function: &'static str,
        checked: Checked<Status>,
        asked: usize,
    ) -> CallResult {
        match checked {
            (status, None) => Ok(status),
            (status, Some(Unwritten { count, first })) => Err(InstanceError::Unwritten {
                instance: self.name.clone(),
                function,
                status: status.name(),
                count,
                asked,
                first,
            }),
        }
    }

    fn optional<T>(&self, function: &'static str, f: Option<T>) -> CallResult<T> {
        f.ok_or_else(|| InstanceError::NotExported {
            instance: self.name.clone(),
            function,
        })
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<_, _>>()
            .map_err(|_| self.argument("fmi2SetDebugLogging", "NUL in a category".into()))?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        self.call("fmi2SetDebugLogging", |f, c| {
            // SAFETY: `pointers` holds `len` valid strings alive for the call.
            unsafe { (f.set_debug_logging)(c, fmi2_bool(on), pointers.len(), pointers.as_ptr()) }
        })
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        self.call("fmi2SetupExperiment", |f, c| {
            // SAFETY: plain values only.
            unsafe {
                (f.setup_experiment)(
                    c,
                    fmi2_bool(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    start,
                    fmi2_bool(stop.is_some()),
                    stop.unwrap_or(0.0),
                )
            }
        })
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        // SAFETY: the component is live.
        self.call("fmi2EnterInitializationMode", |f, c| unsafe {
            (f.enter_initialization_mode)(c)
        })
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        // SAFETY: the component is live.
        self.call("fmi2ExitInitializationMode", |f, c| unsafe {
            (f.exit_initialization_mode)(c)
        })
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> CallResult {
        // SAFETY: the component is live.
        self.call("fmi2Terminate", |f, c| unsafe { (f.terminate)(c) })
    }

    /// fmi2Reset.
    pub fn reset(&mut self) -> CallResult {
        // SAFETY: the component is live.
        self.call("fmi2Reset", |f, c| unsafe { (f.reset)(c) })
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> CallResult {
        self.same_length("fmi2GetReal", vrs.len(), values.len())?;
        let checked = checked_get(values, |values| {
            self.call("fmi2GetReal", |f, c| {
                // SAFETY: both arrays hold `vrs.len()` elements.
                unsafe { (f.get_real)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
            })
        })?;
        self.written("fmi2GetReal", checked, values.len())
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.same_length("fmi2SetReal", vrs.len(), values.len())?;
        self.call("fmi2SetReal", |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements.
            unsafe { (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })
    }

    /// fmi2GetInteger (also for Enumeration variables).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.same_length("fmi2GetInteger", vrs.len(), values.len())?;
        let checked = checked_get(values, |values| {
            self.call("fmi2GetInteger", |f, c| {
                // SAFETY: both arrays hold `vrs.len()` elements; fmi2Integer is a C int.
                unsafe { (f.get_integer)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
            })
        })?;
        self.written("fmi2GetInteger", checked, values.len())
    }

    /// fmi2SetInteger (also for Enumeration variables).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.same_length("fmi2SetInteger", vrs.len(), values.len())?;
        self.call("fmi2SetInteger", |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements.
            unsafe { (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> CallResult {
        self.same_length("fmi2GetBoolean", vrs.len(), values.len())?;
        let mut scratch = std::mem::take(&mut self.bool_scratch);
        scratch.clear();
        scratch.resize(vrs.len(), ffi::FMI2_FALSE);
        let r = checked_get(&mut scratch, |scratch| {
            self.call("fmi2GetBoolean", |f, c| {
                // SAFETY: both arrays hold `vrs.len()` elements.
                unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), scratch.as_mut_ptr()) }
            })
        });
        for (out, raw) in values.iter_mut().zip(&scratch) {
            *out = *raw != ffi::FMI2_FALSE;
        }
        self.bool_scratch = scratch;
        let checked = r?;
        self.written("fmi2GetBoolean", checked, values.len())
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        self.same_length("fmi2SetBoolean", vrs.len(), values.len())?;
        let mut scratch = std::mem::take(&mut self.bool_scratch);
        scratch.clear();
        scratch.extend(values.iter().map(|v| fmi2_bool(*v)));
        let r = self.call("fmi2SetBoolean", |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements.
            unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), scratch.as_ptr()) }
        });
        self.bool_scratch = scratch;
        r
    }

    /// fmi2GetString; the strings are copied before the next call can invalidate them.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> CallResult {
        self.same_length("fmi2GetString", vrs.len(), values.len())?;
        let mut scratch = std::mem::take(&mut self.string_scratch);
        scratch.clear();
        let canary = pointer_canary().cast::<c_char>();
        scratch.resize(vrs.len(), canary);
        let r = self.call("fmi2GetString", |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements.
            unsafe { (f.get_string)(c, vrs.as_ptr(), vrs.len(), scratch.as_mut_ptr()) }
        });
        let left = unwritten(&scratch, |p| p == canary);
        if r.is_ok() && left.is_none() {
            for (out, ptr) in values.iter_mut().zip(&scratch) {
                *out = text(*ptr);
            }
        }
        self.string_scratch = scratch;
        self.written("fmi2GetString", (r?, left), values.len())
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> CallResult {
        self.same_length("fmi2SetString", vrs.len(), values.len())?;
        let owned: Vec<CString> = values
            .iter()
            .map(|v| CString::new(*v))
            .collect::<Result<_, _>>()
            .map_err(|_| self.argument("fmi2SetString", "NUL in a string value".into()))?;
        let pointers: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        self.call("fmi2SetString", |f, c| {
            // SAFETY: both arrays hold `vrs.len()` elements; the strings outlive the call.
            unsafe { (f.set_string)(c, vrs.as_ptr(), vrs.len(), pointers.as_ptr()) }
        })
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64, no_set_fmu_state_prior: bool) -> CallResult {
        self.call("fmi2DoStep", |f, c| {
            // SAFETY: plain values only.
            unsafe { (f.do_step)(c, t, h, fmi2_bool(no_set_fmu_state_prior)) }
        })
    }

    /// fmi2CancelStep.
    pub fn cancel_step(&mut self) -> CallResult {
        let cancel = self.optional("fmi2CancelStep", self.shared.functions.cancel_step)?;
        // SAFETY: the component is live.
        self.call("fmi2CancelStep", |_, c| unsafe { cancel(c) })
    }

    /// fmi2GetStatus(fmi2DoStepStatus): the status of an asynchronous step.
    pub fn do_step_status(&mut self) -> CallResult<Status> {
        let mut value = 0;
        self.call("fmi2GetStatus", |f, c| {
            // SAFETY: `value` is a valid out pointer.
            unsafe { (f.get_status)(c, ffi::FMI2_DO_STEP_STATUS, &mut value) }
        })?;
        Ok(decode_status(value))
    }

    /// fmi2GetStringStatus(fmi2PendingStatus).
    pub fn pending_status(&mut self) -> CallResult<String> {
        let mut value: *const c_char = std::ptr::null();
        self.call("fmi2GetStringStatus", |f, c| {
            // SAFETY: `value` is a valid out pointer.
            unsafe { (f.get_string_status)(c, ffi::FMI2_PENDING_STATUS, &mut value) }
        })?;
        Ok(text(value))
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&mut self) -> CallResult<f64> {
        let mut value = 0.0;
        self.call("fmi2GetRealStatus", |f, c| {
            // SAFETY: `value` is a valid out pointer.
            unsafe { (f.get_real_status)(c, ffi::FMI2_LAST_SUCCESSFUL_TIME, &mut value) }
        })?;
        Ok(value)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn terminated(&mut self) -> CallResult<bool> {
        let mut value = ffi::FMI2_FALSE;
        self.call("fmi2GetBooleanStatus", |f, c| {
            // SAFETY: `value` is a valid out pointer.
            unsafe { (f.get_boolean_status)(c, ffi::FMI2_TERMINATED, &mut value) }
        })?;
        Ok(value != ffi::FMI2_FALSE)
    }

    /// fmi2GetIntegerStatus for a status kind given by its C value (FMI 2.0 defines none
    /// that returns an Integer; an FMU may answer vendor-specific kinds).
    pub fn integer_status(&mut self, kind: c_int) -> CallResult<i32> {
        let mut value = 0;
        self.call("fmi2GetIntegerStatus", |f, c| {
            // SAFETY: `value` is a valid out pointer.
            unsafe { (f.get_integer_status)(c, kind, &mut value) }
        })?;
        Ok(value)
    }

    /// fmi2GetDirectionalDerivative.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> CallResult {
        let function = "fmi2GetDirectionalDerivative";
        self.same_length(function, knowns.len(), seed.len())?;
        self.same_length(function, unknowns.len(), sensitivity.len())?;
        let get = self.optional(function, self.shared.functions.get_directional_derivative)?;
        self.call(function, |_, c| {
            // SAFETY: each array holds as many elements as its length argument says.
            unsafe {
                get(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns.as_ptr(),
                    knowns.len(),
                    seed.as_ptr(),
                    sensitivity.as_mut_ptr(),
                )
            }
        })
    }

    /// fmi2SetRealInputDerivatives.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> CallResult {
        let function = "fmi2SetRealInputDerivatives";
        self.same_length(function, vrs.len(), orders.len())?;
        self.same_length(function, vrs.len(), values.len())?;
        let set = self.optional(function, self.shared.functions.set_real_input_derivatives)?;
        self.call(function, |_, c| {
            // SAFETY: the three arrays hold `vrs.len()` elements.
            unsafe { set(c, vrs.as_ptr(), vrs.len(), orders.as_ptr(), values.as_ptr()) }
        })
    }

    /// fmi2GetRealOutputDerivatives.
    pub fn real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> CallResult {
        let function = "fmi2GetRealOutputDerivatives";
        self.same_length(function, vrs.len(), orders.len())?;
        self.same_length(function, vrs.len(), values.len())?;
        let get = self.optional(function, self.shared.functions.get_real_output_derivatives)?;
        self.call(function, |_, c| {
            // SAFETY: the three arrays hold `vrs.len()` elements.
            unsafe {
                get(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    values.as_mut_ptr(),
                )
            }
        })
    }

    /// fmi2GetFMUstate: saves the current state.
    pub fn get_fmu_state(&mut self) -> CallResult<FmuState> {
        let get = self.optional("fmi2GetFMUstate", self.shared.functions.get_fmu_state)?;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: `state` is a valid out pointer (NULL asks the FMU for a new state).
        self.call("fmi2GetFMUstate", |_, c| unsafe { get(c, &mut state) })?;
        if state.is_null() {
            return Err(self.argument("fmi2GetFMUstate", "the FMU returned a NULL state".into()));
        }
        self.states.push(state);
        Ok(FmuState { ptr: state })
    }

    fn owns(&self, function: &'static str, state: &FmuState) -> CallResult<()> {
        if self.states.contains(&state.ptr) {
            Ok(())
        } else {
            Err(self.argument(
                function,
                "the state was not made by this instance, or was freed".into(),
            ))
        }
    }

    /// fmi2SetFMUstate: restores a state this instance saved.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> CallResult {
        self.owns("fmi2SetFMUstate", state)?;
        let set = self.optional("fmi2SetFMUstate", self.shared.functions.set_fmu_state)?;
        let ptr = state.ptr;
        // SAFETY: `ptr` is a live state of this instance.
        self.call("fmi2SetFMUstate", |_, c| unsafe { set(c, ptr) })
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, state: FmuState) -> CallResult {
        self.owns("fmi2FreeFMUstate", &state)?;
        let free = self.optional("fmi2FreeFMUstate", self.shared.functions.free_fmu_state)?;
        let mut ptr = state.ptr;
        self.states.retain(|s| *s != ptr);
        // SAFETY: `ptr` is a live state of this instance, forgotten here before the call.
        self.call("fmi2FreeFMUstate", |_, c| unsafe { free(c, &mut ptr) })
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> CallResult<Vec<u8>> {
        self.owns("fmi2SerializeFMUstate", state)?;
        let size_of = self.optional(
            "fmi2SerializedFMUstateSize",
            self.shared.functions.serialized_fmu_state_size,
        )?;
        let serialize = self.optional(
            "fmi2SerializeFMUstate",
            self.shared.functions.serialize_fmu_state,
        )?;
        let ptr = state.ptr;
        let mut size = 0usize;
        // SAFETY: `ptr` is a live state of this instance; `size` a valid out pointer.
        self.call("fmi2SerializedFMUstateSize", |_, c| unsafe {
            size_of(c, ptr, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes.
        self.call("fmi2SerializeFMUstate", |_, c| unsafe {
            serialize(c, ptr, bytes.as_mut_ptr(), size)
        })?;
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate: a new state of this instance from serialized bytes.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> CallResult<FmuState> {
        let deserialize = self.optional(
            "fmi2DeSerializeFMUstate",
            self.shared.functions.deserialize_fmu_state,
        )?;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: `bytes` holds `len` bytes; `state` is a valid out pointer.
        self.call("fmi2DeSerializeFMUstate", |_, c| unsafe {
            deserialize(c, bytes.as_ptr(), bytes.len(), &mut state)
        })?;
        if state.is_null() {
            return Err(self.argument(
                "fmi2DeSerializeFMUstate",
                "the FMU returned a NULL state".into(),
            ));
        }
        self.states.push(state);
        Ok(FmuState { ptr: state })
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.is_fatal() {
            // The standard allows no call after fmi2Fatal, not even fmi2FreeInstance.
            return;
        }
        let _calling = Calling::new(&self.log);
        if let Some(free_state) = self.shared.functions.free_fmu_state {
            for mut state in std::mem::take(&mut self.states) {
                // SAFETY: each pointer is a live state of this instance, freed once.
                unsafe { free_state(self.component.as_ptr(), &mut state) };
            }
        }
        // SAFETY: the component is live and freed exactly once; the callbacks and the log
        // context it may use are fields dropped only after this body returns.
        unsafe { (self.shared.functions.free_instance)(self.component.as_ptr()) };
    }
}

fn fmi2_bool(v: bool) -> ffi::Fmi2Boolean {
    if v {
        ffi::FMI2_TRUE
    } else {
        ffi::FMI2_FALSE
    }
}
