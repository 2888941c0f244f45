//! The FMI 2.0 C surface: the 34 common and co-simulation functions, the FMI 2.0 model
//! description, and the `unsafe` code they need beyond the shared C mechanics of
//! [`crate::c`].
//!
//! Every `extern "C"` function of an FMU is emitted by [`export_fmi2!`](crate::export_fmi2)
//! (in [`export`]) as a one-line forwarder, generated from its C signature, to one generic
//! function of [`ffi`] or [`crate::c::state`], which
//! 1. reads the [`crate::header::Header`] behind the component pointer with a raw, unaligned
//!    read before it forms any reference, and refuses (fmi2Error) NULL, a pointer whose header
//!    is not one of ours, and an instance or FMU state of another FMU built on this layer, or
//!    one made through FMI 3.0;
//! 2. turns C arrays and strings into slices (`nvr > 0` with a NULL array: fmi2Error),
//! 3. runs the safe [`crate::Instance`] method inside the panic boundary: a panic becomes
//!    fmi2Error (NULL from fmi2Instantiate), is logged, and poisons the instance.
//!
//! The get and set functions come from one sub-macro per value type ([`value`] says how each
//! FMI 2.0 type maps onto a slot), as rust-fmi's `generate_getset_functions!` does.
//!
//! What cannot be checked, and what "`c` a live instance" means in the `# Safety` sections,
//! is said in [`crate::c`]. The files here that hold `unsafe` code are [`ffi`] and [`logger`]
//! (the variadic logger call); every other file forbids it, [`export`] included (the one
//! `unsafe` call of each forwarder is [`crate::__c_forward!`]'s). Every `unsafe`
//! block says why it is sound in a `// SAFETY:` comment.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

pub mod describe;
pub mod export;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod types;
pub mod uri;
pub mod value;

pub use describe::{describe, documentation_html, ModelGuid};
pub use instance::InstantiateArgs;
pub use logger::{escape_percent, LogCallback};

use crate::surface::{Names, Surface};
use crate::variable::Kind;
use crate::{DescribeError, Model, Status};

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
    const DECLARES_TIME: bool = false;
    type Callback = LogCallback;

    fn status_name(status: Status) -> &'static str {
        types::Status::from(status).name()
    }

    fn type_name(kind: &Kind) -> &'static str {
        kind.type_name()
    }

    fn derive_token<M: Model>() -> Result<String, DescribeError> {
        describe::<M>(None).map(|md| md.guid)
    }
}

/// An instance exported through FMI 2.0.
pub type Instance<M> = crate::Instance<M, Fmi2>;
/// An FMU state saved through FMI 2.0.
pub type Snapshot<M> = crate::snapshot::Snapshot<M, Fmi2>;
