//! Reader of FMI 3.0 `modelDescription.xml` files from any exporter, for the importer: every
//! value type, arrays with their `Dimension`s, start values (arrays too), the five
//! causalities of FMI 2.0 plus `structuralParameter`, ModelStructure by value references,
//! `<CoSimulation>` with all its flags, and `instantiationToken`.
//!
//! Why a model of its own beside [`super::ModelDescription`]: that one is what our export
//! layer writes (scalar Float64, Int32 and Boolean), this one is what third-party FMUs hold.
//! A test reads the written one back through this reader and finds the same data.
//!
//! It is built on the FMI 2.0 reader's parts: the same element tree and hostile-input limits
//! ([`crate::MAX_DEPTH`], forbidden characters, no stray text), the same attribute parsers
//! (xs:double spells `INF`, `-INF`, `NaN` only) and the same schema walker with FMI 3.0's
//! tables ([`shape`]). Errors are [`ReadError`]s naming element and line.
//!
//! Refused, because this importer cannot run it: an FMU without `<CoSimulation>` (model
//! exchange or scheduled execution only), and clocks (a `<Clock>` variable, a variable with
//! `clocks`, a `ClockedState`). Each is named with its line.

mod shape;
mod variables;
mod view;

use xml_base::Element;

use crate::read::context::Ctx;
use crate::read::{header, ReadError, ReadWarning};
use crate::{DefaultExperiment, Initial, LogCategory};

pub use variables::{parse_values, Causality, Dimension, Type, Values, Variable};
pub use view::Fmi2View;

/// `<CoSimulation>`: every attribute of FMI 3.0's schema but `modelIdentifier`'s source files.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivatives: bool,
    pub provides_adjoint_derivatives: bool,
    pub provides_per_element_dependencies: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub max_output_derivative_order: u32,
    pub provides_intermediate_update: bool,
    pub might_return_early_from_do_step: bool,
    pub can_return_early_after_intermediate_update: bool,
    /// fmpy's default output interval when the DefaultExperiment has no `stepSize`.
    pub fixed_internal_step_size: Option<f64>,
    pub has_event_mode: bool,
    pub provides_evaluate_discrete_states: bool,
}

/// An `Output`, `ContinuousStateDerivative`, `InitialUnknown` or `EventIndicator`: the
/// unknown's value reference and those of the knowns it depends on (`None`: the attribute is
/// absent, "depends on all knowns").
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub value_reference: u32,
    pub dependencies: Option<Vec<u32>>,
    pub dependencies_kind: Option<Vec<String>>,
}

/// `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub continuous_state_derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    pub event_indicators: Vec<Unknown>,
}

/// One `Item` of an `EnumerationType`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationItem {
    pub name: String,
    pub value: i64,
}

/// An `EnumerationType` of TypeDefinitions (the other types are not needed to run an FMU).
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationType {
    pub name: String,
    pub items: Vec<EnumerationItem>,
}

/// A whole FMI 3.0 `fmiModelDescription` of a co-simulation FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    pub fmi_version: String,
    pub model_name: String,
    pub instantiation_token: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    /// The model identifier of `<ModelExchange>`, when the FMU has that interface too.
    pub model_exchange: Option<String>,
    pub co_simulation: CoSimulation,
    pub enumeration_types: Vec<EnumerationType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub model_variables: Vec<Variable>,
    pub model_structure: ModelStructure,
}

impl Description {
    /// Reads an FMI 3.0 model description, dropping the warnings.
    pub fn from_xml(xml: &str) -> Result<Description, ReadError> {
        Self::from_xml_with_warnings(xml).map(|(d, _)| d)
    }

    /// Reads an FMI 3.0 model description and lists what FMI 3.0 does not define where it
    /// appears, which the reader ignored.
    pub fn from_xml_with_warnings(xml: &str) -> Result<(Description, Vec<ReadWarning>), ReadError> {
        let root = xml_base::parse(xml, &crate::read::TREE).map_err(crate::read::tree_error)?;
        Self::from_tree(&root)
    }

    pub(crate) fn from_tree(root: &Element) -> Result<(Description, Vec<ReadWarning>), ReadError> {
        let mut warnings = Vec::new();
        if root.name == "fmiModelDescription" {
            crate::shape::check_against(root, &shape::ROOT, "FMI 3.0", &mut warnings)?;
        }
        let d = read_root(root)?;
        crate::read::cut_warnings(&mut warnings);
        Ok((d, warnings))
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.model_variables.iter().find(|v| v.name == name)
    }

    /// The variable with this value reference.
    pub fn by_value_reference(&self, vr: u32) -> Option<&Variable> {
        self.model_variables
            .iter()
            .find(|v| v.value_reference == vr)
    }

    /// The sizes of a variable's dimensions, a structural parameter's taken from its start
    /// value; empty for a scalar. Checked by the reader for every variable, so `None` only
    /// for a variable not of this description.
    pub fn shape(&self, v: &Variable) -> Option<Vec<usize>> {
        v.dimensions
            .iter()
            .map(|d| match *d {
                Dimension::Fixed(n) => usize::try_from(n).ok(),
                Dimension::Parameter(vr) => match &self.by_value_reference(vr)?.start {
                    Some(Values::UInt64(s)) if s.len() == 1 => usize::try_from(s[0]).ok(),
                    _ => None,
                },
            })
            .collect()
    }

    /// The number of values of a variable: the product of its dimensions, 1 for a scalar.
    pub fn size(&self, v: &Variable) -> Option<usize> {
        self.shape(v)?
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(d))
    }
}

/// The largest array the reader accepts, in elements: a structural parameter of 2^64 must
/// not make the importer allocate for it.
pub const MAX_ARRAY_SIZE: usize = 1 << 24;

fn read_root(root: &Element) -> Result<Description, ReadError> {
    if root.name != "fmiModelDescription" {
        return Err(ReadError::WrongRoot {
            line: root.line,
            found: root.name.clone(),
        });
    }
    let c = Ctx::plain(root);
    let fmi_version = c.req_str("fmiVersion")?;
    if fmi_version.trim() != "3.0" {
        return Err(ReadError::UnsupportedVersion {
            found: fmi_version,
            expected: "FMI 3.0 (expected \"3.0\")",
        });
    }
    let Some(cs) = root.child("CoSimulation") else {
        let others: Vec<&str> = ["ModelExchange", "ScheduledExecution"]
            .into_iter()
            .filter(|n| root.child(n).is_some())
            .collect();
        let has = if others.is_empty() {
            "no interface at all".to_string()
        } else {
            others.join(" and ")
        };
        return Err(ReadError::Unsupported {
            line: root.line,
            what: format!(
                "the FMU has no <CoSimulation> interface ({has}); only co-simulation FMUs can be run"
            ),
        });
    };
    let co_simulation = co_simulation(cs)?;
    let model_variables = match root.child("ModelVariables") {
        Some(list) => variables::model_variables(list)?,
        None => Vec::new(),
    };
    let d = Description {
        fmi_version,
        model_name: c.req_str("modelName")?,
        instantiation_token: c.req_str("instantiationToken")?,
        description: c.opt_str("description"),
        author: c.opt_str("author"),
        version: c.opt_str("version"),
        generation_tool: c.opt_str("generationTool"),
        generation_date_and_time: c.opt_str("generationDateAndTime"),
        variable_naming_convention: c.opt_str("variableNamingConvention"),
        model_exchange: root
            .child("ModelExchange")
            .map(|el| Ctx::plain(el).req_str("modelIdentifier"))
            .transpose()?,
        co_simulation,
        enumeration_types: match root.child("TypeDefinitions") {
            Some(list) => list
                .children_named("EnumerationType")
                .map(enumeration_type)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        log_categories: header::log_categories(root)?,
        default_experiment: header::default_experiment(root)?,
        model_variables,
        model_structure: match root.child("ModelStructure") {
            Some(el) => model_structure(el)?,
            None => ModelStructure::default(),
        },
    };
    variables::check_references(&d)?;
    Ok(d)
}

fn co_simulation(el: &Element) -> Result<CoSimulation, ReadError> {
    let c = Ctx::plain(el);
    Ok(CoSimulation {
        model_identifier: c.req_str("modelIdentifier")?,
        needs_execution_tool: c.bool_or_false("needsExecutionTool")?,
        can_be_instantiated_only_once_per_process: c
            .bool_or_false("canBeInstantiatedOnlyOncePerProcess")?,
        can_get_and_set_fmu_state: c.bool_or_false("canGetAndSetFMUState")?,
        can_serialize_fmu_state: c.bool_or_false("canSerializeFMUState")?,
        provides_directional_derivatives: c.bool_or_false("providesDirectionalDerivatives")?,
        provides_adjoint_derivatives: c.bool_or_false("providesAdjointDerivatives")?,
        provides_per_element_dependencies: c.bool_or_false("providesPerElementDependencies")?,
        can_handle_variable_communication_step_size: c
            .bool_or_false("canHandleVariableCommunicationStepSize")?,
        max_output_derivative_order: c.opt_u32("maxOutputDerivativeOrder")?.unwrap_or(0),
        provides_intermediate_update: c.bool_or_false("providesIntermediateUpdate")?,
        might_return_early_from_do_step: c.bool_or_false("mightReturnEarlyFromDoStep")?,
        can_return_early_after_intermediate_update: c
            .bool_or_false("canReturnEarlyAfterIntermediateUpdate")?,
        fixed_internal_step_size: c.opt_f64("fixedInternalStepSize")?,
        has_event_mode: c.bool_or_false("hasEventMode")?,
        provides_evaluate_discrete_states: c.bool_or_false("providesEvaluateDiscreteStates")?,
    })
}

fn enumeration_type(el: &Element) -> Result<EnumerationType, ReadError> {
    let c = Ctx::plain(el);
    let name = c.req_str("name")?;
    let items = el
        .children_named("Item")
        .enumerate()
        .map(|(i, item)| {
            let c = Ctx::new(
                item,
                format!("Item #{} of EnumerationType \"{name}\"", i + 1),
            );
            Ok(EnumerationItem {
                name: c.req_str("name")?,
                value: c.req("value", |s| s.trim().parse().ok(), "a 64-bit integer")?,
            })
        })
        .collect::<Result<_, ReadError>>()?;
    Ok(EnumerationType { name, items })
}

fn model_structure(el: &Element) -> Result<ModelStructure, ReadError> {
    if let Some(clocked) = el.child("ClockedState") {
        return Err(ReadError::Unsupported {
            line: clocked.line,
            what: "<ClockedState> in <ModelStructure>: clocks are not supported".into(),
        });
    }
    let unknowns = |name: &str| -> Result<Vec<Unknown>, ReadError> {
        el.children_named(name)
            .enumerate()
            .map(|(i, u)| {
                let c = Ctx::new(u, format!("ModelStructure/{name} #{}", i + 1));
                Ok(Unknown {
                    value_reference: c.req(
                        "valueReference",
                        crate::read::context::parse_u32,
                        "an unsigned 32-bit integer",
                    )?,
                    dependencies: c.opt(
                        "dependencies",
                        crate::read::context::parse_u32_list,
                        "a list of unsigned 32-bit integers",
                    )?,
                    dependencies_kind: c.opt(
                        "dependenciesKind",
                        crate::read::context::parse_token_list,
                        "a list",
                    )?,
                })
            })
            .collect()
    };
    Ok(ModelStructure {
        outputs: unknowns("Output")?,
        continuous_state_derivatives: unknowns("ContinuousStateDerivative")?,
        initial_unknowns: unknowns("InitialUnknown")?,
        event_indicators: unknowns("EventIndicator")?,
    })
}

/// The `initial` in effect for an FMI 3.0 variable: the declared one, or the default of FMI
/// 3.0's table (section 2.4.7.5), which is FMI 2.0's with structural parameters as
/// parameters.
pub fn effective_initial(v: &Variable) -> Option<Initial> {
    v.initial.or_else(|| {
        let causality = match v.causality {
            Causality::StructuralParameter | Causality::Parameter => crate::Causality::Parameter,
            Causality::CalculatedParameter => crate::Causality::CalculatedParameter,
            Causality::Input => crate::Causality::Input,
            Causality::Output => crate::Causality::Output,
            Causality::Local => crate::Causality::Local,
            Causality::Independent => crate::Causality::Independent,
        };
        crate::default_initial(causality, v.variability)
    })
}

#[cfg(test)]
mod tests;
