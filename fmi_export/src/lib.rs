//! The FMI co-simulation export layer shared by every FMU crate of the workspace: a core that
//! knows no FMI version, and one C surface per FMI version beside it.
//!
//! An FMU crate writes its model as plain Rust: a variable table
//! ([`declare_variables!`]), a [`ModelInfo`], and an implementation of [`Model`] whose methods
//! see only [`Values`] and `f64` times. One line, `fmi_export::export_fmi2!(MyModel);`, then
//! emits the 34 `extern "C"` functions of FMI 2.0 inside that crate (a `#[no_mangle]` function
//! defined in a dependency rlib is not reliably exported from a cdylib) plus two functions the
//! packager uses to read the model description and documentation out of the very binary it
//! ships, so XML and binary cannot drift.
//!
//! Why it is cut in two. Most of an FMU's behaviour is the same in FMI 2.0 and FMI 3.0: the
//! model, the variable table, the state machine and its error policy, FMU-state snapshots and
//! their byte format, the log categories, the panic boundary and the per-model tag that keeps
//! the objects of two FMUs in one process apart. That is the core, the modules at this level:
//! safe Rust, each forbidding `unsafe`, written against the [`Surface`] contract for the few
//! things a version decides (the names in messages, the importer's logger, the tag's key).
//! What differs is the C surface: the signatures, the C types, the callbacks, the model
//! description's XML. [`fmi2`] is FMI 2.0's, and the only place the export side writes
//! `unsafe` (its export macro included); an FMI 3.0 surface is a sibling module `fmi3` that
//! implements [`Surface`] and reuses everything above.
//!
//! # Adding a surface
//!
//! A surface for another FMI version is a module beside [`fmi2`] that provides:
//! - a marker type implementing [`Surface`]: the [`Names`] its messages use, a non-empty
//!   `TAG_KEY` (so its instances and states, in memory and serialised, are refused by the
//!   other surface and the other's by it), its logger as a [`LogCallback`] (FMI 3.0's takes
//!   the message as it is: [`logger::plain_text`]) and its status names;
//! - its value types, as [`fmi2::value`] lists FMI 2.0's, each converting between a C element
//!   and a [`SlotType`] for [`Instance::get_values`] and [`Instance::set_values`];
//! - the bodies of its C functions over [`fmi2::raw`] (instance box, header check, guarded
//!   access, FreeInstance, C arrays) and [`fmi2::state`] (the FMU-state functions), which are
//!   generic over the surface, and over the core's [`Instance`];
//! - its model description, from the variable table and the version-free parts of
//!   [`describe`], and its export macro.
//!
//! There is no global mutable state (the GUID of each model is a write-once cache): each
//! instance owns its values, its model, its copy of the callbacks and its instance name, so
//! any number of instances coexist in one process.

#![deny(unsafe_code)]

pub mod boundary;
// The C mechanics both surfaces share.
#[allow(unsafe_code)]
pub mod c;
pub mod declaration;
pub mod describe;
// The FMI 2.0 C surface.
#[allow(unsafe_code)]
pub mod fmi2;
pub mod header;
pub mod instance;
pub mod logger;
pub mod machine;
pub mod model;
pub mod snapshot;
pub mod status;
pub mod surface;
pub mod variable;

pub use describe::DescribeError;
pub use instance::{Instance, InstantiateArgs, LastStep};
pub use logger::{Category, LogCallback, Logger};
pub use machine::State;
pub use model::{Model, ModelInfo, ParameterError, StepError, StepOutcome};
pub use param_table;
pub use status::Status;
pub use surface::{Names, Surface};
pub use variable::{
    boolean, integer, integer_in, real, real_in, DeclaredRange, Kind, SlotType, Value, Values,
    Variable, Vr,
};
