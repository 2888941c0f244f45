//! One typed data model of an FMI 2.0 `modelDescription.xml`, used on both sides of the
//! standard: FMU crates build a [`ModelDescription`] from their variable table and write it
//! ([`ModelDescription::to_xml`]); the harness reads third-party files into the same types
//! ([`ModelDescription::from_xml`]). Keeping one model for both directions is what makes the
//! write-read round trip testable and keeps exporter and importer from disagreeing on the
//! standard.
//!
//! The GUID of our own FMUs is derived from the content ([`ModelDescription::content_guid`]):
//! the XML written without the `guid` and `generationDateAndTime` attributes is hashed into a
//! name-based UUID, so a rebuild of the same source keeps its GUID and a binary can never ship
//! with the XML of another build.
//!
//! ModelStructure is not written by hand: [`ModelStructure::derive`] computes Outputs and
//! InitialUnknowns (1-based indices into ModelVariables) from the variables' causality and
//! `initial` attributes.
//!
//! [`ModelDescription::validate`] holds the rules of the standard that a schema cannot express
//! (causality/variability/initial combinations, start values, ModelStructure completeness,
//! units). It returns a list instead of failing on the first problem because an importer has
//! to load files from other exporters that break some of these rules, while our own tests
//! demand an empty list.
//!
//! FMI 3.0 changed the shape of the file, so its description is a model of its own beside this
//! one, [`fmi3`], sharing the units, log categories, default experiment, the writers of those
//! and the content-derived token; for now it holds what the export layer writes.
//!
//! The crate is pure data and XML: it knows nothing of the FMI C API.

pub mod fmi3;
mod guid;
mod read;
mod shape;
mod structure;
mod validate;
mod write;

#[cfg(test)]
mod test_support;

pub use read::{ReadError, ReadWarning, MAX_DEPTH};
pub use validate::{Problem, ProblemKind, Severity};

/// FMI 2.0 `causality`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 `variability`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    /// The attribute value, as the XML writes it (`calculatedParameter`).
    pub fn name(self) -> &'static str {
        write::causality_name(self)
    }
}

impl Variability {
    /// The attribute value, as the XML writes it.
    pub fn name(self) -> &'static str {
        write::variability_name(self)
    }
}

impl Initial {
    /// The attribute value, as the XML writes it.
    pub fn name(self) -> &'static str {
        write::initial_name(self)
    }
}

/// The typed part of a ScalarVariable (its single child element).
#[derive(Debug, Clone, PartialEq)]
pub enum VariableType {
    Real {
        declared_type: Option<String>,
        unit: Option<String>,
        display_unit: Option<String>,
        min: Option<f64>,
        max: Option<f64>,
        nominal: Option<f64>,
        start: Option<f64>,
        /// 1-based index of the state this variable is the derivative of (ModelExchange).
        derivative: Option<u32>,
    },
    Integer {
        declared_type: Option<String>,
        min: Option<i32>,
        max: Option<i32>,
        start: Option<i32>,
    },
    Boolean {
        declared_type: Option<String>,
        start: Option<bool>,
    },
    String {
        declared_type: Option<String>,
        start: Option<String>,
    },
    Enumeration {
        declared_type: String,
        min: Option<i32>,
        max: Option<i32>,
        start: Option<i32>,
    },
}

/// The base type of a variable, as used by the fmi2Get/Set functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

/// One `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    pub ty: VariableType,
}

/// `CoSimulation` element attributes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// `ModelExchange` element: only its model identifier matters to a co-simulation importer.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelExchange {
    pub model_identifier: String,
}

/// The exponents of the SI base units of a `BaseUnit` element, with factor and offset:
/// `value_in_base_unit = factor * value_in_unit + offset`. The default is the dimensionless
/// unit with `factor = 1` and `offset = 0`, the defaults of the standard.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
    pub offset: f64,
}

/// One `Unit` of UnitDefinitions.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    pub name: String,
    pub base_unit: Option<BaseUnit>,
}

/// One `Item` of an Enumeration type.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationItem {
    pub name: String,
    pub value: i32,
    pub description: Option<String>,
}

/// The type-specific part of a `SimpleType`.
#[derive(Debug, Clone, PartialEq)]
pub enum SimpleTypeKind {
    Real {
        quantity: Option<String>,
        unit: Option<String>,
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        quantity: Option<String>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean,
    String,
    Enumeration {
        quantity: Option<String>,
        items: Vec<EnumerationItem>,
    },
}

/// One `SimpleType` of TypeDefinitions.
#[derive(Debug, Clone, PartialEq)]
pub struct SimpleType {
    pub name: String,
    pub description: Option<String>,
    pub kind: SimpleTypeKind,
}

/// One `Category` of LogCategories.
#[derive(Debug, Clone, PartialEq)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

/// `DefaultExperiment` attributes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// One `Unknown` of ModelStructure. `index` is the 1-based position in ModelVariables (not the
/// value reference). `dependencies: None` means the attribute is absent, which the standard
/// reads as "depends on all knowns"; `Some(vec![])` is `dependencies=""`, no dependency.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub index: u32,
    pub dependencies: Option<Vec<u32>>,
    pub dependencies_kind: Option<Vec<String>>,
}

/// `ModelStructure`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

/// The whole `fmiModelDescription`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    pub number_of_event_indicators: Option<u32>,
    pub model_exchange: Option<ModelExchange>,
    pub co_simulation: Option<CoSimulation>,
    pub unit_definitions: Vec<Unit>,
    pub type_definitions: Vec<SimpleType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub model_variables: Vec<ScalarVariable>,
    pub model_structure: ModelStructure,
}

impl Default for BaseUnit {
    fn default() -> Self {
        BaseUnit {
            kg: 0,
            m: 0,
            s: 0,
            a: 0,
            k: 0,
            mol: 0,
            cd: 0,
            rad: 0,
            factor: 1.0,
            offset: 0.0,
        }
    }
}

impl VariableType {
    /// The base type used by the fmi2Get/Set functions of this variable.
    pub fn base_type(&self) -> BaseType {
        match self {
            VariableType::Real { .. } => BaseType::Real,
            VariableType::Integer { .. } => BaseType::Integer,
            VariableType::Boolean { .. } => BaseType::Boolean,
            VariableType::String { .. } => BaseType::String,
            VariableType::Enumeration { .. } => BaseType::Enumeration,
        }
    }

    /// The `declaredType` attribute, if any.
    pub fn declared_type(&self) -> Option<&str> {
        match self {
            VariableType::Real { declared_type, .. }
            | VariableType::Integer { declared_type, .. }
            | VariableType::Boolean { declared_type, .. }
            | VariableType::String { declared_type, .. } => declared_type.as_deref(),
            VariableType::Enumeration { declared_type, .. } => Some(declared_type),
        }
    }

    /// Whether a `start` attribute is present.
    pub fn has_start(&self) -> bool {
        match self {
            VariableType::Real { start, .. } => start.is_some(),
            VariableType::Integer { start, .. } | VariableType::Enumeration { start, .. } => {
                start.is_some()
            }
            VariableType::Boolean { start, .. } => start.is_some(),
            VariableType::String { start, .. } => start.is_some(),
        }
    }
}

impl SimpleTypeKind {
    /// The base type of variables declared with this type.
    pub fn base_type(&self) -> BaseType {
        match self {
            SimpleTypeKind::Real { .. } => BaseType::Real,
            SimpleTypeKind::Integer { .. } => BaseType::Integer,
            SimpleTypeKind::Boolean => BaseType::Boolean,
            SimpleTypeKind::String => BaseType::String,
            SimpleTypeKind::Enumeration { .. } => BaseType::Enumeration,
        }
    }
}

impl ScalarVariable {
    /// The `initial` attribute in effect: the declared one, or the default that the FMI 2.0
    /// table of causality x variability gives (section 2.2.7). `None` where `initial` is not
    /// defined at all (inputs, the independent variable, combinations the standard forbids).
    ///
    /// | variability \ causality | parameter | calculatedParameter | input | output | local | independent |
    /// |---|---|---|---|---|---|---|
    /// | constant   | -     | -          | - | exact      | exact      | - |
    /// | fixed      | exact | calculated | - | -          | calculated | - |
    /// | tunable    | exact | calculated | - | -          | calculated | - |
    /// | discrete   | -     | -          | - | calculated | calculated | - |
    /// | continuous | -     | -          | - | calculated | calculated | - |
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial
            .or_else(|| default_initial(self.causality, self.variability))
    }
}

/// The default `initial` of a causality/variability combination (FMI 2.0 section 2.2.7),
/// `None` where the combination has no `initial` or is not allowed.
pub fn default_initial(causality: Causality, variability: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
        (C::Parameter, V::Fixed | V::Tunable) => Some(Initial::Exact),
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => Some(Initial::Calculated),
        (C::Output | C::Local, V::Discrete | V::Continuous) => Some(Initial::Calculated),
        _ => None,
    }
}

/// The `initial` values the standard allows for a causality/variability combination (FMI 2.0
/// section 2.2.7); empty where `initial` must not be given.
pub fn allowed_initials(causality: Causality, variability: Variability) -> &'static [Initial] {
    use Causality as C;
    use Variability as V;
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) | (C::Parameter, V::Fixed | V::Tunable) => {
            &[Initial::Exact]
        }
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => {
            &[Initial::Approx, Initial::Calculated]
        }
        (C::Output | C::Local, V::Discrete | V::Continuous) => {
            &[Initial::Exact, Initial::Approx, Initial::Calculated]
        }
        _ => &[],
    }
}

/// Whether the standard allows this causality/variability combination (FMI 2.0 section 2.2.7).
pub fn is_legal_combination(causality: Causality, variability: Variability) -> bool {
    use Causality as C;
    use Variability as V;
    matches!(
        (causality, variability),
        (C::Parameter | C::CalculatedParameter, V::Fixed | V::Tunable)
            | (C::Input, V::Discrete | V::Continuous)
            | (C::Output, V::Constant | V::Discrete | V::Continuous)
            | (C::Local, _)
            | (C::Independent, V::Continuous)
    )
}

impl ModelDescription {
    /// The variable with this name, if any.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables.iter().find(|v| v.name == name)
    }

    /// The type definition (SimpleType) with this name, if any.
    pub fn simple_type(&self, name: &str) -> Option<&SimpleType> {
        self.type_definitions.iter().find(|t| t.name == name)
    }

    /// The 1-based ModelVariables index of the variable with this name, as used by
    /// `Unknown@index` and `dependencies`.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        ModelStructure::index_of(&self.model_variables, name)
    }

    /// The variable at a 1-based ModelVariables index.
    pub fn variable_at(&self, index: u32) -> Option<&ScalarVariable> {
        let position = usize::try_from(index).ok()?.checked_sub(1)?;
        self.model_variables.get(position)
    }
}
