//! The FMI co-simulation export layer shared by every FMU crate of the workspace: a core that
//! knows no FMI version, and one C surface per FMI version beside it, FMI 2.0's and FMI 3.0's.
//!
//! An FMU crate writes its model as plain Rust: a variable table
//! ([`declare_variables!`]), a [`ModelInfo`], and an implementation of [`Model`] whose methods
//! see only [`Values`] and `f64` times. One line, `fmi_export::export_fmi2!(MyModel);`, then
//! emits the 34 `extern "C"` functions of FMI 2.0 inside that crate (a `#[no_mangle]` function
//! defined in a dependency rlib is not reliably exported from a cdylib), and one more,
//! `fmi_export::export_fmi3!(MyModel);`, the 75 of FMI 3.0; each adds two functions the
//! packager uses to read that version's model description and documentation out of the very
//! binary it ships, so XML and binary cannot drift. The two sets of symbols are apart by their
//! prefixes, so one shared library serves both archives of a model with the same machine code.
//!
//! Why it is cut so. Most of an FMU's behaviour is the same in FMI 2.0 and FMI 3.0: the
//! model, the variable table and what a description declares of it ([`declaration`]), the
//! state machine and its error policy, FMU-state snapshots and their byte format, the log
//! categories, the panic boundary and the per-model tag that keeps the objects of two FMUs (or
//! of two FMI versions of one) in one process apart. That is the core, the modules at this
//! level: safe Rust, each forbidding `unsafe`, written against the [`Surface`] contract for
//! the few things a version decides (the names in messages and of types, the importer's
//! logger, the tag's key, whether an independent variable is declared, how the token is
//! derived). What differs is the C surface: the signatures, the C types, the callbacks, the
//! model description's XML. [`fmi2`] is FMI 2.0's and [`fmi3`] FMI 3.0's; the C mechanics they
//! share (the instance box and its header check, the guarded access, the FMU-state functions,
//! the forwarder macro) are [`c`]. These three are the only places the export side writes
//! `unsafe`.
//!
//! A third surface would be a module beside them that provides a marker type implementing
//! [`Surface`], its value types ([`surface::ValueType`]), the bodies of its C functions over
//! [`c`] and the core's [`Instance`], its model description from a
//! [`declaration::Declaration`], and its export macro over [`__c_forward!`].
//!
//! There is no global mutable state (the token of each model and version is a write-once
//! cache): each instance owns its values, its model, its copy of the callbacks and its instance
//! name, so any number of instances coexist in one process.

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
// The FMI 3.0 C surface.
#[allow(unsafe_code)]
pub mod fmi3;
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
