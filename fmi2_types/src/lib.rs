//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`) spelled
//! as Rust, once for the whole workspace.
//!
//! Both sides of the C boundary need them: the export layer (`fmi_export`) implements the
//! functions an importer calls, and the harness's loader calls the functions an FMU exports.
//! Two copies of `fmi2CallbackFunctions` or of the status codes could drift apart without
//! any compiler noticing, because each side would still agree with itself; with one
//! definition the exporter and the importer of this workspace are checked against the same
//! declaration.
//!
//! Values that arrive from foreign code are never taken as a Rust enum: a C function that
//! returns a status to its caller, or a callback that receives one, is declared with a plain
//! `c_int`, and [`Status::from_c`] decodes it, so an out-of-range value is a `None`, not
//! undefined behaviour. [`Status`] itself is `#[repr(C)]` and may be *returned* by a Rust
//! function to C, where every value is one of ours.
//!
//! The crate has no dependencies and no `unsafe` code: it declares types only.

#![forbid(unsafe_code)]

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::fmt;

/// `fmi2Component`: the opaque instance pointer an FMU hands to the importer.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer, handed back to its callbacks.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (an int: 0 false, anything else true).
pub type Fmi2Boolean = c_int;
/// `fmi2String`.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;
/// `fmi2Status` as it crosses the boundary from foreign code; decode with [`Status::from_c`].
pub type Fmi2StatusC = c_int;
/// `fmi2StatusKind` (one of the `FMI2_*_STATUS` / `FMI2_LAST_SUCCESSFUL_TIME` /
/// `FMI2_TERMINATED` constants).
pub type Fmi2StatusKind = c_int;
/// `fmi2Type` (`FMI2_MODEL_EXCHANGE` or `FMI2_CO_SIMULATION`).
pub type Fmi2Type = c_int;

/// `fmi2True`.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2ModelExchange`.
pub const FMI2_MODEL_EXCHANGE: Fmi2Type = 0;
/// `fmi2CoSimulation`.
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;

/// `fmi2DoStepStatus`.
pub const FMI2_DO_STEP_STATUS: Fmi2StatusKind = 0;
/// `fmi2PendingStatus`.
pub const FMI2_PENDING_STATUS: Fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const FMI2_LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const FMI2_TERMINATED: Fmi2StatusKind = 3;

/// `fmi2Status`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Status {
    /// Every status, in the order of their C values.
    pub const ALL: [Status; 6] = [
        Status::Ok,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
        Status::Pending,
    ];

    /// Decode a status received from foreign code; `None` for a value outside the standard's
    /// enumeration.
    pub fn from_c(raw: c_int) -> Option<Status> {
        usize::try_from(raw)
            .ok()
            .and_then(|i| Status::ALL.get(i))
            .copied()
    }

    /// The C value.
    pub fn to_c(self) -> c_int {
        self as c_int
    }

    /// The name the standard gives this status.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `fmi2CallbackLogger`: printf-style and C-variadic. The status is the FMU's, received by
/// the importer as a plain `c_int`.
pub type CallbackLogger = unsafe extern "C" fn(
    environment: Fmi2ComponentEnvironment,
    instance_name: Fmi2String,
    status: Fmi2StatusC,
    category: Fmi2String,
    message: Fmi2String,
    ...
);

/// `fmi2CallbackAllocateMemory`.
pub type CallbackAllocateMemory = unsafe extern "C" fn(count: usize, size: usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`.
pub type CallbackFreeMemory = unsafe extern "C" fn(pointer: *mut c_void);
/// `fmi2StepFinished`.
pub type StepFinished =
    unsafe extern "C" fn(environment: Fmi2ComponentEnvironment, status: Fmi2StatusC);

/// `fmi2CallbackFunctions`. A careless importer may leave any field NULL, hence `Option`
/// (a NULL function pointer is `None`, with the same layout).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<CallbackLogger>,
    pub allocate_memory: Option<CallbackAllocateMemory>,
    pub free_memory: Option<CallbackFreeMemory>,
    pub step_finished: Option<StepFinished>,
    pub component_environment: Fmi2ComponentEnvironment,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_decode_from_their_c_values_and_nothing_else() {
        for s in Status::ALL {
            assert_eq!(Status::from_c(s.to_c()), Some(s));
        }
        assert_eq!(Status::from_c(3), Some(Status::Error));
        for raw in [-1, 6, 17, c_int::MIN, c_int::MAX] {
            assert_eq!(Status::from_c(raw), None, "{raw}");
        }
        assert_eq!(Status::Discard.to_string(), "fmi2Discard");
        assert_eq!(Status::Ok.name(), "fmi2OK");
    }

    #[test]
    fn the_callback_struct_has_the_c_layout() {
        let p = std::mem::size_of::<*const c_void>();
        assert_eq!(std::mem::size_of::<CallbackFunctions>(), 5 * p);
        assert_eq!(std::mem::size_of::<Option<CallbackLogger>>(), p);
        assert_eq!(std::mem::size_of::<Status>(), std::mem::size_of::<c_int>());
    }
}
