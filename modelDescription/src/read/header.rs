//! The typed pass over the root element: the model's attributes, its capabilities
//! (ModelExchange, CoSimulation), log categories and default experiment; the lists below the
//! root are read by the modules of their concern.

use xml_base::Element;

use super::context::Ctx;
use super::{definitions, structure, variables, ReadError};
use crate::{
    CoSimulation, DefaultExperiment, LogCategory, ModelDescription, ModelExchange, ModelStructure,
};

pub(super) fn model_description(root: &Element) -> Result<ModelDescription, ReadError> {
    if root.name != "fmiModelDescription" {
        return Err(ReadError::WrongRoot {
            line: root.line,
            found: root.name.clone(),
        });
    }
    let c = Ctx::plain(root);
    let fmi_version = c.req_str("fmiVersion")?;
    if !fmi_version.trim().starts_with("2.") {
        return Err(ReadError::UnsupportedVersion {
            found: fmi_version,
            expected: "FMI 2.0 (expected \"2.0\")",
        });
    }
    let model_exchange = root
        .child("ModelExchange")
        .map(|el| {
            Ok::<_, ReadError>(ModelExchange {
                model_identifier: Ctx::plain(el).req_str("modelIdentifier")?,
            })
        })
        .transpose()?;
    Ok(ModelDescription {
        fmi_version,
        model_name: c.req_str("modelName")?,
        guid: c.req_str("guid")?,
        description: c.opt_str("description"),
        author: c.opt_str("author"),
        version: c.opt_str("version"),
        copyright: c.opt_str("copyright"),
        license: c.opt_str("license"),
        generation_tool: c.opt_str("generationTool"),
        generation_date_and_time: c.opt_str("generationDateAndTime"),
        variable_naming_convention: c.opt_str("variableNamingConvention"),
        number_of_event_indicators: c.opt_u32("numberOfEventIndicators")?,
        model_exchange,
        co_simulation: root.child("CoSimulation").map(co_simulation).transpose()?,
        unit_definitions: match root.child("UnitDefinitions") {
            Some(list) => list
                .children_named("Unit")
                .map(definitions::unit)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        type_definitions: match root.child("TypeDefinitions") {
            Some(list) => list
                .children_named("SimpleType")
                .map(definitions::simple_type)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        log_categories: log_categories(root)?,
        default_experiment: default_experiment(root)?,
        model_variables: match root.child("ModelVariables") {
            Some(list) => list
                .children_named("ScalarVariable")
                .enumerate()
                .map(|(i, el)| variables::scalar_variable(el, i + 1))
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        model_structure: match root.child("ModelStructure") {
            Some(el) => structure::model_structure(el)?,
            None => ModelStructure::default(),
        },
    })
}

/// The root's `LogCategories`, the same element in FMI 2.0 and FMI 3.0.
pub(crate) fn log_categories(root: &Element) -> Result<Vec<LogCategory>, ReadError> {
    let Some(list) = root.child("LogCategories") else {
        return Ok(Vec::new());
    };
    list.children_named("Category")
        .map(|el| {
            let c = Ctx::plain(el);
            Ok(LogCategory {
                name: c.req_str("name")?,
                description: c.opt_str("description"),
            })
        })
        .collect()
}

/// The root's `DefaultExperiment`, the same element in FMI 2.0 and FMI 3.0.
pub(crate) fn default_experiment(root: &Element) -> Result<Option<DefaultExperiment>, ReadError> {
    root.child("DefaultExperiment")
        .map(|el| {
            let c = Ctx::plain(el);
            Ok(DefaultExperiment {
                start_time: c.opt_f64("startTime")?,
                stop_time: c.opt_f64("stopTime")?,
                tolerance: c.opt_f64("tolerance")?,
                step_size: c.opt_f64("stepSize")?,
            })
        })
        .transpose()
}

fn co_simulation(el: &Element) -> Result<CoSimulation, ReadError> {
    let c = Ctx::plain(el);
    Ok(CoSimulation {
        model_identifier: c.req_str("modelIdentifier")?,
        needs_execution_tool: c.bool_or_false("needsExecutionTool")?,
        can_handle_variable_communication_step_size: c
            .bool_or_false("canHandleVariableCommunicationStepSize")?,
        can_interpolate_inputs: c.bool_or_false("canInterpolateInputs")?,
        max_output_derivative_order: c.opt_u32("maxOutputDerivativeOrder")?.unwrap_or(0),
        // The misspelling is the standard's attribute name.
        can_run_asynchronuously: c.bool_or_false("canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: c
            .bool_or_false("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: c
            .bool_or_false("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: c.bool_or_false("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: c.bool_or_false("canSerializeFMUstate")?,
        provides_directional_derivative: c.bool_or_false("providesDirectionalDerivative")?,
    })
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;

    #[test]
    fn wrong_fmi_version_is_named() {
        let m = read_err(r#"<fmiModelDescription fmiVersion="1.0" modelName="m" guid="g"/>"#);
        assert_contains_all(&m, &["fmiVersion", "\"1.0\"", "2.0"]);
        let m = read_err(r#"<fmiModelDescription fmiVersion="3.0-beta" modelName="m" guid="g"/>"#);
        assert_contains_all(&m, &["fmiVersion", "3.0-beta"]);
        let m = read_err(r#"<fmiModelDescription modelName="m" guid="g"/>"#);
        assert_contains_all(&m, &["fmiModelDescription", "fmiVersion", "missing"]);
    }

    #[test]
    fn missing_model_name_or_guid_is_named() {
        let m = read_err(r#"<fmiModelDescription fmiVersion="2.0" guid="g"/>"#);
        assert_contains_all(
            &m,
            &["fmiModelDescription", "line 1", "modelName", "missing"],
        );
        let m = read_err(r#"<fmiModelDescription fmiVersion="2.0" modelName="m"/>"#);
        assert_contains_all(&m, &["guid", "missing"]);
    }

    #[test]
    fn wrong_root_is_named() {
        let m = read_err("<?xml version=\"1.0\"?>\n<fmiModelDescriptio fmiVersion=\"2.0\"/>");
        assert_contains_all(
            &m,
            &["line 2", "<fmiModelDescriptio>", "fmiModelDescription"],
        );
    }

    #[test]
    fn other_required_attributes_are_named() {
        let doc = |body: &str| {
            format!("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">{body}</fmiModelDescription>")
        };
        let m = read_err(&doc("<CoSimulation/>"));
        assert_contains_all(&m, &["<CoSimulation>", "modelIdentifier"]);
        let m = read_err(&doc("<ModelExchange/>"));
        assert_contains_all(&m, &["<ModelExchange>", "modelIdentifier"]);
        let m = read_err(&doc(
            "<CoSimulation modelIdentifier=\"m\" canInterpolateInputs=\"maybe\"/>",
        ));
        assert_contains_all(&m, &["canInterpolateInputs=\"maybe\""]);
        let m = read_err(&doc(
            "<UnitDefinitions><Unit><BaseUnit/></Unit></UnitDefinitions>",
        ));
        assert_contains_all(&m, &["<Unit>", "name"]);
        let m = read_err(&doc(
            "<UnitDefinitions><Unit name=\"N\"><BaseUnit kg=\"one\"/></Unit></UnitDefinitions>",
        ));
        assert_contains_all(&m, &["<BaseUnit> of Unit \"N\"", "kg=\"one\""]);
        let m = read_err(&doc(
            "<TypeDefinitions><SimpleType name=\"T\"/></TypeDefinitions>",
        ));
        assert_contains_all(&m, &["SimpleType \"T\"", "no type element"]);
        let m = read_err(&doc(
            "<TypeDefinitions><SimpleType name=\"T\"><Enumeration><Item name=\"a\"/></Enumeration></SimpleType></TypeDefinitions>",
        ));
        assert_contains_all(&m, &["Item #1 of SimpleType \"T\"", "value", "missing"]);
        let m = read_err(&doc("<LogCategories><Category/></LogCategories>"));
        assert_contains_all(&m, &["<Category>", "name"]);
        let m = read_err(&doc("<DefaultExperiment stopTime=\"ten\"/>"));
        assert_contains_all(&m, &["<DefaultExperiment>", "stopTime=\"ten\""]);
    }
}
