//! The model as the export layer sees it: what an FMU crate implements, in terms of
//! [`Values`] and `f64` times only, whatever FMI version exports it.

#![forbid(unsafe_code)]

use crate::variable::{Values, Variable};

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
/// fmi_export::declare_variables! {
///     mod vr;
///     static VARS;
///     parameters: ();
///     Y: bool = fmi_export::Variable::output("y", fmi_export::real("", 0.0), "a Real"),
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
/// what GetFMUstate stores.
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
    /// step. Used at ExitInitializationMode, for the outputs shown in initialisation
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

    /// DoStep from `t` to `t + h`, inputs as set before the call. Must not allocate. On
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
