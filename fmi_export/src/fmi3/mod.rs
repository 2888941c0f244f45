//! The FMI 3.0 C surface: all 75 functions of `fmi3Functions.h` for a co-simulation FMU
//! without event mode, clocks or arrays, the FMI 3.0 model description, and the `unsafe` code
//! they need beyond the shared C mechanics of [`crate::c`].
//!
//! It is built as the FMI 2.0 surface is, on the same core: every `extern "C"` function is a
//! one-line forwarder emitted by [`export_fmi3!`](crate::export_fmi3) to a generic body of
//! [`ffi`], [`unsupported`] or [`crate::c::state`], which checks the instance pointer's header
//! before it forms a reference, turns C arrays into slices and runs the safe
//! [`crate::Instance`] method inside the panic boundary. The model, the state machine, the
//! error policy, the snapshots and their byte format, the log categories and the per-model
//! tag are the core's; the tag's key [`Fmi3::TAG_KEY`] keeps FMI 3.0 instances and states
//! apart from FMI 2.0 ones of the same model, in memory and serialised.
//!
//! Where FMI 3.0 differs from FMI 2.0 this surface follows FMI 3.0:
//! - `fmi3Boolean` is C `bool`, one byte: every Boolean argument and value is read as its
//!   byte, non-zero being true ([`fmi3_types::Fmi3Boolean`]), never as a Rust `bool`;
//! - the logger is `(instanceEnvironment, status, category, message)`, not variadic, and may be
//!   NULL, as may the environment ([`logger`]);
//! - `resourcePath` is a file path with a trailing separator, not a URI, and may be NULL;
//! - `eventModeUsed = true` is refused: the description declares `hasEventMode="false"`;
//! - start time, stop time and tolerance arrive in fmi3EnterInitializationMode;
//! - fmi3DoStep writes all four out-arguments on every call it can, never returns early and
//!   reports an error by its status only (`terminateSimulation` says only that a discarded
//!   step cannot be continued);
//! - the get and set functions take `nValues`, which must equal the number of value
//!   references (no arrays);
//! - the independent variable `time` has a value reference of its own, the one after the
//!   table's last ([`crate::variable::time_value_reference`]); a get of it gives the FMU's
//!   time.
//!
//! Functions of the interfaces and capabilities the description does not declare log why and
//! return fmi3Error ([`unsupported`]); fmi3InstantiateModelExchange and
//! fmi3InstantiateScheduledExecution log why and return NULL. The files here that hold `unsafe`
//! code are [`ffi`], [`unsupported`] and [`logger`]; every other file forbids it.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

pub mod describe;
pub mod export;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod types;
pub mod unsupported;
pub mod value;

pub use describe::{describe, documentation_html, ModelToken};
pub use instance::{InstantiateArgs, Interface};
pub use logger::LogCallback;

use crate::surface::{Names, Surface};
use crate::variable::Kind;
use crate::{DescribeError, Model, Status};

/// The FMI 3.0 surface, as the core sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi3 {}

impl Surface for Fmi3 {
    const NAMES: Names = Names {
        standard: "FMI 3.0",
        token: "instantiationToken",
        token_kind: "instantiation token",
        fmu_state: "FMUState",
        component: "fmi3Instance",
        free_instance: "fmi3FreeInstance",
        set_debug_logging: "fmi3SetDebugLogging",
        setup_experiment: "fmi3EnterInitializationMode",
        enter_initialization_mode: "fmi3EnterInitializationMode",
        exit_initialization_mode: "fmi3ExitInitializationMode",
        terminate: "fmi3Terminate",
        reset: "fmi3Reset",
        do_step: "fmi3DoStep",
        get_fmu_state: "fmi3GetFMUState",
        set_fmu_state: "fmi3SetFMUState",
        free_fmu_state: "fmi3FreeFMUState",
        serialized_fmu_state_size: "fmi3SerializedFMUStateSize",
        serialize_fmu_state: "fmi3SerializeFMUState",
        deserialize_fmu_state: "fmi3DeserializeFMUState",
    };
    const TAG_KEY: &'static str = "fmi3";
    const DECLARES_TIME: bool = true;
    type Callback = LogCallback;

    fn status_name(status: Status) -> &'static str {
        types::Status::from(status).name()
    }

    fn type_name(kind: &Kind) -> &'static str {
        match kind {
            Kind::Real { .. } => "Float64",
            Kind::Integer { .. } => "Int32",
            Kind::Boolean { .. } => "Boolean",
        }
    }

    fn derive_token<M: Model>() -> Result<String, DescribeError> {
        describe::<M>(None).map(|md| md.instantiation_token)
    }
}

/// An instance exported through FMI 3.0.
pub type Instance<M> = crate::Instance<M, Fmi3>;
/// An FMU state saved through FMI 3.0.
pub type Snapshot<M> = crate::snapshot::Snapshot<M, Fmi3>;

#[cfg(test)]
mod tests;
