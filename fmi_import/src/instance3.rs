//! A safe FMI 3.0 co-simulation instance: it owns the library (through an `Arc`) and its log
//! context (registered, so that its address stays valid while the FMU keeps it as
//! `instanceEnvironment`), and calls fmi3FreeInstance in `Drop` before either goes away.
//!
//! It is instantiated with `eventModeUsed = false`, `earlyReturnAllowed = false`, no required
//! intermediate variables, no intermediate-update callback, and the importer's own FMI 3.0
//! logger ([`crate::log`]), which needs no C shim since FMI 3.0's is not variadic.
//!
//! After any instance of an FMU returns fmi3Fatal, the flag shared by all instances of that
//! binary is set and no call reaches any of them again, fmi3FreeInstance included, as for FMI
//! 2.0 ([`crate::Instance`]).
//!
//! Get and set pass `values.len()` as `nValues`: an array variable is one value reference and
//! as many values as it has elements, and the FMU checks the count against its own.

use std::ffi::{c_char, c_void, CString};
use std::ptr::NonNull;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use fmi3_types::Status;

use crate::canary::{checked_get, pointer_canary, unwritten, Checked, Unwritten};
use crate::ffi3::{self, Fmi3Boolean, Functions, FMI3_FALSE, FMI3_TRUE};
use crate::fmu3::Shared3;
use crate::instance::{CallResult, InstanceError, InstanceOptions, LogLine};
use crate::log::{text, Calling, OwnedContext};

/// What fmi3DoStep wrote into its out-arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOut {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// One FMI 3.0 co-simulation instance.
pub struct Instance3 {
    component: NonNull<c_void>,
    shared: Arc<Shared3>,
    /// The registered `instanceEnvironment`, freed after fmi3FreeInstance.
    log: OwnedContext,
    name: String,
    bool_scratch: Vec<Fmi3Boolean>,
    string_scratch: Vec<*const c_char>,
    binary_scratch: Vec<*const u8>,
    size_scratch: Vec<usize>,
}

/// Generates the get and set methods of the numeric types, whose C arrays are Rust's.
macro_rules! numeric {
    ($($get:ident $set:ident $t:ty, $gname:literal $sname:literal;)+) => {
        $(
            #[doc = concat!($gname, ": `values.len()` values of the variables `vrs`.")]
            pub fn $get(&mut self, vrs: &[u32], values: &mut [$t]) -> CallResult<()> {
                let checked = checked_get(values, |values| {
                    self.status_call($gname, |f, c| {
                        // SAFETY: `vrs` holds `vrs.len()` references and `values`
                        // `values.len()` writable elements, the counts passed.
                        unsafe {
                            (f.$get)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), values.len())
                        }
                    })
                })?;
                self.written($gname, checked, values.len())
            }

            #[doc = concat!($sname, ": `values.len()` values to the variables `vrs`.")]
            pub fn $set(&mut self, vrs: &[u32], values: &[$t]) -> CallResult<()> {
                self.call($sname, |f, c| {
                    // SAFETY: both arrays hold the counts passed and outlive the call.
                    unsafe { (f.$set)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
                })
            }
        )+
    };
}

impl Instance3 {
    pub(crate) fn instantiate(
        shared: Arc<Shared3>,
        name: &str,
        token: &str,
        resource_path: &str,
        options: &InstanceOptions,
    ) -> CallResult<Instance3> {
        let argument = |reason: String| InstanceError::Argument {
            instance: name.to_string(),
            function: "fmi3InstantiateCoSimulation",
            reason,
        };
        let c_name = CString::new(name).map_err(|_| argument("NUL in the name".into()))?;
        let c_token =
            CString::new(token).map_err(|_| argument("NUL in the instantiation token".into()))?;
        let c_path =
            CString::new(resource_path).map_err(|_| argument("NUL in the resource path".into()))?;
        if shared.fatal.load(Ordering::SeqCst) {
            return Err(InstanceError::AfterFatal3 {
                instance: name.to_string(),
                function: "fmi3InstantiateCoSimulation",
            });
        }
        let log = OwnedContext::for_instance(
            shared.label.clone(),
            name,
            options.keep_lines,
            options.on_line.clone(),
        );
        let calling = Calling::new(&log);
        // SAFETY: the strings are NUL-terminated and alive for the call; no intermediate
        // variables are required (NULL, 0); the environment is a registered log context that
        // stays alive, in place, until after fmi3FreeInstance; the logger has the signature
        // of fmi3LogMessageCallback.
        let component = unsafe {
            (shared.functions.instantiate_co_simulation)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_path.as_ptr(),
                fmi3_bool(options.visible),
                fmi3_bool(options.logging_on),
                FMI3_FALSE,
                FMI3_FALSE,
                std::ptr::null(),
                0,
                log.environment(),
                Some(crate::log::log_message3),
                None,
            )
        };
        drop(calling);
        match NonNull::new(component) {
            Some(component) => Ok(Instance3 {
                component,
                shared,
                log,
                name: name.to_string(),
                bool_scratch: Vec::new(),
                string_scratch: Vec::new(),
                binary_scratch: Vec::new(),
                size_scratch: Vec::new(),
            }),
            None => Err(InstanceError::Instantiate3 {
                instance: name.to_string(),
                token: token.to_string(),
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

    /// Marks every instance of this FMU as dead after fmi3Fatal.
    pub fn mark_fatal(&self) {
        self.shared.fatal.store(true, Ordering::SeqCst);
    }

    /// Whether an instance of this FMU returned fmi3Fatal (or was marked so).
    pub fn is_fatal(&self) -> bool {
        self.shared.fatal.load(Ordering::SeqCst)
    }

    /// Runs one FMI call unless the FMU is dead, and maps its status (one outside fmi3Status
    /// is fmi3Error).
    fn call(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&Functions, ffi3::Fmi3Instance) -> ffi3::Fmi3StatusC,
    ) -> CallResult<()> {
        let status = self.raw_call(function, f)?;
        self.check(function, status)
    }

    /// [`Self::call`], keeping the status when it is not a failure (fmi3OK, fmi3Warning).
    fn status_call(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&Functions, ffi3::Fmi3Instance) -> ffi3::Fmi3StatusC,
    ) -> CallResult<Status> {
        let status = self.raw_call(function, f)?;
        self.check(function, status).map(|()| status)
    }

    /// The failure of a get that left values unwritten.
    fn written(
        &self,
        function: &'static str,
        checked: Checked<Status>,
        asked: usize,
    ) -> CallResult<()> {
        match checked {
            (_, None) => Ok(()),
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

    fn raw_call(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&Functions, ffi3::Fmi3Instance) -> ffi3::Fmi3StatusC,
    ) -> CallResult<Status> {
        if self.is_fatal() {
            return Err(InstanceError::AfterFatal3 {
                instance: self.name.clone(),
                function,
            });
        }
        let _calling = Calling::new(&self.log);
        let raw = f(&self.shared.functions, self.component.as_ptr());
        Ok(Status::from_c(raw).unwrap_or(Status::Error))
    }

    fn check(&self, function: &'static str, status: Status) -> CallResult<()> {
        match status {
            Status::Ok | Status::Warning => Ok(()),
            Status::Fatal => {
                self.mark_fatal();
                Err(self.call_error(function, status))
            }
            Status::Discard | Status::Error => Err(self.call_error(function, status)),
        }
    }

    fn call_error(&self, function: &'static str, status: Status) -> InstanceError {
        InstanceError::Call3 {
            instance: self.name.clone(),
            function,
            status,
        }
    }

    /// fmi3EnterInitializationMode with the experiment.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult<()> {
        self.call("fmi3EnterInitializationMode", |f, c| {
            // SAFETY: plain values only.
            unsafe {
                (f.enter_initialization_mode)(
                    c,
                    fmi3_bool(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    start,
                    fmi3_bool(stop.is_some()),
                    stop.unwrap_or(0.0),
                )
            }
        })
    }

    /// fmi3ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> CallResult<()> {
        // SAFETY: the instance is live.
        self.call("fmi3ExitInitializationMode", |f, c| unsafe {
            (f.exit_initialization_mode)(c)
        })
    }

    /// fmi3Terminate.
    pub fn terminate(&mut self) -> CallResult<()> {
        // SAFETY: the instance is live.
        self.call("fmi3Terminate", |f, c| unsafe { (f.terminate)(c) })
    }

    numeric! {
        get_float32 set_float32 f32, "fmi3GetFloat32" "fmi3SetFloat32";
        get_float64 set_float64 f64, "fmi3GetFloat64" "fmi3SetFloat64";
        get_int8 set_int8 i8, "fmi3GetInt8" "fmi3SetInt8";
        get_uint8 set_uint8 u8, "fmi3GetUInt8" "fmi3SetUInt8";
        get_int16 set_int16 i16, "fmi3GetInt16" "fmi3SetInt16";
        get_uint16 set_uint16 u16, "fmi3GetUInt16" "fmi3SetUInt16";
        get_int32 set_int32 i32, "fmi3GetInt32" "fmi3SetInt32";
        get_uint32 set_uint32 u32, "fmi3GetUInt32" "fmi3SetUInt32";
        get_int64 set_int64 i64, "fmi3GetInt64" "fmi3SetInt64";
        get_uint64 set_uint64 u64, "fmi3GetUInt64" "fmi3SetUInt64";
    }

    /// fmi3GetBoolean (C `bool`, one byte: non-zero is true).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> CallResult<()> {
        let mut scratch = std::mem::take(&mut self.bool_scratch);
        scratch.clear();
        scratch.resize(values.len(), FMI3_FALSE);
        let r = checked_get(&mut scratch, |scratch| {
            self.status_call("fmi3GetBoolean", |f, c| {
                // SAFETY: `scratch` holds `values.len()` writable bytes, the count passed.
                unsafe {
                    (f.get_boolean)(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        scratch.as_mut_ptr(),
                        scratch.len(),
                    )
                }
            })
        });
        for (out, raw) in values.iter_mut().zip(&scratch) {
            *out = *raw != FMI3_FALSE;
        }
        self.bool_scratch = scratch;
        let checked = r?;
        self.written("fmi3GetBoolean", checked, values.len())
    }

    /// fmi3SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult<()> {
        let mut scratch = std::mem::take(&mut self.bool_scratch);
        scratch.clear();
        scratch.extend(values.iter().map(|v| fmi3_bool(*v)));
        let r = self.call("fmi3SetBoolean", |f, c| {
            // SAFETY: both arrays hold the counts passed.
            unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), scratch.as_ptr(), scratch.len()) }
        });
        self.bool_scratch = scratch;
        r
    }

    /// fmi3GetString; the strings are copied before the next call can invalidate them.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> CallResult<()> {
        let mut scratch = std::mem::take(&mut self.string_scratch);
        scratch.clear();
        let canary = pointer_canary().cast::<c_char>();
        scratch.resize(values.len(), canary);
        let r = self.status_call("fmi3GetString", |f, c| {
            // SAFETY: `scratch` holds `values.len()` writable pointers, the count passed.
            unsafe {
                (f.get_string)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    scratch.as_mut_ptr(),
                    scratch.len(),
                )
            }
        });
        let left = unwritten(&scratch, |p| p == canary);
        if r.is_ok() && left.is_none() {
            for (out, ptr) in values.iter_mut().zip(&scratch) {
                *out = text(*ptr);
            }
        }
        self.string_scratch = scratch;
        self.written("fmi3GetString", (r?, left), values.len())
    }

    /// fmi3SetString.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> CallResult<()> {
        let owned: Vec<CString> = values
            .iter()
            .map(|v| CString::new(*v))
            .collect::<Result<_, _>>()
            .map_err(|_| InstanceError::Argument {
                instance: self.name.clone(),
                function: "fmi3SetString",
                reason: "NUL in a string value".into(),
            })?;
        let pointers: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        self.call("fmi3SetString", |f, c| {
            // SAFETY: both arrays hold the counts passed; the strings outlive the call.
            unsafe {
                (f.set_string)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    pointers.as_ptr(),
                    pointers.len(),
                )
            }
        })
    }

    /// fmi3GetBinary; the bytes are copied before the next call can invalidate them.
    pub fn get_binary(&mut self, vrs: &[u32], values: &mut [Vec<u8>]) -> CallResult<()> {
        let mut pointers = std::mem::take(&mut self.binary_scratch);
        let mut sizes = std::mem::take(&mut self.size_scratch);
        pointers.clear();
        let canary = pointer_canary();
        pointers.resize(values.len(), canary);
        sizes.clear();
        sizes.resize(values.len(), 0);
        let r = self.status_call("fmi3GetBinary", |f, c| {
            // SAFETY: `sizes` and `pointers` hold `values.len()` writable elements each.
            unsafe {
                (f.get_binary)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    sizes.as_mut_ptr(),
                    pointers.as_mut_ptr(),
                    values.len(),
                )
            }
        });
        let left = unwritten(&pointers, |p| p == canary);
        if r.is_ok() && left.is_none() {
            for ((out, ptr), size) in values.iter_mut().zip(&pointers).zip(&sizes) {
                out.clear();
                if !ptr.is_null() {
                    // SAFETY: the FMU returned `size` readable bytes at `ptr`, valid until
                    // its next call.
                    out.extend_from_slice(unsafe { std::slice::from_raw_parts(*ptr, *size) });
                }
            }
        }
        self.binary_scratch = pointers;
        self.size_scratch = sizes;
        self.written("fmi3GetBinary", (r?, left), values.len())
    }

    /// fmi3SetBinary.
    pub fn set_binary(&mut self, vrs: &[u32], values: &[&[u8]]) -> CallResult<()> {
        let sizes: Vec<usize> = values.iter().map(|v| v.len()).collect();
        let pointers: Vec<*const u8> = values.iter().map(|v| v.as_ptr()).collect();
        self.call("fmi3SetBinary", |f, c| {
            // SAFETY: the three arrays hold the counts passed; the bytes outlive the call.
            unsafe {
                (f.set_binary)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    sizes.as_ptr(),
                    pointers.as_ptr(),
                    pointers.len(),
                )
            }
        })
    }

    /// fmi3DoStep with noSetFMUStatePriorToCurrentPoint = true: the status, checked (fmi3OK or
    /// fmi3Warning when it is not a failure), and the
    /// out-arguments, which are read after fmi3Discard too (the slave decides what a
    /// discard with terminateSimulation means).
    pub fn do_step(&mut self, t: f64, h: f64) -> (CallResult<Status>, StepOut) {
        let (mut event, mut terminate, mut early) = (FMI3_FALSE, FMI3_FALSE, FMI3_FALSE);
        let mut last = t + h;
        let status = self.raw_call("fmi3DoStep", |f, c| {
            // SAFETY: the four out pointers are valid, writable locals.
            unsafe {
                (f.do_step)(
                    c,
                    t,
                    h,
                    FMI3_TRUE,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            }
        });
        let out = StepOut {
            event_handling_needed: event != FMI3_FALSE,
            terminate_simulation: terminate != FMI3_FALSE,
            early_return: early != FMI3_FALSE,
            last_successful_time: last,
        };
        let status = status.and_then(|s| self.check("fmi3DoStep", s).map(|()| s));
        (status, out)
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        if self.is_fatal() {
            // The standard allows no call after fmi3Fatal, not even fmi3FreeInstance.
            return;
        }
        let _calling = Calling::new(&self.log);
        // SAFETY: the instance is live and freed exactly once; the log context it may use is
        // a field dropped only after this body returns.
        unsafe { (self.shared.functions.free_instance)(self.component.as_ptr()) };
    }
}

fn fmi3_bool(v: bool) -> Fmi3Boolean {
    if v {
        FMI3_TRUE
    } else {
        FMI3_FALSE
    }
}
