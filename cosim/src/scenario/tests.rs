//! Scenario resolution against model descriptions built in code.

use super::*;
use crate::signal::Signal;
use crate::system::{grid_steps, Phase, Value, ValueType};
use model_description::{
    Causality, CoSimulation, EnumerationItem, ModelDescription, ScalarVariable, SimpleType,
    SimpleTypeKind, Variability, VariableType,
};
use std::path::{Path, PathBuf};

fn var(
    name: &str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    ty: VariableType,
) -> ScalarVariable {
    ScalarVariable {
        name: name.to_string(),
        value_reference: vr,
        description: None,
        causality,
        variability,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        ty,
    }
}

fn real_ty(start: Option<f64>) -> VariableType {
    VariableType::Real {
        declared_type: None,
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        nominal: None,
        start,
        derivative: None,
    }
}

fn md(name: &str, vars: Vec<ScalarVariable>, types: Vec<SimpleType>) -> ModelDescription {
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: name.into(),
        guid: "{x}".into(),
        co_simulation: Some(CoSimulation {
            model_identifier: name.into(),
            ..CoSimulation::default()
        }),
        type_definitions: types,
        model_variables: vars,
        ..ModelDescription::default()
    }
}

fn controller() -> ModelDescription {
    use Causality as C;
    use Variability as V;
    let q_mode = SimpleType {
        name: "QMode".into(),
        description: None,
        kind: SimpleTypeKind::Enumeration {
            quantity: None,
            items: ["none", "conventional", "fsic", "fspac"]
                .iter()
                .enumerate()
                .map(|(i, n)| EnumerationItem {
                    name: n.to_string(),
                    value: i as i32,
                    description: None,
                })
                .collect(),
        },
    };
    md(
        "fsic_controller",
        vec![
            var("theta_ref", 0, C::Input, V::Continuous, real_ty(Some(0.0))),
            var("theta", 1, C::Input, V::Continuous, real_ty(Some(0.0))),
            var("tau", 2, C::Output, V::Discrete, real_ty(None)),
            var("d_hat", 3, C::Output, V::Discrete, real_ty(None)),
            var("K_p", 10, C::Parameter, V::Fixed, real_ty(Some(3.0))),
            var(
                "q_mode",
                11,
                C::Parameter,
                V::Fixed,
                VariableType::Enumeration {
                    declared_type: "QMode".into(),
                    min: None,
                    max: None,
                    start: Some(2),
                },
            ),
            var(
                "saturated",
                12,
                C::Output,
                V::Discrete,
                VariableType::Boolean {
                    declared_type: None,
                    start: None,
                },
            ),
            var(
                "J_n_calc",
                13,
                C::CalculatedParameter,
                V::Fixed,
                real_ty(None),
            ),
        ],
        vec![q_mode],
    )
}

fn plant() -> ModelDescription {
    use Causality as C;
    use Variability as V;
    md(
        "joint_plant",
        vec![
            var("tau", 0, C::Input, V::Continuous, real_ty(Some(0.0))),
            var("tau_ext", 1, C::Input, V::Continuous, real_ty(Some(0.0))),
            var("theta", 2, C::Output, V::Continuous, real_ty(None)),
            var("theta_link", 3, C::Output, V::Continuous, real_ty(None)),
            var(
                "model",
                10,
                C::Parameter,
                V::Fixed,
                VariableType::Integer {
                    declared_type: None,
                    min: None,
                    max: None,
                    start: Some(1),
                },
            ),
            var(
                "contact",
                11,
                C::Output,
                V::Discrete,
                VariableType::Boolean {
                    declared_type: None,
                    start: None,
                },
            ),
        ],
        Vec::new(),
    )
}

const BASE: &str = r#"
[experiment]
stop = 1.0
step = 0.001

[[fmu]]
name = "controller"
path = "../target/fmu/fsic_controller.fmu"
[fmu.parameters]
q_mode = "fsic"
K_p = 2

[[fmu]]
name = "plant"
path = "../target/fmu/joint_plant.fmu"

[[connection]]
from = "controller.tau"
to = "plant.tau"

[[connection]]
from = "plant.theta"
to = "controller.theta"

[[stimulus]]
input = "controller.theta_ref"
kind = "constant"
value = 0.0

[[stimulus]]
input = "plant.tau_ext"
kind = "sine"
amplitude = 0.5
frequency = 0.4
"#;

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(text, "s.toml", Path::new("/work/scenarios"))
}

/// The resolved system with its warnings, as the old tests read it.
#[derive(Debug)]
struct Plan {
    system: System,
    warnings: Vec<String>,
}

impl std::ops::Deref for Plan {
    type Target = System;
    fn deref(&self) -> &System {
        &self.system
    }
}

fn resolve(text: &str, overrides: &Overrides) -> Result<Plan, String> {
    let (c, p) = (controller(), plant());
    parse(text)
        .map_err(|e| e.to_string())?
        .resolve(&[&c, &p], overrides)
        .map(|r| Plan {
            system: r.system,
            warnings: r.warnings,
        })
        .map_err(|e| e.to_string())
}

fn err(text: &str) -> String {
    resolve(text, &Overrides::default()).unwrap_err()
}

#[test]
fn the_base_scenario_resolves() {
    let plan = resolve(BASE, &Overrides::default()).unwrap();
    assert_eq!(plan.experiment.steps().unwrap(), 1000);
    assert_eq!(plan.algorithm, Algorithm::GaussSeidel);
    assert_eq!(plan.order, vec![0, 1]);
    assert_eq!(
        plan.fmus[plan.instances[1].fmu],
        PathBuf::from("/work/scenarios/../target/fmu/joint_plant.fmu")
    );
    assert_eq!(plan.fmus.len(), 2);
    assert_eq!(plan.connections.len(), 2);
    assert_eq!(plan.connections[0].from.name, "controller.tau");
    assert_eq!(plan.connections[0].to.vr, 0);
    assert_eq!(plan.connections[0].to.instance, 1);
    let q = plan
        .start_values
        .iter()
        .find(|f| f.port.name == "controller.q_mode")
        .unwrap();
    assert_eq!(q.value, Value::Int32(2));
    assert_eq!(q.phase, Phase::Instantiated);
    let kp = plan
        .start_values
        .iter()
        .find(|f| f.port.name == "controller.K_p")
        .unwrap();
    assert_eq!(
        kp.value,
        Value::Float64(2.0),
        "an integer is accepted for a Real"
    );
    assert_eq!(plan.stimuli.len(), 2);
    assert_eq!(
        plan.stimuli[1].signal,
        Signal::Sine {
            amplitude: 0.5,
            frequency: 0.4,
            phase: 0.0,
            offset: 0.0,
            start_time: 0.0
        }
    );
    // Default records: every output, instance by instance.
    let names: Vec<&str> = plan.records.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "controller.tau",
            "controller.d_hat",
            "controller.saturated",
            "plant.theta",
            "plant.theta_link",
            "plant.contact"
        ]
    );
    assert_eq!(plan.records[2].ty, ValueType::Boolean);
    assert!(plan.warnings.is_empty());
}

#[test]
fn overrides_replace_the_file() {
    let overrides = Overrides {
        sets: vec![
            Set::Text("controller.q_mode=conventional".into()),
            Set::Text("controller.K_p=5.5".into()),
            Set::Text("plant.model=0".into()),
        ],
        stop: Some(2.0),
        step: Some(0.01),
        algorithm: Some(Algorithm::Jacobi),
    };
    let plan = resolve(BASE, &overrides).unwrap();
    assert_eq!(plan.experiment.steps().unwrap(), 200);
    assert_eq!(plan.algorithm, Algorithm::Jacobi);
    let value = |n: &str| {
        plan.start_values
            .iter()
            .find(|f| f.port.name == n)
            .map(|f| f.value.clone())
            .unwrap()
    };
    assert_eq!(value("controller.q_mode"), Value::Int32(1));
    assert_eq!(value("controller.K_p"), Value::Float64(5.5));
    assert_eq!(value("plant.model"), Value::Int32(0));
    assert_eq!(
        plan.start_values
            .iter()
            .filter(|f| f.port.name == "controller.q_mode")
            .count(),
        1
    );
    let plan = resolve(
        BASE,
        &Overrides {
            sets: vec![Set::Text("controller.q_mode=3".into())],
            ..Overrides::default()
        },
    )
    .unwrap();
    assert!(plan
        .start_values
        .iter()
        .any(|f| f.port.name == "controller.q_mode" && f.value == Value::Int32(3)));
}

#[test]
fn unknown_names_are_refused_with_a_suggestion() {
    let e = err(&BASE.replace("to = \"plant.tau\"", "to = \"plant.tua\""));
    assert!(
        e.contains("plant has no variable \"tua\"; did you mean \"tau\"?"),
        "{e}"
    );
    let e = err(&BASE.replace("from = \"plant.theta\"", "from = \"plnat.theta\""));
    assert!(
        e.contains("unknown instance \"plnat\"; did you mean \"plant\"?"),
        "{e}"
    );
    let e = err(&BASE.replace("q_mode = \"fsic\"", "q_mode = \"fsci\""));
    assert!(
        e.contains("\"fsci\" is not an item of Enumeration QMode; did you mean \"fsic\"?"),
        "{e}"
    );
    let e = err(&BASE.replace("kind = \"sine\"", "kind = \"sinus\""));
    assert!(
        e.contains("unknown kind \"sinus\"; did you mean \"sine\"?"),
        "{e}"
    );
    let e = err(&BASE.replace("amplitude = 0.5", "amplitud = 0.5"));
    assert!(e.contains("amplitud"), "{e}");
    let e = resolve(
        BASE,
        &Overrides {
            sets: vec![Set::Text("controller.Kp=1".into())],
            ..Overrides::default()
        },
    )
    .unwrap_err();
    assert!(e.contains("did you mean \"K_p\"?"), "{e}");
    let e = err(&BASE.replace("[experiment]", "[experiment]\nstep_size = 1"));
    assert!(e.contains("step_size"), "{e}");
    // Nothing close: no suggestion.
    let e = err(&BASE.replace("to = \"plant.tau\"", "to = \"plant.zzzzzzzz\""));
    assert!(!e.contains("did you mean"), "{e}");
}

#[test]
fn connections_are_checked_for_causality_and_type() {
    let e = err(&BASE.replace("from = \"controller.tau\"", "from = \"controller.theta\""));
    assert!(
        e.contains("controller.theta is an input, a connection must start at an output"),
        "{e}"
    );
    let e = err(&BASE.replace("to = \"plant.tau\"", "to = \"plant.theta_link\""));
    assert!(e.contains("must end at an input"), "{e}");
    let bad = BASE.replace(
        "from = \"controller.tau\"\nto = \"plant.tau\"",
        "from = \"controller.saturated\"\nto = \"plant.tau\"",
    );
    let e = err(&bad);
    assert!(
        e.contains("type mismatch, controller.saturated is Boolean but plant.tau is Real"),
        "{e}"
    );
}

#[test]
fn an_input_driven_twice_is_refused() {
    let twice =
        format!("{BASE}\n[[connection]]\nfrom = \"controller.d_hat\"\nto = \"plant.tau\"\n");
    let e = err(&twice);
    assert!(
        e.contains("input plant.tau is driven twice: by the connection from controller.tau and by the connection from controller.d_hat"),
        "{e}"
    );
    let both =
        format!("{BASE}\n[[stimulus]]\ninput = \"plant.tau\"\nkind = \"constant\"\nvalue = 1.0\n");
    let e = err(&both);
    assert!(
        e.contains("plant.tau is driven twice") && e.contains("stimulus #3"),
        "{e}"
    );
    let e = resolve(
        BASE,
        &Overrides {
            sets: vec![Set::Text("plant.tau_ext=1.0".into())],
            ..Overrides::default()
        },
    )
    .unwrap_err();
    assert!(e.contains("plant.tau_ext is driven twice"), "{e}");
}

#[test]
fn values_are_checked_against_variable_types_and_settability() {
    let e = err(&BASE.replace("K_p = 2", "K_p = \"three\""));
    assert!(
        e.contains("expected a number for a Real variable, found string"),
        "{e}"
    );
    let e = err(&BASE.replace("K_p = 2", "J_n_calc = 1.0"));
    assert!(e.contains("controller.J_n_calc: cannot be set"), "{e}");
    let e = err(&BASE.replace("q_mode = \"fsic\"", "q_mode = 9"));
    assert!(e.contains("9 is not a value of Enumeration QMode"), "{e}");
    let e = resolve(
        BASE,
        &Overrides {
            sets: vec![Set::Text("plant.model=1.5".into())],
            ..Overrides::default()
        },
    )
    .unwrap_err();
    assert!(e.contains("\"1.5\" is not an Integer"), "{e}");
    let e = resolve(
        BASE,
        &Overrides {
            sets: vec![Set::Text("plant.model".into())],
            ..Overrides::default()
        },
    )
    .unwrap_err();
    assert!(e.contains("expected instance.variable=value"), "{e}");
}

#[test]
fn order_and_grid_are_checked() {
    let plan = resolve(
        &BASE.replace(
            "step = 0.001",
            "step = 0.001\norder = [\"plant\", \"controller\"]",
        ),
        &Overrides::default(),
    )
    .unwrap();
    assert_eq!(plan.order, vec![1, 0]);
    let e = err(&BASE.replace("step = 0.001", "step = 0.001\norder = [\"plant\"]"));
    assert!(e.contains("missing: controller"), "{e}");
    let e = err(&BASE.replace("step = 0.001", "step = 2.0"));
    assert!(e.contains("at least one step"), "{e}");
    let plan = resolve(
        &BASE.replace("stop = 1.0", "stop = 1.0005"),
        &Overrides::default(),
    )
    .unwrap();
    assert_eq!(plan.experiment.steps().unwrap(), 1000);
    assert!(
        plan.warnings[0].contains("not on the grid"),
        "{:?}",
        plan.warnings
    );
    assert_eq!(grid_steps(0.0, 10.0, 0.1), Some(100));
    assert_eq!(grid_steps(0.0, 0.3, 0.1), Some(3));
    assert_eq!(grid_steps(0.0, 0.35, 0.1), Some(3));
    assert_eq!(grid_steps(1.0, 1.0, 0.1), None);
}

#[test]
fn table_stimuli_read_csv_relative_to_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("in.csv"),
        "\"time\",\"tau_ext\",\"other\"\n0,0,5\n1,2,5\n",
    )
    .unwrap();
    let text = BASE.replace(
        "kind = \"sine\"\namplitude = 0.5\nfrequency = 0.4",
        "kind = \"table\"\nfile = \"in.csv\"",
    );
    let (c, p) = (controller(), plant());
    let scenario = Scenario::parse(&text, "s.toml", dir.path()).unwrap();
    let plan = scenario
        .resolve(&[&c, &p], &Overrides::default())
        .unwrap()
        .system;
    assert_eq!(plan.stimuli[1].signal.value(0.5), 1.0);
    let Signal::Table(source) = &plan.stimuli[1].signal else {
        panic!("not a table")
    };
    // Resolved: the column and interpolation explicit, the path absolute.
    assert_eq!(source.column.as_deref(), Some("tau_ext"));
    assert!(source.file.is_absolute());
    let scenario = Scenario::parse(
        &text.replace(
            "file = \"in.csv\"",
            "file = \"in.csv\"\ncolumn = \"tau_ex\"",
        ),
        "s.toml",
        dir.path(),
    )
    .unwrap();
    let e = scenario
        .resolve(&[&c, &p], &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no column \"tau_ex\"; did you mean \"tau_ext\"?"),
        "{e}"
    );
}

#[test]
fn records_can_be_chosen_and_are_checked() {
    let text = format!("{BASE}\n[record]\nvariables = [\"plant.theta\", \"controller.K_p\"]\n");
    let plan = resolve(&text, &Overrides::default()).unwrap();
    let names: Vec<&str> = plan.records.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["plant.theta", "controller.K_p"]);
    let e = err(&format!(
        "{BASE}\n[record]\nvariables = [\"plant.thetta\"]\n"
    ));
    assert!(e.contains("did you mean \"theta\"?"), "{e}");
    let e = err(&format!(
        "{BASE}\n[record]\nvariables = [\"plant.theta\", \"plant.theta\"]\n"
    ));
    assert!(e.contains("plant.theta is recorded twice"), "{e}");
}

#[test]
fn file_level_checks() {
    let e = parse(&BASE.replace("name = \"plant\"", "name = \"controller\""))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("two [[fmu]] entries are named \"controller\""),
        "{e}"
    );
    let e = parse("[experiment]\nstop = 1\nstep = 0.1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("no [[fmu]] entry"), "{e}");
    let e = parse("not toml at all = = =").unwrap_err().to_string();
    assert!(e.starts_with("s.toml:"), "{e}");
    // A control character in an instance name (TOML writes it as an escape).
    let e = parse(&BASE.replace("name = \"plant\"", "name = \"pl\\u0000ant\""))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("instance name \"pl\\0ant\" holds the control character U+0000"),
        "{e}"
    );
    assert!(!e.chars().any(char::is_control), "{e:?}");
}

#[test]
fn edit_distance_and_suggestions() {
    assert_eq!(edit_distance("kitten", "sitting"), 3);
    assert_eq!(edit_distance("", "abc"), 3);
    assert_eq!(edit_distance("tau", "tau"), 0);
    assert_eq!(
        suggest("thta", ["theta", "tau"]),
        "; did you mean \"theta\"?"
    );
    assert_eq!(suggest("xyz", ["theta"]), "");
    assert_eq!("jacobi".parse::<Algorithm>(), Ok(Algorithm::Jacobi));
    assert!("gaus-seidel"
        .parse::<Algorithm>()
        .unwrap_err()
        .contains("did you mean \"gauss-seidel\"?"));
}

#[test]
fn settability_follows_the_fmi_rules() {
    let c = controller();
    let p = plant();
    assert_eq!(
        settable(c.variable("K_p").unwrap()),
        Ok(Phase::Instantiated)
    );
    assert_eq!(
        settable(p.variable("tau").unwrap()),
        Ok(Phase::Instantiated)
    );
    assert!(settable(c.variable("tau").unwrap()).is_err());
    let mut tunable_local = var(
        "gain",
        50,
        Causality::Local,
        Variability::Tunable,
        real_ty(None),
    );
    assert_eq!(settable(&tunable_local), Ok(Phase::Initialization));
    tunable_local.variability = Variability::Fixed;
    assert!(settable(&tunable_local).is_err());
}

#[test]
fn a_stimulus_that_is_not_finite_over_the_run_is_refused_when_the_system_is_built() {
    let e = err(&BASE.replace("frequency = 0.4", "frequency = 1e308"));
    assert!(
        e.contains("stimulus #2 on plant.tau_ext") && e.contains("not finite"),
        "{e}"
    );
}

#[test]
fn a_resolved_system_writes_back_to_a_file_that_resolves_to_it() {
    let plan = resolve(
        &BASE.replace(
            "[[fmu]]\nname = \"plant\"",
            "[[fmu]]\nname = \"plant\"\nno_feedthrough = [\"theta\"]",
        ),
        &Overrides {
            sets: vec![Set::Text("plant.model=0".into())],
            ..Overrides::default()
        },
    )
    .unwrap();
    let text = write(&plan.system).unwrap();
    let file: SystemFile = toml::from_str(&text).unwrap();
    assert_eq!(file, to_file(&plan.system).unwrap());
    assert_eq!(file.fmu[1].no_feedthrough, ["theta"]);
    assert_eq!(file.experiment.algorithm, Some(Algorithm::GaussSeidel));
    // The Enumeration item "fsic" is written as its integer.
    assert_eq!(file.fmu[0].parameters["q_mode"].as_integer(), Some(2));
    let (c, p) = (controller(), plant());
    let again = Scenario::new(file, "written.toml", Path::new("/"))
        .unwrap()
        .resolve(&[&c, &p], &Overrides::default())
        .unwrap()
        .system;
    assert_eq!(again, plan.system);
}

#[test]
fn a_connection_factor_and_offset_resolve_to_a_transform_and_write_back() {
    let text = BASE.replace(
        "from = \"controller.tau\"\nto = \"plant.tau\"\n",
        "from = \"controller.tau\"\nto = \"plant.tau\"\nfactor = 2.0\noffset = -0.25\n",
    );
    let plan = resolve(&text, &Overrides::default()).unwrap();
    assert_eq!(
        plan.connections[0].transform,
        Some(crate::system::Transform {
            factor: 2.0,
            offset: -0.25
        })
    );
    assert_eq!(plan.connections[1].transform, None);
    let file: SystemFile = toml::from_str(&write(&plan.system).unwrap()).unwrap();
    assert_eq!(file.connection[0].factor, Some(2.0));
    assert_eq!(file.connection[1].factor, None);
    let (c, p) = (controller(), plant());
    let again = Scenario::new(file, "written.toml", Path::new("/"))
        .unwrap()
        .resolve(&[&c, &p], &Overrides::default())
        .unwrap()
        .system;
    assert_eq!(again, plan.system);
    // Only offset: the factor defaults to 1.
    let text = BASE.replace(
        "from = \"plant.theta\"\nto = \"controller.theta\"\n",
        "from = \"plant.theta\"\nto = \"controller.theta\"\noffset = 0.5\n",
    );
    let plan = resolve(&text, &Overrides::default()).unwrap();
    assert_eq!(
        plan.connections[1].transform,
        Some(crate::system::Transform {
            factor: 1.0,
            offset: 0.5
        })
    );
}

#[test]
fn the_same_variable_set_twice_is_refused_naming_it() {
    let e = resolve(
        BASE,
        &Overrides {
            sets: vec![
                Set::Text("controller.K_p=5.5".into()),
                Set::Text("plant.model=0".into()),
                Set::Text(" controller.K_p = 6".into()),
            ],
            ..Overrides::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(
            "--set  controller.K_p = 6: controller.K_p is already set by --set controller.K_p=5.5"
        ),
        "{e}"
    );
}

fn typed(sets: Vec<Set>) -> Result<Plan, String> {
    resolve(
        BASE,
        &Overrides {
            sets,
            ..Overrides::default()
        },
    )
}

#[test]
fn typed_sets_follow_the_rules_of_a_value_in_the_file() {
    let plan = typed(vec![
        Set::typed("plant", "model", Value::Int64(0)),
        // Any number sets a Real; an item name or an integer an Enumeration.
        Set::typed("controller", "K_p", Value::Int64(4)),
        Set::typed("controller", "q_mode", Value::String("fsic".into())),
    ])
    .unwrap();
    let value = |n: &str| {
        plan.start_values
            .iter()
            .find(|f| f.port.name == n)
            .map(|f| f.value.clone())
            .unwrap()
    };
    assert_eq!(value("plant.model"), Value::Int32(0));
    assert_eq!(value("controller.K_p"), Value::Float64(4.0));
    assert_eq!(value("controller.q_mode"), Value::Int32(2));
    let plan = typed(vec![
        Set::typed("controller", "q_mode", Value::UInt8(1)),
        Set::typed("controller", "K_p", Value::Float32(0.5)),
    ])
    .unwrap();
    let given: Vec<&Value> = plan.start_values.iter().map(|s| &s.value).collect();
    assert!(given.contains(&&Value::Int32(1)), "{given:?}");
    assert!(given.contains(&&Value::Float64(0.5)), "{given:?}");
}

#[test]
fn typed_sets_are_refused_as_set_instance_variable() {
    let e = |sets| typed(sets).unwrap_err();
    assert!(
        e(vec![Set::typed("plant", "nope", Value::Float64(1.0))])
            .contains("set plant.nope: plant has no variable \"nope\""),
        "{}",
        e(vec![Set::typed("plant", "nope", Value::Float64(1.0))])
    );
    let m = e(vec![Set::typed("plant", "model", Value::Float64(1.5))]);
    assert!(
        m.contains("set plant.model: expected an integer for a Integer variable, found Float64"),
        "{m}"
    );
    let m = e(vec![Set::typed("plant", "model", Value::Int64(1 << 40))]);
    assert!(
        m.contains("1099511627776 is out of the Integer range"),
        "{m}"
    );
    let m = e(vec![Set::typed("controller", "q_mode", Value::Int64(7))]);
    assert!(m.contains("7 is not a value of Enumeration QMode"), "{m}");
    let m = e(vec![Set::typed("controller", "K_p", Value::Boolean(true))]);
    assert!(
        m.contains("expected a number for a Real variable, found Boolean"),
        "{m}"
    );
    let m = e(vec![Set::typed(
        "controller",
        "K_p",
        Value::Float64(f64::NAN),
    )]);
    assert!(m.contains("nan is not finite"), "{m}");
    let m = e(vec![Set::typed("plant", "theta", Value::Float64(1.0))]);
    assert!(m.contains("set plant.theta: cannot be set"), "{m}");
    // A variable given twice, once as text and once typed, is named with both.
    let m = e(vec![
        Set::Text("plant.model=1".into()),
        Set::typed("plant", "model", Value::Int32(0)),
    ]);
    assert!(
        m.contains("set plant.model: plant.model is already set by --set plant.model=1"),
        "{m}"
    );
}

#[test]
fn a_written_system_refuses_values_toml_cannot_hold() {
    let mut plan = typed(Vec::new()).unwrap();
    let port = plan.start_values[0].port.clone();
    plan.system.start_values[0].value = Value::UInt64(u64::MAX);
    plan.system.start_values[0].port.ty = ValueType::UInt64;
    let e = write(&plan.system).unwrap_err().to_string();
    assert!(
        e.contains(&format!(
            "{}: the UInt64 value 18446744073709551615",
            port.name
        )),
        "{e}"
    );
    plan.system.start_values[0].value = Value::Binary(vec![1, 255]);
    let file = to_file(&plan.system).unwrap();
    let written = &file.fmu[port.instance].parameters[port.variable()];
    assert_eq!(written.as_array().map(|a| a.len()), Some(2));
}
