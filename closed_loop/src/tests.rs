use super::*;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_committed_scenarios_are_written_from_the_loop() {
    for name in SCENARIOS {
        let path = root().join("scenarios").join(format!("{name}.toml"));
        let committed = std::fs::read_to_string(&path).unwrap();
        assert!(
            committed == scenario_file(name).unwrap(),
            "{} is not what closed_loop::{name} writes: run `cargo xtask scenarios`",
            path.display()
        );
    }
    assert_eq!(scenario_file("nope"), None);
}

#[test]
fn a_loop_reads_back_as_its_system_file() {
    for l in [
        compliance("c.fmu", "p.fmu", 1.0, 0.5),
        tracking("c.fmu", "p.fmu", 0.4, 0.5),
        stability("c.fmu", "p.fmu", 0.05),
    ] {
        let back: SystemFile = toml::from_str(&l.to_toml()).unwrap();
        assert_eq!(back, l.system_file());
    }
}

#[test]
fn the_fields_are_what_the_file_says() {
    let mut l = stability("c.fmu", "p.fmu", 0.05);
    l.q_mode = QMode::Conventional;
    l.model = PlantModel::TwoInertia;
    l.algorithm = Algorithm::Jacobi;
    l.stop = 6.0;
    let f = l.system_file();
    assert_eq!(f.experiment.stop, 6.0);
    assert_eq!(f.experiment.step, STEP);
    assert_eq!(f.experiment.algorithm, Some(Algorithm::Jacobi));
    let controller = &f.fmu[0].parameters;
    assert_eq!(controller["q_mode"], toml::Value::Integer(1));
    assert_eq!(controller["Ts"], toml::Value::Float(STEP));
    let plant = &f.fmu[1].parameters;
    assert_eq!(plant["model"], toml::Value::Integer(1));
    assert_eq!(plant["theta0"], toml::Value::Float(0.05));
    assert_eq!(f.stimulus[1].input, "plant.tau_ext");
    assert_eq!(f.stimulus[1].signal, Signal::Constant { value: 0.0 });
    assert_eq!(
        compliance("c.fmu", "p.fmu", 2.0, 0.25)
            .system_file()
            .stimulus[1]
            .signal,
        sine(0.25, 2.0)
    );
    assert_eq!(
        tracking("c.fmu", "p.fmu", 0.4, 0.5).system_file().fmu[0].parameters["feedforward"],
        toml::Value::Boolean(true)
    );
}

#[test]
fn the_ssp_system_file_is_the_loop_without_what_ssp_cannot_carry() {
    let mut l = stability("c.fmu", "p.fmu", 0.05);
    l.plant_params
        .push(("tau_ext".into(), toml::Value::Float(-0.1)));
    let full = l.system_file();
    let ssp = l.ssp_system_file();
    assert!(ssp.stimulus.is_empty());
    assert_eq!(ssp.record.variables, None);
    assert!(!ssp.fmu[0].parameters.contains_key("Ts"));
    assert_eq!(
        ssp.fmu[0].parameters["q_mode"],
        full.fmu[0].parameters["q_mode"]
    );
    assert_eq!(ssp.fmu[1], full.fmu[1]);
    assert_eq!(ssp.fmu[1].parameters["tau_ext"], toml::Value::Float(-0.1));
    assert_eq!(
        (ssp.experiment, ssp.connection),
        (full.experiment, full.connection)
    );
}
