//! The importer of FMI co-simulation FMUs: an `.fmu` archive unpacked and checked, its model
//! description read, its binary loaded, its instances wrapped in safe types, and the
//! co-simulation [`Slave`] trait through which a master drives any of them.
//!
//! Why it is a crate of its own: it holds all of the import side's `unsafe` (the C calls into
//! the FMU, the C logger shim, `dlopen`), and nothing else in the workspace has to be trusted
//! with it. The crate root denies `unsafe` and allows it for four modules only, the FFI ones:
//! [`ffi`] (the C types, the shim's functions, the function table), `library` (`dlopen` and
//! the symbol lookup), `instance` (the calls on one instance) and `log` (the logger's
//! registry of environments). Every other module forbids it, and every `unsafe` block says
//! why it is sound in a `// SAFETY:` comment.
//!
//! Why the [`Slave`] trait lives here and not in the engine: it is the importer's promise to
//! the master, and one implementation per FMI version sits beside the loader of that version
//! ([`Fmi2Slave`] for FMI 2.0, made by [`Fmu::slave`]; [`Fmi3Slave`] for FMI 3.0, made by
//! [`Fmu3::slave`]). The trait is shaped for FMI 3.0
//! already: typed get and set of every FMI 3.0 type by value references and number of values
//! (so that arrays fit), an initialisation that takes tolerance, start and stop, and a step
//! that reports termination, early return and the last successful time ([`StepEnd`]). An FMI
//! 3.0 slave can then sit beside the FMI 2.0 one without the engine changing. The same goes
//! for the words of the engine's messages: [`ValueType`] and [`FmiVersion`] name types, calls
//! and statuses as each version spells them.
//!
//! Only linux64 (FMI 2.0) and x86_64-linux (FMI 3.0) binaries are loaded: it is the one
//! platform this project builds and tests.

#![deny(unsafe_code)]

pub mod archive;
mod canary;
#[allow(unsafe_code)]
pub mod ffi;
#[allow(unsafe_code)]
pub mod ffi3;
mod fmi2;
mod fmi3;
mod fmu;
mod fmu3;
#[allow(unsafe_code)]
mod instance;
#[allow(unsafe_code)]
mod instance3;
#[allow(unsafe_code)]
mod library;
#[allow(unsafe_code)]
mod log;
mod slave;

pub use archive::{ArchiveError, Limits};
pub use fmi2::Fmi2Slave;
pub use fmi3::Fmi3Slave;
pub use fmu::{file_uri, Fmu, LoadError, LoadOptions, PLATFORM};
pub use fmu3::{Fmu3, PLATFORM3};
pub use instance::{
    CallResult, FmuState, Instance, InstanceError, InstanceOptions, LineHandler, LogLine, Status,
};
pub use instance3::{Instance3, StepOut};
pub use log::LogTap;
pub use slave::{
    Failure, FailureKind, FmiVersion, Slave, SlaveResult, StatusName, StepEnd, ValueType,
};
