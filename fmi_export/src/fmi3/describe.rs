//! The FMI 3.0 model description of a [`Model`], written from the same declaration as the
//! FMI 2.0 one ([`crate::declaration::Declaration`]: the variable table, the units, the
//! descriptions, the ranges, the log categories and the default experiment), and its
//! `documentation/index.html`. The packager asks the built binary for both (through the
//! exported `fmi3rs_model_description` and `fmi3rs_documentation`), and
//! fmi3InstantiateCoSimulation compares the importer's `instantiationToken` with the token
//! derived here, so that XML and binary cannot drift.
//!
//! What FMI 3.0 writes differently:
//! - each variable is a typed element, `Float64`, `Int32` or `Boolean`, with `start` as an
//!   attribute (modes are `Int32` with `min`/`max`);
//! - the independent variable [`crate::variable::TIME`] closes ModelVariables, at the value
//!   reference after the table's last;
//! - ModelStructure lists every output as an `Output` with `dependencies=""` (it changes only
//!   in fmi3DoStep) and as an `InitialUnknown` with the value references of the parameters
//!   its initial value is computed from;
//! - `<CoSimulation>` declares `hasEventMode="false"`, `mightReturnEarlyFromDoStep="false"`,
//!   `providesIntermediateUpdate="false"`, FMU state get, set and serialisation, and the model's
//!   `canHandleVariableCommunicationStepSize`. It does not declare `fixedInternalStepSize`:
//!   that holds for neither FMU (the controller ticks at its parameter `Ts`, the plant's
//!   integrator is adaptive), and fmpy would take it as its default output interval;
//! - `instantiationToken` is derived from the FMI 3.0 text as the GUID is from the FMI 2.0 text
//!   ([`ModelDescription::content_token`]), so the two differ.

#![forbid(unsafe_code)]

use model_description::fmi3::{
    CoSimulation, ModelDescription, ModelStructure, Unknown, Variable, VariableType,
};
use model_description::Causality;

use super::Fmi3;
use crate::declaration::Declaration;
use crate::describe::{default_experiment, generation_tool, log_categories, DescribeError};
use crate::variable::Kind;
use crate::Model;

/// The instantiation token of the model `M`, derived from its FMI 3.0 model description the
/// first time it is asked for and kept for the life of the process. `export_fmi3!` emits one
/// as a `static` in every FMU crate; fmi3InstantiateCoSimulation reads it.
pub type ModelToken<M> = crate::describe::ModelToken<M, Fmi3>;

/// The FMI 3.0 model description of `M`. `generation_time` is the `generationDateAndTime` to
/// write (an xs:dateTime); it does not enter the token.
pub fn describe<M: Model>(
    generation_time: Option<&str>,
) -> Result<ModelDescription, DescribeError> {
    let info = M::INFO;
    let declaration = Declaration::of::<M, Fmi3>()?;
    let model_variables = declaration
        .variables
        .iter()
        .map(|d| {
            let v = d.variable;
            let ty = match v.kind {
                Kind::Real {
                    start, min, max, ..
                } => VariableType::Float64 {
                    unit: d.unit().map(str::to_string),
                    min,
                    max,
                    start: d.has_start.then_some(start),
                },
                Kind::Integer { start, min, max } => VariableType::Int32 {
                    min,
                    max,
                    start: d.has_start.then_some(start),
                },
                Kind::Boolean { start } => VariableType::Boolean {
                    start: d.has_start.then_some(start),
                },
            };
            Variable {
                name: v.name.to_string(),
                value_reference: d.value_reference,
                description: d.description.clone(),
                causality: v.causality,
                variability: v.variability,
                initial: d.initial,
                ty,
            }
        })
        .collect();
    let outputs = || {
        declaration
            .variables
            .iter()
            .filter(|d| d.variable.causality == Causality::Output)
    };
    let model_structure = ModelStructure {
        outputs: outputs()
            .map(|d| Unknown {
                value_reference: d.value_reference,
                dependencies: Some(Vec::new()),
            })
            .collect(),
        initial_unknowns: outputs()
            .map(|d| Unknown {
                value_reference: d.value_reference,
                dependencies: Some(d.initial_dependencies.clone()),
            })
            .collect(),
    };
    let md = ModelDescription {
        model_name: info.model_name.into(),
        instantiation_token: String::new(),
        description: Some(info.description.into()),
        version: Some(info.version.into()),
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some(generation_tool(&info)),
        generation_date_and_time: generation_time.map(str::to_string),
        variable_naming_convention: Some("flat".into()),
        co_simulation: CoSimulation {
            model_identifier: info.model_identifier.into(),
            needs_execution_tool: false,
            can_be_instantiated_only_once_per_process: false,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivatives: false,
            provides_adjoint_derivatives: false,
            can_handle_variable_communication_step_size: info
                .can_handle_variable_communication_step_size,
            max_output_derivative_order: 0,
            provides_intermediate_update: false,
            might_return_early_from_do_step: false,
            has_event_mode: false,
        },
        unit_definitions: declaration.units,
        log_categories: log_categories::<Fmi3>(),
        default_experiment: Some(default_experiment(&info)),
        model_variables,
        model_structure,
    };
    Ok(md.with_content_token())
}

/// `documentation/index.html` of the FMI 3.0 archive: the model's documentation paragraphs
/// and a table of every variable, `time` included, in FMI 3.0's words, with the token.
pub fn documentation_html<M: Model>() -> Result<String, DescribeError> {
    let token = describe::<M>(None)?.instantiation_token;
    Ok(Declaration::of::<M, Fmi3>()?.documentation_html::<M, Fmi3>(&token))
}
