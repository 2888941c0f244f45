use super::*;
use crate::fmi3::{self, VariableType};
use crate::{AnyModelDescription, Causality as C2, Variability};

const FEEDTHROUGH: &str = include_str!("../../../tests/data/fmi3/Feedthrough.xml");
const STATE_SPACE: &str = include_str!("../../../tests/data/fmi3/StateSpace.xml");
const BOUNCING_BALL: &str = include_str!("../../../tests/data/fmi3/BouncingBall.xml");
const DAHLQUIST: &str = include_str!("../../../tests/data/fmi3/Dahlquist.xml");

fn err(xml: &str) -> String {
    Description::from_xml(xml).unwrap_err().to_string()
}

/// A document with these lines between a co-simulation header and its end.
fn doc(body: &str) -> String {
    format!(
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" instantiationToken=\"{{t}}\">\n\
         <CoSimulation modelIdentifier=\"m\"/>\n{body}\n</fmiModelDescription>"
    )
}

fn assert_has(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "{message:?} lacks {p:?}");
    }
}

#[test]
fn the_reference_fmus_read_without_warnings() {
    for xml in [FEEDTHROUGH, STATE_SPACE, BOUNCING_BALL, DAHLQUIST] {
        let (d, warnings) = Description::from_xml_with_warnings(xml).unwrap();
        assert!(warnings.is_empty(), "{}: {warnings:?}", d.model_name);
        assert_eq!(d.fmi_version, "3.0");
        let independent: Vec<_> = d
            .model_variables
            .iter()
            .filter(|v| v.causality == Causality::Independent)
            .collect();
        assert_eq!(independent.len(), 1, "{}", d.model_name);
    }
}

#[test]
fn every_value_type_reads_with_its_start() {
    let d = Description::from_xml(FEEDTHROUGH).unwrap();
    assert_eq!(
        d.instantiation_token,
        "{37B954F1-CC86-4D8F-B97F-C7C36F6670D2}"
    );
    assert_eq!(d.model_exchange.as_deref(), Some("Feedthrough"));
    let cs = &d.co_simulation;
    assert_eq!(cs.model_identifier, "Feedthrough");
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert!(cs.provides_intermediate_update && cs.can_return_early_after_intermediate_update);
    assert!(cs.has_event_mode && cs.can_handle_variable_communication_step_size);
    assert!(!cs.might_return_early_from_do_step && !cs.needs_execution_tool);
    assert_eq!(cs.fixed_internal_step_size, Some(0.1));
    assert_eq!(
        d.default_experiment,
        Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(2.0),
            tolerance: None,
            step_size: None,
        })
    );
    let types: Vec<Type> = d.model_variables.iter().map(|v| v.ty).collect();
    for t in [
        Type::Float32,
        Type::Float64,
        Type::Int8,
        Type::UInt8,
        Type::Int16,
        Type::UInt16,
        Type::Int32,
        Type::UInt32,
        Type::Int64,
        Type::UInt64,
        Type::Boolean,
        Type::String,
        Type::Binary,
        Type::Enumeration,
    ] {
        assert!(types.contains(&t), "{t:?}");
    }
    let var = |n: &str| d.variable(n).unwrap();
    assert_eq!(
        var("Float32_continuous_input").start,
        Some(Values::Float32(vec![0.0]))
    );
    assert_eq!(
        var("Float32_continuous_input").variability,
        Variability::Continuous
    );
    assert_eq!(var("Int8_input").variability, Variability::Discrete);
    assert_eq!(var("UInt64_input").start, Some(Values::UInt64(vec![0])));
    assert_eq!(
        var("Boolean_input").start,
        Some(Values::Boolean(vec![false]))
    );
    assert_eq!(
        var("String_input").start,
        Some(Values::String(vec!["Set me!".into()]))
    );
    assert_eq!(
        var("Binary_input").start,
        Some(Values::Binary(vec![b"foo".to_vec()]))
    );
    let e = var("Enumeration_input");
    assert_eq!(e.start, Some(Values::Int64(vec![1])));
    assert_eq!(e.declared_type.as_deref(), Some("Option"));
    assert_eq!(d.enumeration_types[0].items[1].value, 2);
    let p = var("Float64_fixed_parameter");
    assert_eq!(
        (p.causality, p.variability),
        (Causality::Parameter, Variability::Fixed)
    );
    assert_eq!(effective_initial(p), Some(Initial::Exact));
    assert_eq!(
        var("Float64_continuous_output").initial,
        Some(Initial::Calculated)
    );
    assert_eq!(
        effective_initial(var("Int8_output")),
        Some(Initial::Calculated)
    );
    assert_eq!(d.model_structure.outputs.len(), 16);
    assert_eq!(
        d.model_structure.outputs[0],
        Unknown {
            value_reference: 2,
            dependencies: Some(vec![1]),
            dependencies_kind: Some(vec!["constant".into()]),
        }
    );
    assert_eq!(d.model_structure.initial_unknowns.len(), 16);
    assert_eq!(var("Int16_output").line, 61);
    let bb = Description::from_xml(BOUNCING_BALL).unwrap();
    assert_eq!(bb.variable("h").unwrap().aliases, ["h_ft"]);
    let view = bb.fmi2_view().model_description;
    assert_eq!(view.variable("h_ft").unwrap().value_reference, 1);
}

#[test]
fn arrays_take_their_sizes_from_structural_parameters() {
    let d = Description::from_xml(STATE_SPACE).unwrap();
    let m = d.variable("m").unwrap();
    assert_eq!(m.causality, Causality::StructuralParameter);
    assert_eq!(m.variability, Variability::Tunable);
    assert_eq!(m.start, Some(Values::UInt64(vec![3])));
    let a = d.variable("A").unwrap();
    assert_eq!(
        a.dimensions,
        [Dimension::Parameter(2), Dimension::Parameter(2)]
    );
    assert_eq!(d.shape(a), Some(vec![3, 3]));
    assert_eq!(d.size(a), Some(9));
    assert_eq!(
        a.start,
        Some(Values::Float64(vec![
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        ]))
    );
    let u = d.variable("u").unwrap();
    assert_eq!(u.start, Some(Values::Float64(vec![1.0, 2.0, 3.0])));
    assert!(u.is_array() && !m.is_array());
    assert_eq!(d.size(m), Some(1));
    assert_eq!(d.variable("der(x)").unwrap().derivative, Some(11));
    assert_eq!(
        d.model_structure.continuous_state_derivatives[0].value_reference,
        12
    );
    assert_eq!(d.model_structure.outputs[0].dependencies, None);
    // A fixed dimension.
    let d = Description::from_xml(&doc(
        "<ModelVariables><Int16 name=\"k\" valueReference=\"1\" start=\"1 -2 3 4 5 6\">\
         <Dimension start=\"2\"/><Dimension start=\"3\"/></Int16></ModelVariables>",
    ))
    .unwrap();
    let k = d.variable("k").unwrap();
    assert_eq!(d.shape(k), Some(vec![2, 3]));
    assert_eq!(k.start, Some(Values::Int16(vec![1, -2, 3, 4, 5, 6])));
}

#[test]
fn what_our_export_layer_writes_reads_back_the_same() {
    let var = |name: &str, vr, causality, variability, initial, ty| fmi3::Variable {
        name: String::from(name),
        value_reference: vr,
        description: Some(format!("{name} <&>")),
        causality,
        variability,
        initial,
        ty,
    };
    let written = fmi3::ModelDescription {
        model_name: "m".into(),
        instantiation_token: String::new(),
        description: None,
        version: Some("1".into()),
        license: None,
        generation_tool: Some("tool".into()),
        generation_date_and_time: None,
        variable_naming_convention: Some("structured".into()),
        co_simulation: fmi3::CoSimulation {
            model_identifier: "m_id".into(),
            needs_execution_tool: false,
            can_be_instantiated_only_once_per_process: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: false,
            provides_directional_derivatives: false,
            provides_adjoint_derivatives: false,
            can_handle_variable_communication_step_size: true,
            max_output_derivative_order: 0,
            provides_intermediate_update: false,
            might_return_early_from_do_step: false,
            has_event_mode: false,
        },
        unit_definitions: vec![],
        log_categories: vec![],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(2.5),
            tolerance: None,
            step_size: Some(1e-3),
        }),
        model_variables: vec![
            var(
                "u",
                1,
                C2::Input,
                Variability::Continuous,
                None,
                VariableType::Float64 {
                    unit: None,
                    min: None,
                    max: None,
                    start: Some(0.1),
                },
            ),
            var(
                "n",
                2,
                C2::Parameter,
                Variability::Fixed,
                Some(Initial::Exact),
                VariableType::Int32 {
                    min: Some(-3),
                    max: None,
                    start: Some(-2),
                },
            ),
            var(
                "on",
                3,
                C2::Output,
                Variability::Discrete,
                None,
                VariableType::Boolean { start: None },
            ),
            var(
                "time",
                0,
                C2::Independent,
                Variability::Continuous,
                None,
                VariableType::Float64 {
                    unit: None,
                    min: None,
                    max: None,
                    start: None,
                },
            ),
        ],
        model_structure: fmi3::ModelStructure {
            outputs: vec![fmi3::Unknown {
                value_reference: 3,
                dependencies: Some(vec![1]),
            }],
            initial_unknowns: vec![],
        },
    }
    .with_content_token();
    let (d, warnings) = Description::from_xml_with_warnings(&written.to_xml()).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(d.instantiation_token, written.instantiation_token);
    assert_eq!(d.co_simulation.model_identifier, "m_id");
    assert!(d.co_simulation.can_be_instantiated_only_once_per_process);
    assert_eq!(d.default_experiment, written.default_experiment);
    for (r, w) in d.model_variables.iter().zip(&written.model_variables) {
        assert_eq!(r.name, w.name);
        assert_eq!(r.value_reference, w.value_reference);
        assert_eq!(r.description, w.description);
        assert_eq!(r.variability, w.variability);
        assert_eq!(r.initial, w.initial);
        assert_eq!(r.ty.name(), w.ty.element_name());
        assert_eq!(
            r.causality.name(),
            crate::write::causality_name(w.causality)
        );
    }
    assert_eq!(
        d.variable("u").unwrap().start,
        Some(Values::Float64(vec![0.1]))
    );
    assert_eq!(
        d.variable("n").unwrap().start,
        Some(Values::Int32(vec![-2]))
    );
    assert_eq!(d.model_structure.outputs[0].dependencies, Some(vec![1]));
}

#[test]
fn what_cannot_be_run_is_refused_with_its_line() {
    let me_only =
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" instantiationToken=\"t\">\n\
                   <ModelExchange modelIdentifier=\"m\"/>\n</fmiModelDescription>";
    assert_has(
        &err(me_only),
        &["line 1", "no <CoSimulation>", "ModelExchange"],
    );
    let none = "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" instantiationToken=\"t\"/>";
    assert_has(&err(none), &["no <CoSimulation>", "no interface"]);
    let se =
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" instantiationToken=\"t\">\n\n\
              <ScheduledExecution modelIdentifier=\"m\"/></fmiModelDescription>";
    assert_has(&err(se), &["ScheduledExecution", "co-simulation"]);
    let m = err(&doc("<ModelVariables>\n<Clock name=\"c\" valueReference=\"1\" causality=\"input\" intervalVariability=\"constant\"/></ModelVariables>"));
    assert_has(&m, &["line 4", "Clock \"c\"", "clocks are not supported"]);
    let m = err(&doc("<ModelVariables>\n\n<Float64 name=\"x\" valueReference=\"1\" clocks=\"2\"/></ModelVariables>"));
    assert_has(&m, &["line 5", "Float64 \"x\"", "clocks"]);
    let m = err(&doc(
        "<ModelStructure>\n<ClockedState valueReference=\"1\"/></ModelStructure>",
    ));
    assert_has(&m, &["line 4", "ClockedState"]);
}

#[test]
fn versions_other_than_2_and_3_0_are_named() {
    let v31 = "<fmiModelDescription fmiVersion=\"3.1\" modelName=\"m\" instantiationToken=\"t\"/>";
    let m = AnyModelDescription::from_xml_with_warnings(v31)
        .unwrap_err()
        .to_string();
    assert_has(&m, &["fmiVersion=\"3.1\"", "FMI 2.0 or FMI 3.0", "\"3.0\""]);
    assert_has(&err(v31), &["fmiVersion=\"3.1\"", "FMI 3.0"]);
    // The FMI 2.0 reader keeps its own words.
    let m = crate::ModelDescription::from_xml(&doc(""))
        .unwrap_err()
        .to_string();
    assert_has(&m, &["fmiVersion=\"3.0\"", "is not FMI 2.0"]);
    assert!(matches!(
        AnyModelDescription::from_xml_with_warnings(FEEDTHROUGH)
            .unwrap()
            .0,
        AnyModelDescription::Fmi3(_)
    ));
    let fmi2 = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"/>";
    assert!(matches!(
        AnyModelDescription::from_xml_with_warnings(fmi2).unwrap().0,
        AnyModelDescription::Fmi2(_)
    ));
}

#[test]
fn inconsistent_variables_are_refused_with_their_lines() {
    let m = err(&doc("<ModelVariables>\n<Float64 name=\"a\" valueReference=\"1\"/>\n<Int32 name=\"b\" valueReference=\"1\"/></ModelVariables>"));
    assert_has(
        &m,
        &["line 5", "Int32 \"b\"", "Float64 \"a\" on line 4", "unique"],
    );
    let m = err(&doc("<ModelVariables>\n<Float64 name=\"a\" valueReference=\"1\"><Dimension valueReference=\"9\"/></Float64></ModelVariables>"));
    assert_has(
        &m,
        &[
            "line 4",
            "Float64 \"a\"",
            "valueReference=\"9\"",
            "structural parameter",
        ],
    );
    let m = err(&doc("<ModelVariables>\n<Float64 name=\"a\" valueReference=\"1\" start=\"1 2\"><Dimension start=\"3\"/></Float64></ModelVariables>"));
    assert_has(&m, &["line 4", "3 elements, its start value 2"]);
    let m = err(&doc("<ModelVariables>\n<Float64 name=\"a\" valueReference=\"1\" start=\"1 2\"/></ModelVariables>"));
    assert_has(&m, &["1 element, its start value 2"]);
    let m = err(&doc("<ModelVariables>\n<Float64 name=\"a\" valueReference=\"1\"><Dimension start=\"100000000000\"/></Float64></ModelVariables>"));
    assert_has(&m, &["line 4", "more than"]);
    let m = err(&doc("<ModelVariables>\n<Float64 name=\"a\" valueReference=\"1\"><Dimension/></Float64></ModelVariables>"));
    assert_has(
        &m,
        &["Dimension #1 of Float64 \"a\" (line 4)", "exactly once"],
    );
}

#[test]
fn bad_values_are_named_with_their_text() {
    for (ty, text) in [
        ("Float32", "inf"),
        ("Float64", "nan"),
        ("Int8", "128"),
        ("UInt8", "-1"),
        ("UInt64", "18446744073709551616"),
        ("Boolean", "yes"),
    ] {
        let m = err(&doc(&format!(
            "<ModelVariables>\n<{ty} name=\"v\" valueReference=\"1\" start=\"{text}\"/></ModelVariables>"
        )));
        assert_has(
            &m,
            &[
                &format!("{ty} \"v\" (line 4)"),
                &format!("start=\"{text}\""),
            ],
        );
    }
    let m = err(&doc("<ModelVariables>\n<Binary name=\"b\" valueReference=\"1\"><Start value=\"abc\"/></Binary></ModelVariables>"));
    assert_has(&m, &["Binary \"b\"", "hexadecimal"]);
    let d = Description::from_xml(&doc(
        "<ModelVariables><Float32 name=\"f\" valueReference=\"1\" start=\"0.1 INF -INF\"><Dimension start=\"3\"/></Float32></ModelVariables>",
    ))
    .unwrap();
    assert_eq!(
        d.variable("f").unwrap().start,
        Some(Values::Float32(vec![
            0.1f32,
            f32::INFINITY,
            f32::NEG_INFINITY
        ]))
    );
}

#[test]
fn the_shape_of_fmi3_is_checked_with_its_words() {
    let m = err(&doc("<ModelVariables/>\n<ModelVariables/>"));
    assert_has(
        &m,
        &["line 4", "a second <ModelVariables>", "first is on line 3"],
    );
    let (_, w) = Description::from_xml_with_warnings(&doc(
        "<ModelVariables>\n<Float64 name=\"x\" valueReference=\"1\" strat=\"1\"/></ModelVariables>",
    ))
    .unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_has(
        &w[0].to_string(),
        &["line 4", "strat", "in FMI 3.0", "start"],
    );
}

#[test]
fn the_fmi2_view_keeps_the_types_fmi2_has_and_lists_the_others() {
    let d = Description::from_xml(FEEDTHROUGH).unwrap();
    let view = d.fmi2_view();
    let md = &view.model_description;
    let names: Vec<&str> = md.model_variables.iter().map(|v| v.name.as_str()).collect();
    assert!(names.contains(&"Float64_continuous_input") && names.contains(&"Int32_output"));
    assert!(names.contains(&"Boolean_output") && names.contains(&"String_input"));
    assert!(!names.contains(&"Float32_continuous_input") && !names.contains(&"Int8_input"));
    assert!(view
        .left_out
        .contains(&("UInt64_input".to_string(), "UInt64".to_string())));
    let input = md.variable("Float64_continuous_input").unwrap();
    assert_eq!(input.causality, C2::Input);
    assert_eq!(input.value_reference, 7);
    // Outputs by 1-based index, their dependencies too.
    let out = md.index_of("Float64_continuous_output").unwrap();
    let unknown = md
        .model_structure
        .outputs
        .iter()
        .find(|u| u.index == out)
        .unwrap();
    assert_eq!(
        unknown.dependencies,
        Some(vec![md.index_of("Float64_continuous_input").unwrap()])
    );
    // The view breaks no rule of FMI 2.0 but its version.
    let problems: Vec<String> = md
        .validate()
        .into_iter()
        .filter(|p| p.is_error())
        .map(|p| p.message)
        .collect();
    assert_eq!(problems, ["fmiVersion \"3.0\" is not FMI 2.0"]);
    let ss = Description::from_xml(STATE_SPACE).unwrap().fmi2_view();
    assert!(ss
        .left_out
        .contains(&("u".to_string(), "Float64[3]".to_string())));
    assert!(ss
        .left_out
        .contains(&("m".to_string(), "structural parameter".to_string())));
}
