//! The typed FMI 3.0 `modelDescription.xml` of a co-simulation FMU with scalar `Float64`,
//! `Int32` and `Boolean` variables, and its writer: what the FMI 3.0 surface of the export
//! layer writes for our FMUs.
//!
//! Why beside the FMI 2.0 model and not inside it: FMI 3.0 changed the shape of the file, not
//! only its words. A variable is one typed element (`<Float64 start="..."/>`) instead of a
//! `ScalarVariable` with a typed child, the one `causality="independent"` variable is
//! required, ModelStructure lists `Output` and `InitialUnknown` elements that refer to value
//! references (FMI 2.0 used 1-based indices), and the token is `instantiationToken`. Units,
//! log categories and the default experiment are written alike, so those types and their
//! writers are FMI 2.0's ([`crate::Unit`], [`crate::LogCategory`],
//! [`crate::DefaultExperiment`]).
//!
//! The model covers what the export layer writes; reading third-party FMI 3.0 files (arrays,
//! the other numeric types, clocks, terminals) is the importer's concern, built on the same
//! module when it comes.
//!
//! The token is derived from the content as FMI 2.0's GUID is ([`ModelDescription::content_token`]):
//! a name-based UUID, in the same namespace, of the XML written with `instantiationToken`,
//! `generationDateAndTime` and `generationTool` blanked. Since the FMI 3.0 text differs from the
//! FMI 2.0 text of the same model, so do token and GUID.

mod write;

use crate::{Causality, DefaultExperiment, Initial, LogCategory, Unit, Variability};

/// The `fmiVersion` written.
pub const FMI_VERSION: &str = "3.0";

/// The type of a variable with its type-specific attributes.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableType {
    Float64 {
        unit: Option<String>,
        min: Option<f64>,
        max: Option<f64>,
        start: Option<f64>,
    },
    Int32 {
        min: Option<i32>,
        max: Option<i32>,
        start: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
}

impl VariableType {
    /// The element's name: `Float64`, `Int32` or `Boolean`.
    pub fn element_name(&self) -> &'static str {
        match self {
            VariableType::Float64 { .. } => "Float64",
            VariableType::Int32 { .. } => "Int32",
            VariableType::Boolean { .. } => "Boolean",
        }
    }
}

/// One scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub ty: VariableType,
}

/// `<CoSimulation>`. `fixedInternalStepSize` is not modelled: it is written by no FMU of this
/// workspace (fmpy would take it as its default output interval).
#[derive(Debug, Clone, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivatives: bool,
    pub provides_adjoint_derivatives: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub max_output_derivative_order: u32,
    pub provides_intermediate_update: bool,
    pub might_return_early_from_do_step: bool,
    pub has_event_mode: bool,
}

/// An `Output` or `InitialUnknown` of ModelStructure: the unknown's value reference and those
/// of the knowns it depends on (`None`: the attribute is omitted, "depends on all knowns").
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub value_reference: u32,
    pub dependencies: Option<Vec<u32>>,
}

/// `<ModelStructure>` of a co-simulation FMU without continuous states or event indicators.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

/// The whole `fmiModelDescription` (`fmiVersion` is [`FMI_VERSION`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub model_name: String,
    pub instantiation_token: String,
    pub description: Option<String>,
    pub version: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    pub co_simulation: CoSimulation,
    pub unit_definitions: Vec<Unit>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub model_variables: Vec<Variable>,
    pub model_structure: ModelStructure,
}

impl ModelDescription {
    /// The complete `modelDescription.xml` (UTF-8, with XML declaration, indented by two
    /// spaces), a function of the data alone.
    pub fn to_xml(&self) -> String {
        xml_base::write::document(|w| write::write_document(w, self))
    }

    /// The token derived from the content, `{xxxxxxxx-xxxx-5xxx-xxxx-xxxxxxxxxxxx}`:
    /// independent of the current `instantiation_token`, `generation_date_and_time` and
    /// `generation_tool` (the build id of the maths, which changes with every edit of it).
    pub fn content_token(&self) -> String {
        let mut blank = self.clone();
        blank.instantiation_token = String::new();
        blank.generation_date_and_time = None;
        blank.generation_tool = None;
        crate::guid::content_uuid(&blank.to_xml())
    }

    /// The same description with `instantiation_token` set to
    /// [`ModelDescription::content_token`].
    pub fn with_content_token(mut self) -> Self {
        self.instantiation_token = self.content_token();
        self
    }
}
