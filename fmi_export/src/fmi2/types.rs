//! The C types of the FMI 2.0 headers, re-exported from the workspace's one definition in
//! [`fmi2_types`] (shared with the harness's loader, so exporter and importer cannot drift).
//! Enumerations that arrive *from* the importer are taken as plain `c_int` and decoded by
//! hand, so that an out-of-range value is an error, not undefined behaviour.

#![forbid(unsafe_code)]

pub use fmi2_types::{
    CallbackAllocateMemory, CallbackFreeMemory, CallbackFunctions, CallbackLogger, Fmi2Boolean,
    Fmi2Byte, Fmi2Component, Fmi2ComponentEnvironment, Fmi2FmuState, Fmi2Integer, Fmi2Real,
    Fmi2StatusC, Fmi2StatusKind, Fmi2String, Fmi2Type, Fmi2ValueReference, Status, StepFinished,
    FMI2_CO_SIMULATION, FMI2_DO_STEP_STATUS, FMI2_FALSE, FMI2_LAST_SUCCESSFUL_TIME,
    FMI2_MODEL_EXCHANGE, FMI2_PENDING_STATUS, FMI2_TERMINATED, FMI2_TRUE,
};
