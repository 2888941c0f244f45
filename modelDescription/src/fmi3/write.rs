//! Writer of the FMI 3.0 `modelDescription.xml`, on the element and attribute writers of the
//! FMI 2.0 one (same escaping, number form, indentation and fixed order, so that the token, a
//! hash of the text, is reproducible).

use std::io;

use xml_base::write::XmlWriter;

use super::{CoSimulation, ModelDescription, ModelStructure, Unknown, Variable, VariableType};
use crate::write::{
    causality_name, element, initial_name, variability_name, write_default_experiment,
    write_log_categories, write_units, Attrs, Layout,
};

pub(super) fn write_document(w: &mut XmlWriter, md: &ModelDescription) -> io::Result<()> {
    let mut a = Attrs::new();
    a.str("fmiVersion", super::FMI_VERSION)
        .str("modelName", &md.model_name)
        .str("instantiationToken", &md.instantiation_token)
        .opt_str("description", &md.description)
        .opt_str("version", &md.version)
        .opt_str("license", &md.license)
        .opt_str("generationTool", &md.generation_tool)
        .opt_str("generationDateAndTime", &md.generation_date_and_time)
        .opt_str("variableNamingConvention", &md.variable_naming_convention);
    element(
        w,
        "fmiModelDescription",
        &a,
        Layout::OnePerLine,
        Some(&|w| {
            element(
                w,
                "CoSimulation",
                &co_simulation_attrs(&md.co_simulation),
                Layout::OnePerLine,
                None,
            )?;
            write_units(w, &md.unit_definitions)?;
            write_log_categories(w, &md.log_categories)?;
            write_default_experiment(w, md.default_experiment.as_ref())?;
            // The schema requires ModelVariables, if empty.
            element(
                w,
                "ModelVariables",
                &Attrs::new(),
                Layout::Inline,
                Some(&|w| {
                    md.model_variables
                        .iter()
                        .try_for_each(|v| write_variable(w, v))
                }),
            )?;
            write_model_structure(w, &md.model_structure)
        }),
    )
}

fn co_simulation_attrs(cs: &CoSimulation) -> Attrs {
    let mut a = Attrs::new();
    a.str("modelIdentifier", &cs.model_identifier)
        .bool("needsExecutionTool", cs.needs_execution_tool)
        .bool(
            "canBeInstantiatedOnlyOncePerProcess",
            cs.can_be_instantiated_only_once_per_process,
        )
        .bool("canGetAndSetFMUState", cs.can_get_and_set_fmu_state)
        .bool("canSerializeFMUState", cs.can_serialize_fmu_state)
        .bool(
            "providesDirectionalDerivatives",
            cs.provides_directional_derivatives,
        )
        .bool(
            "providesAdjointDerivatives",
            cs.provides_adjoint_derivatives,
        )
        .bool(
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        )
        .display("maxOutputDerivativeOrder", cs.max_output_derivative_order)
        .bool(
            "providesIntermediateUpdate",
            cs.provides_intermediate_update,
        )
        .bool(
            "mightReturnEarlyFromDoStep",
            cs.might_return_early_from_do_step,
        )
        .bool("hasEventMode", cs.has_event_mode);
    a
}

fn write_variable(w: &mut XmlWriter, v: &Variable) -> io::Result<()> {
    let mut a = Attrs::new();
    a.str("name", &v.name)
        .display("valueReference", v.value_reference)
        .opt_str("description", &v.description)
        .str("causality", causality_name(v.causality))
        .str("variability", variability_name(v.variability));
    if let Some(initial) = v.initial {
        a.str("initial", initial_name(initial));
    }
    match &v.ty {
        VariableType::Float64 {
            unit,
            min,
            max,
            start,
        } => {
            a.opt_str("unit", unit)
                .opt_f64("min", *min)
                .opt_f64("max", *max)
                .opt_f64("start", *start);
        }
        VariableType::Int32 { min, max, start } => {
            a.opt_display("min", *min)
                .opt_display("max", *max)
                .opt_display("start", *start);
        }
        VariableType::Boolean { start } => {
            if let Some(s) = start {
                a.bool("start", *s);
            }
        }
    }
    element(w, v.ty.element_name(), &a, Layout::Inline, None)
}

fn write_model_structure(w: &mut XmlWriter, ms: &ModelStructure) -> io::Result<()> {
    let unknowns = |w: &mut XmlWriter, name: &str, list: &[Unknown]| -> io::Result<()> {
        for u in list {
            let mut a = Attrs::new();
            a.display("valueReference", u.value_reference)
                .opt_list("dependencies", &u.dependencies);
            element(w, name, &a, Layout::Inline, None)?;
        }
        Ok(())
    };
    if ms.outputs.is_empty() && ms.initial_unknowns.is_empty() {
        return element(w, "ModelStructure", &Attrs::new(), Layout::Inline, None);
    }
    element(
        w,
        "ModelStructure",
        &Attrs::new(),
        Layout::Inline,
        Some(&|w| {
            unknowns(w, "Output", &ms.outputs)?;
            unknowns(w, "InitialUnknown", &ms.initial_unknowns)
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::super::*;
    use crate::{BaseUnit, Unit};

    /// A small description with one variable of each kind, the independent one last.
    fn sample() -> ModelDescription {
        let var = |name: &str, vr: u32, causality, variability, initial, ty| Variable {
            name: name.into(),
            value_reference: vr,
            description: Some(format!("{name} & <more>")),
            causality,
            variability,
            initial,
            ty,
        };
        ModelDescription {
            model_name: "m".into(),
            instantiation_token: String::new(),
            description: Some("a model".into()),
            version: Some("1".into()),
            license: None,
            generation_tool: Some("tool 1".into()),
            generation_date_and_time: Some("2024-05-01T12:00:00Z".into()),
            variable_naming_convention: Some("flat".into()),
            co_simulation: CoSimulation {
                model_identifier: "m".into(),
                needs_execution_tool: false,
                can_be_instantiated_only_once_per_process: false,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
                provides_directional_derivatives: false,
                provides_adjoint_derivatives: false,
                can_handle_variable_communication_step_size: true,
                max_output_derivative_order: 0,
                provides_intermediate_update: false,
                might_return_early_from_do_step: false,
                has_event_mode: false,
            },
            unit_definitions: vec![Unit {
                name: "s".into(),
                base_unit: Some(BaseUnit {
                    s: 1,
                    ..BaseUnit::default()
                }),
            }],
            log_categories: vec![LogCategory {
                name: "logEvents".into(),
                description: None,
            }],
            default_experiment: Some(DefaultExperiment {
                start_time: Some(0.0),
                stop_time: Some(1.0),
                tolerance: None,
                step_size: Some(1e-3),
            }),
            model_variables: vec![
                var(
                    "u",
                    0,
                    Causality::Input,
                    Variability::Continuous,
                    None,
                    VariableType::Float64 {
                        unit: Some("s".into()),
                        min: None,
                        max: None,
                        start: Some(0.1),
                    },
                ),
                var(
                    "y",
                    1,
                    Causality::Output,
                    Variability::Discrete,
                    Some(Initial::Calculated),
                    VariableType::Boolean { start: None },
                ),
                var(
                    "n",
                    2,
                    Causality::Parameter,
                    Variability::Fixed,
                    None,
                    VariableType::Int32 {
                        min: Some(0),
                        max: Some(3),
                        start: Some(2),
                    },
                ),
                var(
                    "time",
                    3,
                    Causality::Independent,
                    Variability::Continuous,
                    None,
                    VariableType::Float64 {
                        unit: Some("s".into()),
                        min: None,
                        max: None,
                        start: None,
                    },
                ),
            ],
            model_structure: ModelStructure {
                outputs: vec![Unknown {
                    value_reference: 1,
                    dependencies: Some(vec![]),
                }],
                initial_unknowns: vec![Unknown {
                    value_reference: 1,
                    dependencies: Some(vec![2, 0]),
                }],
            },
        }
    }

    #[test]
    fn the_document_has_the_fmi3_shape() {
        let xml = sample().with_content_token().to_xml();
        for text in [
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription\n  fmiVersion=\"3.0\"\n  modelName=\"m\"\n  instantiationToken=\"{",
            "<CoSimulation\n    modelIdentifier=\"m\"",
            "canGetAndSetFMUState=\"true\"",
            "hasEventMode=\"false\"/>",
            "<Unit name=\"s\">\n      <BaseUnit s=\"1\"/>",
            "<Float64 name=\"u\" valueReference=\"0\" description=\"u &amp; &lt;more&gt;\" causality=\"input\" variability=\"continuous\" unit=\"s\" start=\"0.1\"/>",
            "<Boolean name=\"y\" valueReference=\"1\" description=\"y &amp; &lt;more&gt;\" causality=\"output\" variability=\"discrete\" initial=\"calculated\"/>",
            "<Int32 name=\"n\" valueReference=\"2\" description=\"n &amp; &lt;more&gt;\" causality=\"parameter\" variability=\"fixed\" min=\"0\" max=\"3\" start=\"2\"/>",
            "causality=\"independent\" variability=\"continuous\" unit=\"s\"/>",
            "<ModelStructure>\n    <Output valueReference=\"1\" dependencies=\"\"/>\n    <InitialUnknown valueReference=\"1\" dependencies=\"2 0\"/>\n  </ModelStructure>",
        ] {
            assert!(xml.contains(text), "missing {text:?} in\n{xml}");
        }
        assert!(!xml.contains("fixedInternalStepSize"));
        assert!(!xml.contains("ScalarVariable") && !xml.contains("guid="));
    }

    #[test]
    fn the_token_is_content_derived_and_ignores_token_date_and_tool() {
        let base = sample().content_token();
        assert_eq!(base.len(), 38);
        assert_eq!(
            uuid::Uuid::parse_str(&base[1..37])
                .unwrap()
                .get_version_num(),
            5
        );
        let mut md = sample();
        md.instantiation_token = "{x}".into();
        md.generation_date_and_time = None;
        md.generation_tool = Some("another build".into());
        assert_eq!(md.content_token(), base);
        md.model_variables[2].ty = VariableType::Int32 {
            min: Some(0),
            max: Some(3),
            start: Some(1),
        };
        assert_ne!(
            md.content_token(),
            base,
            "a start value is part of the interface"
        );
        assert_eq!(sample().with_content_token().instantiation_token, base);
    }

    #[test]
    fn an_empty_structure_is_still_written() {
        let mut md = sample();
        md.model_structure = ModelStructure::default();
        md.model_variables.clear();
        let xml = md.to_xml();
        assert!(
            xml.contains("<ModelVariables>\n  </ModelVariables>")
                || xml.contains("<ModelVariables></ModelVariables>"),
            "{xml}"
        );
        assert!(xml.contains("<ModelStructure/>"), "{xml}");
    }
}
