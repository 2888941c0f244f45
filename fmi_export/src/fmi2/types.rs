//! The C types of the FMI 2.0 headers, re-exported from the workspace's one definition in
//! [`fmi2_types`] (shared with the importer, so exporter and importer cannot drift), and the
//! conversion of the core's [`crate::Status`] into `fmi2Status`. Enumerations that arrive
//! *from* the importer are taken as plain `c_int` and decoded by hand, so that an
//! out-of-range value is an error, not undefined behaviour.

#![forbid(unsafe_code)]

pub use fmi2_types::{
    CallbackAllocateMemory, CallbackFreeMemory, CallbackFunctions, CallbackLogger, Fmi2Boolean,
    Fmi2Byte, Fmi2Component, Fmi2ComponentEnvironment, Fmi2FmuState, Fmi2Integer, Fmi2Real,
    Fmi2StatusC, Fmi2StatusKind, Fmi2String, Fmi2Type, Fmi2ValueReference, Status, StepFinished,
    FMI2_CO_SIMULATION, FMI2_DO_STEP_STATUS, FMI2_FALSE, FMI2_LAST_SUCCESSFUL_TIME,
    FMI2_MODEL_EXCHANGE, FMI2_PENDING_STATUS, FMI2_TERMINATED, FMI2_TRUE,
};

use crate::boundary::Failure;

impl From<crate::Status> for Status {
    fn from(s: crate::Status) -> Status {
        match s {
            crate::Status::Ok => Status::Ok,
            crate::Status::Warning => Status::Warning,
            crate::Status::Discard => Status::Discard,
            crate::Status::Error => Status::Error,
            crate::Status::Fatal => Status::Fatal,
        }
    }
}

/// What a function that returns `fmi2Status` returns when it cannot run: fmi2Error.
impl Failure for Status {
    fn failure() -> Status {
        Status::Error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_statuses_keep_their_c_values() {
        for s in (0..5).filter_map(crate::Status::from_code) {
            assert_eq!(Status::from(s).to_c(), s as i32);
        }
    }
}
