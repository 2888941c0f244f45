//! The importer of FMI co-simulation FMUs: an `.fmu` archive unpacked and checked, its model
//! description read, its binary loaded, and its instances wrapped in safe types.
//!
//! Why it is a crate of its own: it holds all of the import side's `unsafe` (the C calls into
//! the FMU, the C logger shim, `dlopen`), and nothing else in the workspace has to be trusted
//! with it. The crate root denies `unsafe` and allows it for four modules only, the FFI ones:
//! [`ffi`] (the C types, the shim's functions, the function table), `library` (`dlopen` and
//! the symbol lookup), `instance` (the calls on one instance) and `log` (the logger's
//! registry of environments). Every other module forbids it, and every `unsafe` block says
//! why it is sound in a `// SAFETY:` comment.
//!
//! Only linux64 binaries are loaded: it is the one platform this project builds and tests.

#![deny(unsafe_code)]

pub mod archive;
#[allow(unsafe_code)]
pub mod ffi;
mod fmu;
#[allow(unsafe_code)]
mod instance;
#[allow(unsafe_code)]
mod library;
#[allow(unsafe_code)]
mod log;

pub use archive::{ArchiveError, Limits};
pub use fmu::{file_uri, Fmu, LoadError, LoadOptions, PLATFORM};
pub use instance::{
    CallResult, FmuState, Instance, InstanceError, InstanceOptions, LineHandler, LogLine, Status,
};
pub use log::LogTap;
