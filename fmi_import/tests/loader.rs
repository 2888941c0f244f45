//! The loader and the instance wrapper against a real shared library: the C test FMU.

mod support;

use fmi_import::{Fmu, InstanceError, InstanceOptions, LoadError, Status};
use std::sync::{Arc, Mutex};

#[test]
fn loads_instantiates_steps_and_saves_state() {
    let dir = tempfile::tempdir().unwrap();
    let path = support::fake_fmu(dir.path(), "fake");
    let fmu = Fmu::load(&path).unwrap();
    assert_eq!(fmu.model_description().model_name, "fake");
    assert_eq!(fmu.binary(), "binaries/linux64/fake.so");
    assert_eq!(fmu.version(), "2.0");
    assert_eq!(fmu.types_platform(), "default");
    assert!(fmu.resource_uri().starts_with("file:///"));
    assert!(fmu.resource_uri().ends_with("/resources"));
    assert!(fmu.warnings().is_empty(), "{:?}", fmu.warnings());
    let unpacked = fmu.unpacked_dir().to_path_buf();
    assert!(unpacked.join("modelDescription.xml").is_file());

    let lines: Arc<Mutex<Vec<String>>> = Arc::default();
    let sink = lines.clone();
    let options = InstanceOptions {
        on_line: Some(Arc::new(move |l| sink.lock().unwrap().push(l.to_string()))),
        ..InstanceOptions::default()
    };
    let mut inst = fmu.instantiate("one", &options).unwrap();
    // The logger shim formatted "instantiated %s (%d%%)".
    assert_eq!(
        lines.lock().unwrap()[0],
        "[one] fmi2OK logEvents: instantiated one (100%)"
    );
    assert_eq!(inst.recent_log()[0].category, "logEvents");

    inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    inst.set_real(&[0], &[2.0]).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[1], &[3.0]).unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.do_step(0.0, 0.5, true).unwrap(), Status::Ok);
    let mut v = [0.0; 2];
    inst.get_real(&[2, 3], &mut v).unwrap();
    assert_eq!(v, [3.0, 6.0], "x = k u h, y = k u");
    let mut n = [0];
    inst.get_integer(&[4], &mut n).unwrap();
    assert_eq!(n, [1]);
    let mut b = [false];
    inst.get_boolean(&[8], &mut b).unwrap();
    assert_eq!(b, [true]);
    inst.set_boolean(&[8], &[false]).unwrap();
    inst.get_boolean(&[8], &mut b).unwrap();
    assert_eq!(b, [false]);
    let mut s = [String::new()];
    inst.set_string(&[9], &["hello"]).unwrap();
    inst.get_string(&[9], &mut s).unwrap();
    assert_eq!(s[0], "hello");
    assert_eq!(inst.last_successful_time().unwrap(), 0.5);
    assert!(!inst.terminated().unwrap());
    assert_eq!(inst.do_step_status().unwrap(), Status::Ok);

    // Save, step on, restore, and the serialised copy restores too.
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    inst.do_step(0.5, 0.5, true).unwrap();
    inst.get_real(&[2], &mut v[..1]).unwrap();
    assert_eq!(v[0], 6.0);
    inst.set_fmu_state(&state).unwrap();
    inst.get_real(&[2], &mut v[..1]).unwrap();
    assert_eq!(v[0], 3.0);
    inst.do_step(0.5, 0.5, true).unwrap();
    let copy = inst.deserialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&copy).unwrap();
    inst.get_real(&[2], &mut v[..1]).unwrap();
    assert_eq!(v[0], 3.0);
    inst.free_fmu_state(state).unwrap();
    inst.free_fmu_state(copy).unwrap();

    // Bad arguments are refused without calling the FMU.
    let err = inst.get_real(&[2, 3], &mut v[..1]).unwrap_err();
    assert!(
        err.to_string().contains("2 value references but 1 values"),
        "{err}"
    );
    let err = inst.set_string(&[9], &["a\0b"]).unwrap_err();
    assert!(matches!(err, InstanceError::Argument { .. }));
    // An unknown value reference is the FMU's fmi2Error, with its logged reason.
    let err = inst.get_real(&[99], &mut v[..1]).unwrap_err();
    assert_eq!(err.status(), Some(Status::Error));
    assert!(inst
        .recent_log()
        .last()
        .unwrap()
        .message
        .contains("unknown value reference 99"));

    inst.terminate().unwrap();
    drop(inst);
    drop(fmu);
    assert!(!unpacked.exists(), "the unpacked directory is removed");
}

#[test]
fn a_state_of_another_instance_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::load(&support::fake_fmu(dir.path(), "fake")).unwrap();
    let mut a = fmu.instantiate("a", &InstanceOptions::default()).unwrap();
    let mut b = fmu.instantiate("b", &InstanceOptions::default()).unwrap();
    let state = a.get_fmu_state().unwrap();
    let err = b.set_fmu_state(&state).unwrap_err();
    assert!(
        err.to_string().contains("not made by this instance"),
        "{err}"
    );
    a.free_fmu_state(state).unwrap();
}

#[test]
fn the_directory_lives_as_long_as_an_instance() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::load(&support::fake_fmu(dir.path(), "fake")).unwrap();
    let unpacked = fmu.unpacked_dir().to_path_buf();
    let mut inst = fmu.instantiate("a", &InstanceOptions::default()).unwrap();
    drop(fmu);
    assert!(unpacked.exists());
    inst.setup_experiment(None, 0.0, None).unwrap();
    drop(inst);
    assert!(!unpacked.exists());
}

#[test]
fn fatal_stops_every_call_on_every_instance_of_the_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::load(&support::fake_fmu(dir.path(), "fake")).unwrap();
    let mut a = fmu.instantiate("a", &InstanceOptions::default()).unwrap();
    let mut b = fmu.instantiate("b", &InstanceOptions::default()).unwrap();
    for inst in [&mut a, &mut b] {
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
    }
    a.set_real(&[6], &[0.1]).unwrap();
    a.set_integer(&[7], &[4]).unwrap();
    let err = a.do_step(0.0, 0.5, true).unwrap_err();
    assert_eq!(err.status(), Some(Status::Fatal));
    assert!(fmu.is_fatal() && b.is_fatal());
    let err = b.do_step(0.0, 0.5, true).unwrap_err();
    assert!(matches!(err, InstanceError::AfterFatal { .. }), "{err}");
    assert!(fmu.instantiate("c", &InstanceOptions::default()).is_err());
    // Dropping must not call fmi2FreeInstance; the process survives either way, so this
    // is checked through the trace in the command-line tests.
}

#[test]
fn a_binary_missing_functions_is_refused_naming_every_one() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "few", &["ONLY_A_FEW"]);
    let path = dir.path().join("few.fmu");
    support::pack(
        &path,
        &support::xml(support::GUID, "few"),
        Some(&so),
        "few",
        &[],
    );
    let err = match Fmu::load(&path) {
        Err(e) => e,
        Ok(_) => panic!("a binary with three functions was accepted"),
    };
    let LoadError::MissingFunctions { missing, .. } = &err else {
        panic!("{err}")
    };
    // Three of 24 required functions are exported; the claimed state functions are missing
    // too.
    assert!(missing.contains(&"fmi2GetTypesPlatform".to_string()));
    assert!(missing.contains(&"fmi2FreeInstance".to_string()));
    assert!(!missing.contains(&"fmi2DoStep".to_string()));
    assert_eq!(
        missing.iter().filter(|m| !m.contains("needed for")).count(),
        21
    );
    assert!(missing
        .iter()
        .any(|m| m == "fmi2GetFMUstate (needed for canGetAndSetFMUstate=\"true\")"));
    let text = err.to_string();
    assert!(
        text.contains("does not export") && text.contains("fmi2SetReal"),
        "{text}"
    );
}

#[test]
fn an_optional_function_missing_without_its_capability_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = support::fake_fmu_with(dir.path(), "nocancel", &["OMIT_CANCEL_STEP"]);
    let fmu = Fmu::load(&path).unwrap();
    assert_eq!(fmu.warnings().len(), 1, "{:?}", fmu.warnings());
    assert!(fmu.warnings()[0].contains("fmi2CancelStep"));
    let mut inst = fmu.instantiate("a", &InstanceOptions::default()).unwrap();
    let err = inst.cancel_step().unwrap_err();
    assert!(matches!(err, InstanceError::NotExported { .. }), "{err}");
}

#[test]
fn a_wrong_guid_fails_instantiation_with_the_fmu_message() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "fake", &[]);
    let path = dir.path().join("guid.fmu");
    support::pack(
        &path,
        &support::xml("{another-guid}", "fake"),
        Some(&so),
        "fake",
        &[],
    );
    let fmu = Fmu::load(&path).unwrap();
    let err = match fmu.instantiate("a", &InstanceOptions::default()) {
        Err(e) => e,
        Ok(_) => panic!("instantiated with a wrong GUID"),
    };
    let text = err.to_string();
    assert!(
        text.contains("fmi2Instantiate returned NULL (GUID {another-guid})")
            && text.contains("wrong GUID {another-guid}, expected {fake-0000-guid}"),
        "{text}"
    );
}

#[test]
fn structural_problems_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "fake", &[]);
    // No binary for linux64.
    let path = dir.path().join("nobin.fmu");
    support::pack(
        &path,
        &support::xml(support::GUID, "fake"),
        None,
        "fake",
        &[("binaries/win64/fake.dll", b"MZ")],
    );
    let err = Fmu::load(&path).err().unwrap().to_string();
    assert!(
        err.contains("no binary binaries/linux64/fake.so (platforms in the archive: win64)"),
        "{err}"
    );
    // No CoSimulation element.
    let me_only = support::xml(support::GUID, "fake").replace(
        "<CoSimulation modelIdentifier=\"fake\" canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\"/>",
        "<ModelExchange modelIdentifier=\"fake\"/>",
    );
    let path = dir.path().join("me.fmu");
    support::pack(&path, &me_only, Some(&so), "fake", &[]);
    let err = Fmu::load(&path).err().unwrap().to_string();
    assert!(err.contains("not a co-simulation FMU"), "{err}");
    // No modelDescription.xml.
    let path = dir.path().join("empty.fmu");
    {
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        zip.start_file("readme.txt", zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.finish().unwrap();
    }
    let err = Fmu::load(&path).err().unwrap().to_string();
    assert!(err.contains("no modelDescription.xml"), "{err}");
    // A malicious entry.
    let path = dir.path().join("evil.fmu");
    support::pack(
        &path,
        &support::xml(support::GUID, "fake"),
        Some(&so),
        "fake",
        &[("../../evil.sh", b"rm -rf /")],
    );
    let err = Fmu::load(&path).err().unwrap().to_string();
    assert!(
        err.contains("entry \"../../evil.sh\" contains a \"..\" component"),
        "{err}"
    );
}

#[test]
fn an_omitted_output_in_initial_unknowns_is_only_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "fake", &[]);
    let defective = support::xml(support::GUID, "fake").replace(
        "      <Unknown index=\"3\"/>\n      <Unknown index=\"4\"/>\n      <Unknown index=\"5\"/>\n",
        "      <Unknown index=\"3\"/>\n",
    );
    assert_ne!(defective, support::xml(support::GUID, "fake"));
    let path = dir.path().join("defect.fmu");
    support::pack(&path, &defective, Some(&so), "fake", &[]);
    let fmu = Fmu::load(&path).unwrap();
    assert!(
        fmu.warnings().iter().any(|w| w.contains("InitialUnknowns")),
        "{:?}",
        fmu.warnings()
    );
}

#[test]
fn an_fmu_instantiable_once_refuses_a_second_instance() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "fake", &[]);
    let once = support::xml(support::GUID, "fake").replace(
        "canSerializeFMUstate=\"true\"",
        "canSerializeFMUstate=\"true\" canBeInstantiatedOnlyOncePerProcess=\"true\"",
    );
    let path = dir.path().join("once.fmu");
    support::pack(&path, &once, Some(&so), "fake", &[]);
    let fmu = Fmu::load(&path).unwrap();
    let _first = fmu.instantiate("a", &InstanceOptions::default()).unwrap();
    let err = match fmu.instantiate("b", &InstanceOptions::default()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a second instance was created"),
    };
    assert!(err.contains("only once per process"), "{err}");
}
