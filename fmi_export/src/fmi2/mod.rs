//! The FMI 2.0 C surface: the 34 common and co-simulation functions, the FMI 2.0 model
//! description, and all of the export side's `unsafe` code.
//!
//! Every `extern "C"` function of an FMU is emitted by [`export_fmi2!`](crate::export_fmi2)
//! (in [`export`]) as a one-line forwarder, generated from its C signature, to one generic
//! function of [`ffi`] or [`state`], which
//! 1. reads the [`crate::header::Header`] behind the component pointer with a raw, unaligned
//!    read before it forms any reference, and refuses (fmi2Error) NULL, a pointer whose header
//!    is not one of ours, and an instance or FMU state of another FMU built on this layer;
//! 2. turns C arrays and strings into slices (`nvr > 0` with a NULL array: fmi2Error),
//! 3. runs the safe [`crate::Instance`] method inside the panic boundary: a panic becomes
//!    fmi2Error (NULL from fmi2Instantiate), is logged, and poisons the instance.
//!
//! The get and set functions come from one sub-macro per value type ([`value`] says how each
//! FMI 2.0 type maps onto a slot), as rust-fmi's `generate_getset_functions!` does.
//!
//! # What cannot be checked
//!
//! The header check needs a pointer to readable memory. A pointer to freed memory (an
//! instance after fmi2FreeInstance, a state after fmi2FreeFMUstate) or to anything that is
//! not an object of ours cannot be recognised: passing one is the caller's error, and what
//! then happens is undefined. The FMI 2.0 standard makes the same demand of the importer.
//!
//! In the `# Safety` sections, "`c` a live instance" means what [`raw::instance_ptr`] asks:
//! NULL, a live instance of any FMU built on this layer, or other readable memory of at least
//! the size of a header; a state likewise (as [`state::state_at`]).
//!
//! The files that hold `unsafe` code are [`raw`] (the version-free C mechanics: headers,
//! arrays, strings, the instance box and the guarded access to it, which an FMI 3.0 surface
//! uses as they are), [`ffi`], [`state`], [`logger`] (the variadic logger call) and
//! [`export`]; every other file forbids it. Every `unsafe` block says why it is sound in a
//! `// SAFETY:` comment.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

pub mod describe;
pub mod export;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod raw;
pub mod state;
pub mod types;
pub mod uri;
pub mod value;

pub use describe::{describe, documentation_html, ModelGuid};
pub use instance::InstantiateArgs;
pub use logger::{escape_percent, LogCallback};

use crate::surface::{Names, Surface};
use crate::Status;

/// The FMI 2.0 surface, as the core sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2 {}

impl Surface for Fmi2 {
    const NAMES: Names = Names {
        standard: "FMI 2.0",
        token: "fmuGUID",
        token_kind: "GUID",
        fmu_state: "FMUstate",
        component: "fmi2Component",
        instantiate: "fmi2Instantiate",
        free_instance: "fmi2FreeInstance",
        set_debug_logging: "fmi2SetDebugLogging",
        setup_experiment: "fmi2SetupExperiment",
        enter_initialization_mode: "fmi2EnterInitializationMode",
        exit_initialization_mode: "fmi2ExitInitializationMode",
        terminate: "fmi2Terminate",
        reset: "fmi2Reset",
        do_step: "fmi2DoStep",
        get_fmu_state: "fmi2GetFMUstate",
        set_fmu_state: "fmi2SetFMUstate",
        free_fmu_state: "fmi2FreeFMUstate",
        serialized_fmu_state_size: "fmi2SerializedFMUstateSize",
        serialize_fmu_state: "fmi2SerializeFMUstate",
        deserialize_fmu_state: "fmi2DeSerializeFMUstate",
    };
    const TAG_KEY: &'static str = "";
    type Callback = LogCallback;

    fn status_name(status: Status) -> &'static str {
        types::Status::from(status).name()
    }
}

/// An instance exported through FMI 2.0.
pub type Instance<M> = crate::Instance<M, Fmi2>;
/// An FMU state saved through FMI 2.0.
pub type Snapshot<M> = crate::snapshot::Snapshot<M, Fmi2>;
