//! Model descriptions shared by the tests of every module: a rich one that uses every element
//! kind and passes [`ModelDescription::validate`](crate::ModelDescription::validate) without a
//! problem, and a minimal one.

use crate::*;

/// A Real local continuous variable without attributes.
pub fn real_variable(name: &str, value_reference: u32) -> ScalarVariable {
    ScalarVariable {
        name: name.to_owned(),
        value_reference,
        description: None,
        causality: Causality::Local,
        variability: Variability::Continuous,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        ty: VariableType::Real {
            declared_type: None,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            nominal: None,
            start: None,
            derivative: None,
        },
    }
}

/// A Real variable with causality, variability, initial and start.
pub fn real(
    name: &str,
    value_reference: u32,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    start: Option<f64>,
) -> ScalarVariable {
    let mut v = real_variable(name, value_reference);
    v.causality = causality;
    v.variability = variability;
    v.initial = initial;
    if let VariableType::Real { start: s, .. } = &mut v.ty {
        *s = start;
    }
    v
}

/// The smallest valid description: co-simulation, no variables.
pub fn minimal_model() -> ModelDescription {
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "Minimal".into(),
        guid: "{11111111-2222-3333-4444-555555555555}".into(),
        co_simulation: Some(CoSimulation {
            model_identifier: "minimal".into(),
            ..CoSimulation::default()
        }),
        ..ModelDescription::default()
    }
}

fn unknown(index: u32, dependencies: Option<Vec<u32>>, kinds: Option<&[&str]>) -> Unknown {
    Unknown {
        index,
        dependencies,
        dependencies_kind: kinds.map(|k| k.iter().map(|s| s.to_string()).collect()),
    }
}

/// Every element kind, attribute escaping cases and exact floats. Indices:
/// 1 time, 2 k, 3 u, 4 y, 5 n, 6 x, 7 der_x, 8 mode, 9 flag, 10 label, 11 cp, 12 count.
pub fn rich_model() -> ModelDescription {
    let time = {
        let mut v = real(
            "time",
            0,
            Causality::Independent,
            Variability::Continuous,
            None,
            None,
        );
        if let VariableType::Real { unit, .. } = &mut v.ty {
            *unit = Some("s".into());
        }
        v
    };
    let k = ScalarVariable {
        name: "k".into(),
        value_reference: 1,
        description: Some("gain & \"stiffness\" <N/m>".into()),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        can_handle_multiple_set_per_time_instant: None,
        ty: VariableType::Real {
            declared_type: Some("Stiffness".into()),
            unit: Some("N.m/rad".into()),
            display_unit: None,
            min: Some(0.0),
            max: Some(1e6),
            nominal: Some(100.0),
            start: Some(0.15915494309189535),
            derivative: None,
        },
    };
    let mut u = real(
        "u",
        2,
        Causality::Input,
        Variability::Continuous,
        None,
        Some(1e-3),
    );
    u.can_handle_multiple_set_per_time_instant = Some(false);
    let y = {
        let mut v = real(
            "y",
            3,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            None,
        );
        if let VariableType::Real { unit, .. } = &mut v.ty {
            *unit = Some("deg".into());
        }
        v.description = Some("tab\there, line\nthere, cr\r".into());
        v
    };
    let n = ScalarVariable {
        name: "n".into(),
        value_reference: 0,
        description: None,
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        ty: VariableType::Integer {
            declared_type: Some("Count".into()),
            min: Some(-5),
            max: Some(i32::MAX),
            start: None,
        },
    };
    let x = real(
        "x",
        4,
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Exact),
        Some(-0.5),
    );
    let der_x = {
        let mut v = real(
            "der(x)",
            5,
            Causality::Local,
            Variability::Continuous,
            None,
            None,
        );
        if let VariableType::Real { derivative, .. } = &mut v.ty {
            *derivative = Some(6);
        }
        v
    };
    let mode = ScalarVariable {
        name: "mode".into(),
        value_reference: 1,
        description: Some("operating mode".into()),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        ty: VariableType::Enumeration {
            declared_type: "Mode".into(),
            min: Some(1),
            max: Some(3),
            start: Some(2),
        },
    };
    let flag = ScalarVariable {
        name: "flag".into(),
        value_reference: 0,
        description: None,
        causality: Causality::Input,
        variability: Variability::Discrete,
        initial: None,
        can_handle_multiple_set_per_time_instant: Some(true),
        ty: VariableType::Boolean {
            declared_type: Some("Flag".into()),
            start: Some(true),
        },
    };
    let label = ScalarVariable {
        name: "label".into(),
        value_reference: 0,
        description: None,
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: Some(Initial::Exact),
        can_handle_multiple_set_per_time_instant: None,
        ty: VariableType::String {
            declared_type: Some("Label".into()),
            start: Some("a \"quoted\"\tlabel & <more>\n'apostrophe' ünïcödé".into()),
        },
    };
    let cp = real(
        "cp",
        6,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Some(Initial::Calculated),
        None,
    );
    let count = ScalarVariable {
        name: "count".into(),
        value_reference: 1,
        description: None,
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        ty: VariableType::Integer {
            declared_type: None,
            min: Some(0),
            max: Some(10),
            start: Some(3),
        },
    };

    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "RichModel".into(),
        guid: "{00000000-0000-0000-0000-000000000000}".into(),
        description: Some("Every element kind of FMI 2.0".into()),
        author: Some("A. Author <a@example.org>".into()),
        version: Some("1.2.3".into()),
        copyright: Some("(c) 2024 & later".into()),
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some("model_description tests".into()),
        generation_date_and_time: Some("2024-05-01T12:00:00Z".into()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(2),
        model_exchange: Some(ModelExchange {
            model_identifier: "rich_me".into(),
        }),
        co_simulation: Some(CoSimulation {
            model_identifier: "rich".into(),
            can_handle_variable_communication_step_size: true,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            ..CoSimulation::default()
        }),
        unit_definitions: vec![
            Unit {
                name: "N.m/rad".into(),
                base_unit: Some(BaseUnit {
                    kg: 1,
                    m: 2,
                    s: -2,
                    ..BaseUnit::default()
                }),
            },
            Unit {
                name: "deg".into(),
                base_unit: Some(BaseUnit {
                    rad: 1,
                    factor: std::f64::consts::PI / 180.0,
                    ..BaseUnit::default()
                }),
            },
            Unit {
                name: "degC".into(),
                base_unit: Some(BaseUnit {
                    k: 1,
                    offset: 273.15,
                    ..BaseUnit::default()
                }),
            },
            Unit {
                name: "1".into(),
                base_unit: Some(BaseUnit::default()),
            },
            Unit {
                name: "bare".into(),
                base_unit: None,
            },
            Unit {
                name: "s".into(),
                base_unit: Some(BaseUnit {
                    s: 1,
                    ..BaseUnit::default()
                }),
            },
            Unit {
                name: "all".into(),
                base_unit: Some(BaseUnit {
                    kg: 1,
                    m: -1,
                    s: 2,
                    a: -2,
                    k: 3,
                    mol: -3,
                    cd: 4,
                    rad: -4,
                    factor: 2.5,
                    offset: -1e-9,
                }),
            },
        ],
        type_definitions: vec![
            SimpleType {
                name: "Stiffness".into(),
                description: Some("rotational stiffness".into()),
                kind: SimpleTypeKind::Real {
                    quantity: Some("RotationalSpringConstant".into()),
                    unit: Some("N.m/rad".into()),
                    min: Some(0.0),
                    max: Some(f64::MAX),
                },
            },
            SimpleType {
                name: "Count".into(),
                description: None,
                kind: SimpleTypeKind::Integer {
                    quantity: Some("Number".into()),
                    min: Some(i32::MIN),
                    max: Some(100),
                },
            },
            SimpleType {
                name: "Flag".into(),
                description: None,
                kind: SimpleTypeKind::Boolean,
            },
            SimpleType {
                name: "Label".into(),
                description: None,
                kind: SimpleTypeKind::String,
            },
            SimpleType {
                name: "Mode".into(),
                description: Some("operating modes".into()),
                kind: SimpleTypeKind::Enumeration {
                    quantity: None,
                    items: vec![
                        EnumerationItem {
                            name: "off".into(),
                            value: 1,
                            description: Some("no torque".into()),
                        },
                        EnumerationItem {
                            name: "position".into(),
                            value: 2,
                            description: None,
                        },
                        EnumerationItem {
                            name: "impedance".into(),
                            value: 3,
                            description: Some("frequency-shaped".into()),
                        },
                    ],
                },
            },
        ],
        log_categories: vec![
            LogCategory {
                name: "logAll".into(),
                description: Some("everything".into()),
            },
            LogCategory {
                name: "logError".into(),
                description: None,
            },
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            tolerance: Some(1e-6),
            step_size: Some(1e-3),
        }),
        model_variables: vec![time, k, u, y, n, x, der_x, mode, flag, label, cp, count],
        model_structure: ModelStructure {
            outputs: vec![
                unknown(4, Some(vec![3, 6]), Some(&["constant", "dependent"])),
                unknown(5, Some(vec![]), None),
            ],
            derivatives: vec![unknown(7, Some(vec![3, 6]), None)],
            initial_unknowns: vec![
                unknown(4, Some(vec![2, 3, 6]), None),
                unknown(5, None, None),
                unknown(7, Some(vec![3, 6]), None),
                unknown(11, Some(vec![2]), Some(&["dependent"])),
            ],
        },
    }
}
