//! An FMI 3.0 description seen through FMI 2.0's model: the scalar variables whose types
//! FMI 2.0 has (Float64 as Real, Int32 as Integer, Boolean, String), with ModelStructure by
//! 1-based indices. The engine resolves names, causalities, start values and feedthrough of
//! an FMI 3.0 FMU through it, so that a TOML system or an SSP takes FMI 3.0 FMUs with the
//! resolution FMI 2.0 FMUs have; the variables left out (the other types, arrays,
//! structural parameters) are listed so that a name among them is refused by what it is.

use super::{effective_initial, Causality, Description, Type, Values, Variable};
use crate::{
    Causality as C2, CoSimulation, ModelDescription, ModelStructure, ScalarVariable, Unknown,
    VariableType,
};

/// The view, and one line for each variable left out of it, naming its type.
#[derive(Debug, Clone, PartialEq)]
pub struct Fmi2View {
    pub model_description: ModelDescription,
    /// `(name, why)`: `Float32`, `Int64[3]`, `structural parameter`.
    pub left_out: Vec<(String, String)>,
}

fn causality(c: Causality) -> Option<C2> {
    Some(match c {
        Causality::StructuralParameter => return None,
        Causality::Parameter => C2::Parameter,
        Causality::CalculatedParameter => C2::CalculatedParameter,
        Causality::Input => C2::Input,
        Causality::Output => C2::Output,
        Causality::Local => C2::Local,
        Causality::Independent => C2::Independent,
    })
}

/// The FMI 2.0 typed part of a scalar of a type FMI 2.0 has, with its start.
fn variable_type(v: &Variable) -> Option<VariableType> {
    Some(match (v.ty, &v.start) {
        (Type::Float64, start) => VariableType::Real {
            declared_type: None,
            unit: v.unit.clone(),
            display_unit: None,
            min: None,
            max: None,
            nominal: None,
            start: match start {
                Some(Values::Float64(x)) => x.first().copied(),
                _ => None,
            },
            derivative: None,
        },
        (Type::Int32, start) => VariableType::Integer {
            declared_type: None,
            min: None,
            max: None,
            start: match start {
                Some(Values::Int32(x)) => x.first().copied(),
                _ => None,
            },
        },
        (Type::Boolean, start) => VariableType::Boolean {
            declared_type: None,
            start: match start {
                Some(Values::Boolean(x)) => x.first().copied(),
                _ => None,
            },
        },
        (Type::String, start) => VariableType::String {
            declared_type: None,
            start: match start {
                Some(Values::String(x)) => x.first().cloned(),
                _ => None,
            },
        },
        _ => return None,
    })
}

impl Description {
    /// The FMI 2.0 view of this description (see the module documentation).
    pub fn fmi2_view(&self) -> Fmi2View {
        let mut variables = Vec::new();
        let mut left_out = Vec::new();
        for v in &self.model_variables {
            let typed = if v.is_array() { None } else { variable_type(v) };
            match (causality(v.causality), typed) {
                (Some(c), Some(ty)) => {
                    variables.extend(std::iter::once(&v.name).chain(&v.aliases).map(|name| {
                        ScalarVariable {
                            name: name.clone(),
                            value_reference: v.value_reference,
                            description: v.description.clone(),
                            causality: c,
                            variability: v.variability,
                            // FMI 2.0 gives inputs no initial (FMI 3.0 calls theirs exact); the
                            // others keep theirs, whose defaults are FMI 2.0's.
                            initial: match c {
                                C2::Input | C2::Independent => None,
                                _ => effective_initial(v),
                            },
                            can_handle_multiple_set_per_time_instant: None,
                            ty: ty.clone(),
                        }
                    }))
                }
                (None, _) => left_out.push((v.name.clone(), "structural parameter".into())),
                (_, None) => {
                    let shape = match self.shape(v) {
                        Some(s) if !s.is_empty() => format!(
                            "[{}]",
                            s.iter()
                                .map(|n| n.to_string())
                                .collect::<Vec<_>>()
                                .join(",")
                        ),
                        _ => String::new(),
                    };
                    left_out.push((v.name.clone(), format!("{}{shape}", v.ty.name())))
                }
            }
        }
        let index_of = |vr: u32| {
            variables
                .iter()
                .position(|s| s.value_reference == vr)
                .map(|i| i as u32 + 1)
        };
        let unknowns = |list: &[super::Unknown]| -> Vec<Unknown> {
            list.iter()
                .filter_map(|u| {
                    Some(Unknown {
                        index: index_of(u.value_reference)?,
                        dependencies: u
                            .dependencies
                            .as_ref()
                            .map(|d| d.iter().filter_map(|&vr| index_of(vr)).collect()),
                        dependencies_kind: None,
                    })
                })
                .collect()
        };
        let cs = &self.co_simulation;
        let model_description = ModelDescription {
            fmi_version: self.fmi_version.clone(),
            model_name: self.model_name.clone(),
            guid: self.instantiation_token.clone(),
            description: self.description.clone(),
            author: self.author.clone(),
            version: self.version.clone(),
            generation_tool: self.generation_tool.clone(),
            generation_date_and_time: self.generation_date_and_time.clone(),
            variable_naming_convention: self.variable_naming_convention.clone(),
            co_simulation: Some(CoSimulation {
                model_identifier: cs.model_identifier.clone(),
                needs_execution_tool: cs.needs_execution_tool,
                can_handle_variable_communication_step_size: cs
                    .can_handle_variable_communication_step_size,
                max_output_derivative_order: cs.max_output_derivative_order,
                can_be_instantiated_only_once_per_process: cs
                    .can_be_instantiated_only_once_per_process,
                can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
                can_serialize_fmu_state: cs.can_serialize_fmu_state,
                provides_directional_derivative: cs.provides_directional_derivatives,
                ..CoSimulation::default()
            }),
            log_categories: self.log_categories.clone(),
            default_experiment: self.default_experiment.clone(),
            model_structure: ModelStructure {
                outputs: unknowns(&self.model_structure.outputs),
                derivatives: Vec::new(),
                initial_unknowns: unknowns(&self.model_structure.initial_unknowns),
            },
            model_variables: variables,
            ..ModelDescription::default()
        };
        Fmi2View {
            model_description,
            left_out,
        }
    }
}
