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
//! What does not depend on the FMI version (units, range checks, descriptions, the
//! generation tool and time) comes from [`crate::describe`]. The GUID fmi2Instantiate compares
//! with is derived once per model and process, the first time it is needed, and kept in a
//! [`ModelGuid`] that `export_fmi2!` emits as a `static` of the FMU crate.

#![forbid(unsafe_code)]

use std::marker::PhantomData;

use model_description::{
    BaseUnit, CoSimulation, DefaultExperiment, Initial, LogCategory, ModelDescription,
    ModelStructure, ScalarVariable, Unit, VariableType,
};

use crate::describe::{
    check_dependencies, check_names, check_range, generation_tool, html_escape, si_of,
    variable_description, DescribeError, TokenCell,
};
use crate::fmi2::Fmi2;
use crate::logger::CATEGORIES;
use crate::variable::{Causality, Kind};
use crate::Model;

/// The GUID of the model `M`, derived from its FMI 2.0 model description the first time it
/// is asked for and kept for the life of the process. `export_fmi2!` emits one as a `static`
/// in every FMU crate; fmi2Instantiate reads it.
pub struct ModelGuid<M> {
    cell: TokenCell,
    // `fn() -> M`: the cell holds no `M`, so it is `Sync` whatever `M` is.
    model: PhantomData<fn() -> M>,
}

impl<M: Model> ModelGuid<M> {
    /// An empty cell, for a `static`.
    pub const fn new() -> Self {
        ModelGuid {
            cell: TokenCell::new(),
            model: PhantomData,
        }
    }

    /// The GUID, or why the model description cannot be built. Derived on the first call only.
    pub fn get(&self) -> Result<&str, &str> {
        self.cell
            .get_or_derive(|| describe::<M>(None).map(|md| md.guid))
    }

    /// How many times the GUID was derived from the model description (0 before the first
    /// [`ModelGuid::get`], 1 after it, whatever the number of calls).
    pub fn derivations(&self) -> usize {
        self.cell.derivations()
    }
}

impl<M: Model> Default for ModelGuid<M> {
    fn default() -> Self {
        Self::new()
    }
}

/// The model description of `M`. `generation_time` is the `generationDateAndTime` to write
/// (an xs:dateTime); it does not enter the GUID.
pub fn describe<M: Model>(
    generation_time: Option<&str>,
) -> Result<ModelDescription, DescribeError> {
    let info = M::INFO;
    let vars = M::VARIABLES;
    check_names(vars)?;

    let mut units: Vec<Unit> = Vec::new();
    let mut model_variables = Vec::with_capacity(vars.len());
    for (vr, v) in vars.iter().enumerate() {
        let has_start = v.causality != Causality::Output;
        let ty = match v.kind {
            Kind::Real {
                unit,
                start,
                min,
                max,
            } => {
                check_range(v.name, start, min, max)?;
                if !unit.is_empty() && !units.iter().any(|u| u.name == unit) {
                    let e = si_of(v.name, unit)?;
                    units.push(Unit {
                        name: unit.to_string(),
                        base_unit: Some(BaseUnit {
                            kg: e[0],
                            m: e[1],
                            s: e[2],
                            a: e[3],
                            k: e[4],
                            mol: e[5],
                            cd: e[6],
                            rad: e[7],
                            factor: 1.0,
                            offset: 0.0,
                        }),
                    });
                }
                VariableType::Real {
                    declared_type: None,
                    unit: (!unit.is_empty()).then(|| unit.to_string()),
                    display_unit: None,
                    min,
                    max,
                    nominal: None,
                    start: has_start.then_some(start),
                    derivative: None,
                }
            }
            Kind::Integer { start, min, max } => {
                check_range(v.name, start.into(), min.map(f64::from), max.map(f64::from))?;
                VariableType::Integer {
                    declared_type: None,
                    min,
                    max,
                    start: has_start.then_some(start),
                }
            }
            Kind::Boolean { start } => VariableType::Boolean {
                declared_type: None,
                start: has_start.then_some(start),
            },
        };
        check_dependencies(v, vars)?;
        model_variables.push(ScalarVariable {
            name: v.name.to_string(),
            value_reference: vr as u32,
            description: variable_description(v),
            causality: v.causality,
            variability: v.variability,
            initial: (v.causality == Causality::Output).then_some(Initial::Calculated),
            can_handle_multiple_set_per_time_instant: None,
            ty,
        });
    }

    let index_of = |name: &str| {
        vars.iter()
            .position(|w| w.name == name)
            .map(|i| i as u32 + 1)
    };
    let model_structure = ModelStructure::derive(
        &model_variables,
        |_| Some(Vec::new()),
        |sv| {
            let v = vars.iter().find(|w| w.name == sv.name)?;
            Some(
                v.initial_dependencies
                    .iter()
                    .filter_map(|d| index_of(d))
                    .collect(),
            )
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
        unit_definitions: units,
        type_definitions: Vec::new(),
        log_categories: CATEGORIES
            .iter()
            .map(|(category, name)| LogCategory {
                name: name.to_string(),
                description: Some(category.description::<Fmi2>()),
            })
            .collect(),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(info.default_start_time),
            stop_time: Some(info.default_stop_time),
            tolerance: None,
            step_size: Some(info.default_step_size),
        }),
        model_variables,
        model_structure,
    };
    Ok(md.with_content_guid())
}

/// `documentation/index.html`: the model's documentation paragraphs and a table of every
/// variable, generated from the same description as the XML.
pub fn documentation_html<M: Model>(md: &ModelDescription) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\">");
    out.push_str(&format!("<title>{}</title>", html_escape(&md.model_name)));
    out.push_str(
        "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}\
         table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;\
         text-align:left}</style></head>\n<body>\n",
    );
    out.push_str(&format!("<h1>{}</h1>\n", html_escape(&md.model_name)));
    if let Some(d) = &md.description {
        out.push_str(&format!("<p><em>{}</em></p>\n", html_escape(d)));
    }
    for para in M::INFO.documentation.split("\n\n") {
        let para = para.trim();
        if !para.is_empty() {
            out.push_str(&format!("<p>{}</p>\n", html_escape(para)));
        }
    }
    out.push_str(&format!(
        "<p>GUID <code>{}</code>, FMI {} co-simulation, model identifier <code>{}</code>.</p>\n",
        html_escape(&md.guid),
        md.fmi_version,
        html_escape(info_identifier(md))
    ));
    out.push_str(
        "<h2>Variables</h2>\n<table>\n<tr><th>value reference</th><th>name</th>\
         <th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th>\
         <th>range</th><th>description</th></tr>\n",
    );
    for v in &md.model_variables {
        let (ty, unit, start) = match &v.ty {
            VariableType::Real { unit, start, .. } => (
                "Real".to_string(),
                unit.clone().unwrap_or_default(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            VariableType::Integer { start, .. } => (
                "Integer".into(),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            VariableType::Boolean { start, .. } => (
                "Boolean".into(),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            VariableType::String { start, .. } => (
                "String".into(),
                String::new(),
                start.clone().unwrap_or_default(),
            ),
            // Never written by this layer (modes are ranged Integers); kept for completeness.
            VariableType::Enumeration {
                declared_type,
                start,
                ..
            } => (
                format!("Enumeration {declared_type}"),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
        };
        out.push_str(&format!(
            "<tr><td>{}</td><td><code>{}</code></td><td>{:?}</td><td>{:?}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.value_reference,
            html_escape(&v.name),
            v.causality,
            v.variability,
            html_escape(&ty),
            html_escape(&unit),
            html_escape(&start),
            html_escape(&range(&v.ty)),
            html_escape(v.description.as_deref().unwrap_or("")),
        ));
    }
    out.push_str("</table>\n");
    out.push_str("</body>\n</html>\n");
    out
}

/// `[min, max]` of a variable with a declared range (`[0, inf)` for an open side), else empty.
fn range(ty: &VariableType) -> String {
    fn text<T: std::fmt::Display>(min: &Option<T>, max: &Option<T>) -> String {
        if min.is_none() && max.is_none() {
            return String::new();
        }
        crate::variable::range_text(
            min.as_ref().map(T::to_string),
            max.as_ref().map(T::to_string),
        )
    }
    match ty {
        VariableType::Real { min, max, .. } => text(min, max),
        VariableType::Integer { min, max, .. } | VariableType::Enumeration { min, max, .. } => {
            text(min, max)
        }
        VariableType::Boolean { .. } | VariableType::String { .. } => String::new(),
    }
}

fn info_identifier(md: &ModelDescription) -> &str {
    md.co_simulation
        .as_ref()
        .map(|c| c.model_identifier.as_str())
        .unwrap_or("")
}
