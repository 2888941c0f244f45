//! The FMI 2.0 model description of a [`Model`], built from its variable table and
//! [`crate::ModelInfo`], and its `documentation/index.html`.
//!
//! This is the only way our XML comes into being: the packager asks the freshly built binary
//! for it (through the exported `fmi2rs_model_description`), and fmi2Instantiate compares the
//! importer's fmuGUID with the GUID computed here, so an XML from another build is refused.
//!
//! Choices written into every description:
//! - outputs are `initial="calculated"` and change only in fmi2DoStep, so ModelStructure/Outputs
//!   declares `dependencies=""` (no direct feedthrough) for each of them; in InitialUnknowns
//!   their dependencies are the parameters declared with [`crate::Variable::computed_from`];
//! - UnitDefinitions holds every unit used, with its SI base units;
//! - a declared `min`/`max` is written for Reals and Integers, and refused here unless finite,
//!   ordered and holding the start value; there are no TypeDefinitions (modes are Integers with
//!   a range, never Enumerations: see [`crate::Kind`]);
//! - the GUID is derived from the content ([`ModelDescription::content_guid`]).
//!
//! What does not depend on the FMI version (the declared variables with their units, range
//! checks and descriptions, the log categories, the default experiment, the generation tool
//! and time, the documentation page) comes from [`crate::declaration`] and [`crate::describe`],
//! which the FMI 3.0 description is written from too. The GUID fmi2Instantiate compares
//! with is derived once per model and process, the first time it is needed, and kept in a
//! [`ModelGuid`] that `export_fmi2!` emits as a `static` of the FMU crate.

#![forbid(unsafe_code)]

use model_description::{
    CoSimulation, ModelDescription, ModelStructure, ScalarVariable, VariableType,
};

use crate::declaration::Declaration;
use crate::describe::{
    default_experiment, generation_tool, log_categories, DescribeError, ModelToken,
};
use crate::fmi2::Fmi2;
use crate::variable::Kind;
use crate::Model;

/// The GUID of the model `M`, derived from its FMI 2.0 model description the first time it
/// is asked for and kept for the life of the process. `export_fmi2!` emits one as a `static`
/// in every FMU crate; fmi2Instantiate reads it.
pub type ModelGuid<M> = ModelToken<M, Fmi2>;

/// The model description of `M`. `generation_time` is the `generationDateAndTime` to write
/// (an xs:dateTime); it does not enter the GUID.
pub fn describe<M: Model>(
    generation_time: Option<&str>,
) -> Result<ModelDescription, DescribeError> {
    let info = M::INFO;
    let declaration = Declaration::of::<M, Fmi2>()?;
    let model_variables: Vec<ScalarVariable> = declaration
        .variables
        .iter()
        .map(|d| {
            let v = d.variable;
            let ty = match v.kind {
                Kind::Real {
                    start, min, max, ..
                } => VariableType::Real {
                    declared_type: None,
                    unit: d.unit().map(str::to_string),
                    display_unit: None,
                    min,
                    max,
                    nominal: None,
                    start: d.has_start.then_some(start),
                    derivative: None,
                },
                Kind::Integer { start, min, max } => VariableType::Integer {
                    declared_type: None,
                    min,
                    max,
                    start: d.has_start.then_some(start),
                },
                Kind::Boolean { start } => VariableType::Boolean {
                    declared_type: None,
                    start: d.has_start.then_some(start),
                },
            };
            ScalarVariable {
                name: v.name.to_string(),
                value_reference: d.value_reference,
                description: d.description.clone(),
                causality: v.causality,
                variability: v.variability,
                initial: d.initial,
                can_handle_multiple_set_per_time_instant: None,
                ty,
            }
        })
        .collect();
    // FMI 2.0 names a variable in ModelStructure by its 1-based position in ModelVariables,
    // which is its value reference plus one.
    let model_structure = ModelStructure::derive(
        &model_variables,
        |_| Some(Vec::new()),
        |sv| {
            let d = &declaration.variables[sv.value_reference as usize];
            Some(d.initial_dependencies.iter().map(|vr| vr + 1).collect())
        },
    );

    let md = ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: String::new(),
        description: Some(info.description.into()),
        author: None,
        version: Some(info.version.into()),
        copyright: None,
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some(generation_tool(&info)),
        generation_date_and_time: generation_time.map(str::to_string),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: None,
        model_exchange: None,
        co_simulation: Some(CoSimulation {
            model_identifier: info.model_identifier.into(),
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: info
                .can_handle_variable_communication_step_size,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        }),
        unit_definitions: declaration.units,
        type_definitions: Vec::new(),
        log_categories: log_categories::<Fmi2>(),
        default_experiment: Some(default_experiment(&info)),
        model_variables,
        model_structure,
    };
    Ok(md.with_content_guid())
}

/// `documentation/index.html`: the model's documentation paragraphs and a table of every
/// variable, from the same declaration as the XML, with the GUID.
pub fn documentation_html<M: Model>() -> Result<String, DescribeError> {
    let guid = describe::<M>(None)?.guid;
    Ok(Declaration::of::<M, Fmi2>()?.documentation_html::<M, Fmi2>(&guid))
}
