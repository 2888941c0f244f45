//! The FMI 2.0 co-simulation export layer shared by every FMU crate of the workspace.
//!
//! An FMU crate writes its model as plain Rust: a variable table
//! ([`declare_variables!`]), a [`ModelInfo`], and an implementation of [`Model`] whose methods
//! see only [`Values`] and `f64` times. One line, `fmi2::export_fmi2!(MyModel);`, then emits
//! the 34 `extern "C"` functions of the standard inside that crate (a `#[no_mangle]` function
//! defined in a dependency rlib is not reliably exported from a cdylib) plus two functions the
//! packager uses to read the model description and documentation out of the very binary it
//! ships, so XML and binary cannot drift.
//!
//! Everything that touches raw pointers lives in [`ffi`], the only module allowed `unsafe`
//! code (the export macro included; every other module forbids it); the generic instance
//! logic in [`instance`] is safe Rust and is what the in-process tests drive. The state
//! machine and the error policy are one table in [`machine`]. Every entry point runs inside a
//! panic boundary: a panic becomes fmi2Error (NULL from fmi2Instantiate) and poisons the
//! instance. [`ffi`] also documents the C contract: the header that every instance and FMU
//! state starts with, and what cannot be checked (a pointer to freed memory).
//!
//! There is no global mutable state (the GUID of each model is a write-once cache): each
//! instance owns its values, its model, its copy of the callbacks and its instance name, so
//! any number of instances coexist in one process.

#![deny(unsafe_code)]

pub mod describe;
// The one module with `unsafe` code: the C boundary.
#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod machine;
pub mod snapshot;
pub mod types;
pub mod uri;
pub mod variable;

pub use describe::{describe, documentation_html, DescribeError};
pub use instance::Instance;
pub use logger::{Category, Logger};
pub use machine::State;
pub use param_table;
pub use types::Status;
pub use variable::{
    boolean, integer, integer_in, real, real_in, DeclaredRange, Kind, SlotType, Value, Values,
    Variable, Vr,
};

/// What the model description says about the model apart from its variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// The `modelIdentifier`: the name of the shared library and of the `.fmu`.
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub can_handle_variable_communication_step_size: bool,
    pub default_start_time: f64,
    pub default_stop_time: f64,
    pub default_step_size: f64,
    /// Written to `generationTool` (not part of the GUID's input): the build id of the maths
    /// crate the model is made of, so that a consumer linking that crate can refuse an FMU
    /// built from other maths.
    pub build_id: &'static str,
    /// Paragraphs for `documentation/index.html` (plain text; blank lines separate paragraphs).
    pub documentation: &'static str,
}

/// How a step ended when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The step reached `t + h`.
    Complete,
    /// The model could not go on: it stopped at `last_successful_time` (absolute time), and
    /// cannot be continued when `terminated` is true.
    Discard {
        last_successful_time: f64,
        terminated: bool,
        reason: &'static str,
    },
}

/// Why a step was refused or failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The arguments are wrong (for example a step size the model cannot take); the model has
    /// changed nothing and the instance stays in stepComplete.
    Usage(String),
    /// The computation failed; the instance moves to the error state.
    Model(String),
}

/// A non-physical or inconsistent parameter set. `message` names the variable and its value;
/// `variable` is the name alone, for programs.
///
/// ```compile_fail
/// // Using a variable as another type than declared is a compile error.
/// fmi2::declare_variables! {
///     mod vr;
///     static VARS;
///     parameters: ();
///     Y: bool = fmi2::Variable::output("y", fmi2::real("", 0.0), "a Real"),
/// }
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ParameterError {
    pub variable: &'static str,
    pub message: String,
}

/// A model as the export layer sees it.
///
/// The layer owns the [`Values`] (every variable, indexed by value reference) and passes them
/// in; the model owns whatever it derives from them (filters, integrator state). `Clone` is
/// what fmi2GetFMUstate stores.
///
/// Parameters are prepared once: [`Model::prepare`] validates them and builds the model, and
/// a retune is validated and built by [`Model::prepare_retune`] and then applied by
/// [`Model::apply_retune`], which cannot fail. No model exists before initialisation.
pub trait Model: Clone + Send + Sized + 'static {
    /// Everything but the variables.
    const INFO: ModelInfo;
    /// The variable table; a value reference is a position in it.
    const VARIABLES: &'static [Variable];
    /// What a checked change of tunable parameters builds, ready to apply.
    type Tuning;

    /// Validate every parameter in `values` and build the model from them, before its first
    /// step. Used at fmi2ExitInitializationMode, for the outputs shown in initialisation
    /// mode, and to restore an FMU state.
    fn prepare(values: &Values) -> Result<Self, ParameterError>;

    /// Write the outputs the model shows now into `values` (after [`Model::prepare`], the
    /// initial outputs).
    fn write_outputs(&self, values: &mut Values);

    /// Tunable parameters are to change between steps to `values`: validate them and build
    /// what they define, changing nothing. Must not allocate on success.
    fn prepare_retune(&self, values: &Values) -> Result<Self::Tuning, ParameterError>;

    /// Apply a prepared retune. Must not allocate.
    fn apply_retune(&mut self, tuning: Self::Tuning);

    /// fmi2DoStep from `t` to `t + h`, inputs as set before the call. Must not allocate. On
    /// [`StepError::Usage`] the model must have changed nothing.
    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<StepOutcome, StepError>;

    /// Number of `f64` words of [`Model::save_state`].
    fn state_len(&self) -> usize;
    /// The model's internal state (everything not in [`Values`]) as `state_len()` words.
    fn save_state(&self, out: &mut [f64]);
    /// Load [`Model::save_state`] words into a freshly prepared model, so that it continues
    /// bit-identically.
    fn load_state(&mut self, words: &[f64]) -> Result<(), String>;
}
