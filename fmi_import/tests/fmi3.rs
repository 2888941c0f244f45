//! The FMI 3.0 importer over the Reference FMUs (every value type, arrays) and over the C
//! test FMU `support/fake_fmu3.c` for what they never do: a failing step, termination, an
//! early return, a wrong token, a fatal status, and log lines with a NULL environment.

mod support;

use std::sync::{Arc, Mutex};

use fmi_import::{FailureKind, Fmi3Slave, Fmu, Fmu3, InstanceOptions, Slave, StepEnd};

fn started(fmu: &Fmu3, name: &str, setup: impl FnOnce(&mut Fmi3Slave)) -> Fmi3Slave {
    let mut s = fmu.slave(name, &InstanceOptions::default()).unwrap();
    setup(&mut s);
    s.enter_initialization_mode(Some(1e-6), 0.0, Some(2.0))
        .unwrap();
    s.exit_initialization_mode().unwrap();
    s
}

#[test]
fn feedthrough_passes_every_value_type_through() {
    let fmu = Fmu3::load(&support::reference_fmu("Feedthrough")).unwrap();
    assert_eq!(fmu.version(), "3.0");
    assert_eq!(fmu.binary(), "binaries/x86_64-linux/Feedthrough.so");
    assert!(fmu.warnings().is_empty(), "{:?}", fmu.warnings());
    let mut s = started(&fmu, "ft", |_| {});
    s.set_float32(&[1], &[0.1]).unwrap();
    s.set_float64(&[7], &[-2.5]).unwrap();
    s.set_int8(&[11], &[-8]).unwrap();
    s.set_uint8(&[13], &[200]).unwrap();
    s.set_int16(&[15], &[-300]).unwrap();
    s.set_uint16(&[17], &[60000]).unwrap();
    s.set_int32(&[19], &[-70000]).unwrap();
    s.set_uint32(&[21], &[4_000_000_000]).unwrap();
    s.set_int64(&[23], &[-1 << 40]).unwrap();
    s.set_uint64(&[25], &[u64::MAX]).unwrap();
    s.set_boolean(&[27], &[true]).unwrap();
    s.set_string(&[29], &["hello"]).unwrap();
    s.set_binary(&[31], &[&[0xde, 0xad][..]]).unwrap();
    s.set_int64(&[33], &[2]).unwrap();
    assert_eq!(s.do_step(0.0, 0.1).unwrap(), StepEnd::complete(0.1));
    let mut f32s = [0.0f32];
    s.get_float32(&[2], &mut f32s).unwrap();
    assert_eq!(f32s, [0.1]);
    let mut f64s = [0.0];
    s.get_float64(&[8], &mut f64s).unwrap();
    assert_eq!(f64s, [-2.5]);
    let (mut a, mut b, mut c, mut d) = ([0i8], [0u8], [0i16], [0u16]);
    s.get_int8(&[12], &mut a).unwrap();
    s.get_uint8(&[14], &mut b).unwrap();
    s.get_int16(&[16], &mut c).unwrap();
    s.get_uint16(&[18], &mut d).unwrap();
    assert_eq!((a, b, c, d), ([-8], [200], [-300], [60000]));
    let (mut e, mut f, mut g, mut h) = ([0i32], [0u32], [0i64], [0u64]);
    s.get_int32(&[20], &mut e).unwrap();
    s.get_uint32(&[22], &mut f).unwrap();
    s.get_int64(&[24], &mut g).unwrap();
    s.get_uint64(&[26], &mut h).unwrap();
    assert_eq!(
        (e, f, g, h),
        ([-70000], [4_000_000_000], [-1 << 40], [u64::MAX])
    );
    let mut flags = [false];
    s.get_boolean(&[28], &mut flags).unwrap();
    assert_eq!(flags, [true]);
    let mut texts = [String::new()];
    s.get_string(&[30], &mut texts).unwrap();
    assert_eq!(texts, ["hello"]);
    let mut blobs = [Vec::new()];
    s.get_binary(&[32], &mut blobs).unwrap();
    assert_eq!(blobs, [vec![0xde, 0xad]]);
    let mut option = [0i64];
    s.get_int64(&[34], &mut option).unwrap();
    assert_eq!(option, [2]);
    s.terminate().unwrap();
    s.free_instance();
}

#[test]
fn an_array_variable_is_one_reference_and_many_values() {
    let fmu = Fmu3::load(&support::reference_fmu("StateSpace")).unwrap();
    let mut s = started(&fmu, "ss", |_| {});
    // u = [1 2 3] (its start); y = C x + D u with C = D = I and x(0) = 0.
    s.set_float64(&[9], &[1.0, 2.0, 3.0]).unwrap();
    let mut y = [0.0; 3];
    s.get_float64(&[10], &mut y).unwrap();
    assert_eq!(y, [1.0, 2.0, 3.0]);
    s.do_step(0.0, 1.0).unwrap();
    s.get_float64(&[10], &mut y).unwrap();
    assert!(y.iter().zip([1.0, 2.0, 3.0]).all(|(a, b)| *a > b), "{y:?}");
    // Fewer values than the array has: the FMU refuses, the slave reports it.
    let f = s.get_float64(&[10], &mut [0.0; 2]).unwrap_err();
    assert_eq!(f.kind, FailureKind::Error);
}

#[test]
fn the_reference_fmus_step_to_their_stop_time() {
    for name in ["BouncingBall", "Dahlquist"] {
        let fmu = Fmu3::load(&support::reference_fmu(name)).unwrap();
        let mut s = started(&fmu, name, |_| {});
        let mut t = 0.0;
        for k in 1..=10 {
            let end = s.do_step(t, 0.1).unwrap();
            assert!(!end.terminate && !end.early_return, "{name}");
            t = f64::from(k) * 0.1;
        }
        let mut x = [f64::NAN];
        s.get_float64(&[1], &mut x).unwrap();
        assert!(x[0].is_finite(), "{name}");
        s.terminate().unwrap();
    }
}

#[test]
fn log_lines_are_attributed_to_the_instance_and_initialisation_gets_the_experiment() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu3::load(&support::fake_fmu3(dir.path(), "fake", &[])).unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let sink = seen.clone();
    let options = InstanceOptions {
        on_line: Some(Arc::new(move |l| sink.lock().unwrap().push(l.to_string()))),
        ..InstanceOptions::default()
    };
    let mut a = fmu.slave("first", &options).unwrap();
    let mut b = fmu.slave("second", &options).unwrap();
    a.enter_initialization_mode(Some(1e-6), 0.5, Some(2.0))
        .unwrap();
    b.enter_initialization_mode(None, 0.0, None).unwrap();
    let lines = seen.lock().unwrap().clone();
    assert_eq!(
        lines,
        [
            "[first] fmi3OK logEvents: init 1 1e-06 0.5 1 2",
            "[second] fmi3OK logEvents: init 0 0 0 0 0"
        ]
    );
    assert_eq!(a.recent_log(), [lines[0].clone()]);
    a.free_instance();
    assert_eq!(a.recent_log(), [lines[0].clone()]);
}

#[test]
fn the_fakes_own_types_go_through_by_value_reference_and_count() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu3::load(&support::fake_fmu3(dir.path(), "fake", &[])).unwrap();
    let mut s = started(&fmu, "s", |s| {
        s.set_string(&[11], &["renamed"]).unwrap();
        s.set_binary(&[12], &[&[7u8, 8, 9][..]]).unwrap();
    });
    s.set_float64(&[1], &[2.0]).unwrap();
    s.do_step(0.0, 0.25).unwrap();
    let mut v = [0.0f32; 3];
    s.get_float32(&[8], &mut v).unwrap();
    assert_eq!(v, [0.5, 1.0, 1.5]);
    let (mut n, mut p) = ([0u16], [false]);
    s.get_uint16(&[10], &mut n).unwrap();
    s.get_boolean(&[9], &mut p).unwrap();
    assert_eq!((n, p), ([1], [true]));
    let mut label = [String::new()];
    s.get_string(&[11], &mut label).unwrap();
    assert_eq!(label, ["renamed"]);
    let mut blob = [Vec::new()];
    s.get_binary(&[12], &mut blob).unwrap();
    assert_eq!(blob, [vec![7, 8, 9]]);
    // Fewer values than the array asked for: refused by the FMU, an error here.
    let f = s.get_float32(&[8], &mut [0.0f32; 2]).unwrap_err();
    assert_eq!(f.kind, FailureKind::Error);
    assert!(
        s.recent_log().last().unwrap().contains("nValues is less"),
        "{:?}",
        s.recent_log()
    );
}

/// The fake set up to misbehave, `behaviour` of its header, in steps ending after 0.25.
fn misbehaving(fmu: &Fmu3, name: &str, behaviour: i32, status: i32) -> Fmi3Slave {
    let mut s = started(fmu, name, |s| {
        s.set_int32(&[5, 7], &[behaviour, status]).unwrap();
        s.set_float64(&[6], &[0.25]).unwrap();
    });
    assert_eq!(s.do_step(0.0, 0.2).unwrap(), StepEnd::complete(0.2));
    s
}

#[test]
fn a_step_ends_as_its_out_arguments_say() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu3::load(&support::fake_fmu3(dir.path(), "fake", &[])).unwrap();
    // terminateSimulation: the run ends at t + h (lastSuccessfulTime, -1 here, is not read).
    let end = misbehaving(&fmu, "t", 2, 0).do_step(0.2, 0.2).unwrap();
    assert_eq!(
        end,
        StepEnd {
            terminate: true,
            early_return: false,
            last_successful_time: 0.4,
            warning: false,
        }
    );
    // An early return reports lastSuccessfulTime, for the master to refuse.
    let end = misbehaving(&fmu, "e", 3, 0).do_step(0.2, 0.2).unwrap();
    assert!(end.early_return && !end.terminate && !end.warning);
    assert_eq!(end.last_successful_time, 0.2 + 0.1);
    // The same with fmi3Warning: the status is kept for the report.
    let end = misbehaving(&fmu, "w", 5, 0).do_step(0.2, 0.2).unwrap();
    assert!(end.early_return && !end.terminate && end.warning);
    // fmi3Discard with terminateSimulation ends the run as FMI 2.0's fmi2Terminated does.
    let end = misbehaving(&fmu, "d", 4, 0).do_step(0.2, 0.2).unwrap();
    assert!(end.terminate);
    // fmi3Discard alone, fmi3Error and fmi3Fatal are failures of their class.
    let f = misbehaving(&fmu, "d2", 1, 2).do_step(0.2, 0.2).unwrap_err();
    assert_eq!(
        (f.kind, f.message.as_str()),
        (FailureKind::Discard, "terminateSimulation is false")
    );
    let mut s = misbehaving(&fmu, "err", 1, 3);
    let f = s.do_step(0.2, 0.2).unwrap_err();
    assert_eq!(f.kind, FailureKind::Error);
    assert!(s.recent_log().last().unwrap().contains("failing as asked"));
    let mut s = misbehaving(&fmu, "fatal", 1, 4);
    assert_eq!(s.do_step(0.2, 0.2).unwrap_err().kind, FailureKind::Fatal);
    assert!(fmu.is_fatal());
    let f = s.get_float64(&[3], &mut [0.0]).unwrap_err();
    assert_eq!(f.kind, FailureKind::Fatal);
    assert!(f.message.contains("returned fmi3Fatal"), "{}", f.message);
    s.abandon();
}

#[test]
fn a_null_environment_is_never_dereferenced() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu3::load(&support::fake_fmu3(dir.path(), "fake", &["LOG_NULL_ENV"])).unwrap();
    let mut s = started(&fmu, "s", |_| {});
    s.do_step(0.0, 0.1).unwrap();
    // The lines went to stderr as unattributed, none to the instance.
    assert!(s.recent_log().is_empty(), "{:?}", s.recent_log());
}

fn load_err(path: &std::path::Path) -> String {
    match Fmu3::load(path) {
        Ok(_) => panic!("{} loads", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_fmus_are_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile3(dir.path(), "bin", &[]);
    // A wrong token: fmi3InstantiateCoSimulation returns NULL, with the FMU's reason.
    let wrong = dir.path().join("wrong_token.fmu");
    support::pack3(
        &wrong,
        &support::xml3("{other}", "fake3"),
        Some((&so, "x86_64-linux")),
        "fake3",
    );
    let fmu = Fmu3::load(&wrong).unwrap();
    let e = fmu
        .slave("w", &InstanceOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("fmi3InstantiateCoSimulation returned NULL (instantiationToken {other}): wrong instantiationToken"), "{e}");
    // A binary for FMI 2.0's platform directory only.
    let old = dir.path().join("linux64_only.fmu");
    support::pack3(
        &old,
        &support::xml3(support::TOKEN3, "fake3"),
        Some((&so, "linux64")),
        "fake3",
    );
    let e = load_err(&old);
    assert!(e.contains("linux64_only.fmu: no binary binaries/x86_64-linux/fake3.so (platforms in the archive: linux64)"), "{e}");
    // fmiVersion 3.1.
    let v31 = dir.path().join("v31.fmu");
    support::pack3(
        &v31,
        &support::xml3(support::TOKEN3, "fake3")
            .replace("fmiVersion=\"3.0\"", "fmiVersion=\"3.1\""),
        None,
        "fake3",
    );
    let e = load_err(&v31);
    assert!(
        e.contains("v31.fmu: modelDescription.xml: fmiVersion=\"3.1\" is not FMI 2.0 or FMI 3.0"),
        "{e}"
    );
    // The FMI 3.0 loader refuses an FMI 2.0 FMU by name.
    let e = load_err(&support::fake_fmu(dir.path(), "two"));
    assert!(
        e.ends_with("two.fmu: the FMU is FMI 2.0, not FMI 3.0"),
        "{e}"
    );
    // A missing function is named.
    let lib = dir.path().join("empty.so");
    let c = dir.path().join("empty.c");
    std::fs::write(&c, "int nothing(void) { return 0; }\n").unwrap();
    assert!(std::process::Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&lib)
        .arg(&c)
        .status()
        .unwrap()
        .success());
    let empty = dir.path().join("empty.fmu");
    support::pack3(
        &empty,
        &support::xml3(support::TOKEN3, "fake3"),
        Some((&lib, "x86_64-linux")),
        "fake3",
    );
    let e = load_err(&empty);
    assert!(
        e.contains("does not export 34 required fmi3 functions: fmi3GetVersion, "),
        "{e}"
    );
    // No co-simulation interface.
    let me = dir.path().join("me.fmu");
    let xml = support::xml3(support::TOKEN3, "fake3").replace("<CoSimulation", "<ModelExchange");
    support::pack3(&me, &xml, None, "fake3");
    let e = load_err(&me);
    assert!(e.contains("me.fmu: modelDescription.xml line 2: the FMU has no <CoSimulation> interface (ModelExchange)"), "{e}");
}

#[test]
fn the_loader_of_both_versions_takes_fmi3_with_its_fmi2_view() {
    let fmu = Fmu::load(&support::reference_fmu("Dahlquist")).unwrap();
    assert_eq!(fmu.fmi_version(), fmi_import::FmiVersion::Fmi3);
    assert_eq!(fmu.binary(), "binaries/x86_64-linux/Dahlquist.so");
    let x = fmu.model_description().variable("x").unwrap();
    assert_eq!(x.value_reference, 1);
    assert!(fmu.fmi3().unwrap().description().variable("k").is_some());
    let mut s = fmu.slave("d", &InstanceOptions::default()).unwrap();
    assert_eq!(s.fmi_version(), fmi_import::FmiVersion::Fmi3);
    s.enter_initialization_mode(None, 0.0, Some(1.0)).unwrap();
    s.exit_initialization_mode().unwrap();
    s.do_step(0.0, 0.1).unwrap();
    let mut v = [0.0];
    s.get_float64(&[1], &mut v).unwrap();
    assert_eq!(v, [0.9]);
    let e = fmu
        .instantiate("i", &InstanceOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("the FMU is FMI 3.0"), "{e}");
}

/// An FMI 3.0 FMU whose gets return fmi3OK but leave the last value unwritten: a get of
/// every type, an array's included, is refused naming the function, the status and the
/// values left, as FMI 2.0's are.
#[test]
fn a_get_that_writes_fewer_values_than_asked_is_refused_for_every_type() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu3::load(&support::fake_fmu3(dir.path(), "short", &["SHORT_WRITE"])).unwrap();
    let mut s = started(&fmu, "s", |_| {});
    let message = |function: &str, left: usize, asked: usize, first: usize| {
        format!(
            "s: {function} returned fmi3OK but left {left} of the {asked} values asked for \
             unwritten (the first at index {first})"
        )
    };
    let refused = |r: fmi_import::SlaveResult| {
        let f = r.unwrap_err();
        assert_eq!(f.kind, FailureKind::Refused);
        f.message
    };
    // v is a Float32[3]: 3 values of one reference, the last left.
    assert_eq!(
        refused(s.get_float32(&[8], &mut [0.0; 3])),
        message("fmi3GetFloat32", 1, 3, 2)
    );
    assert_eq!(
        refused(s.get_float64(&[1, 3], &mut [0.0; 2])),
        message("fmi3GetFloat64", 1, 2, 1)
    );
    macro_rules! integers {
        ($($get:ident $t:ty, $name:literal;)+) => {
            $(assert_eq!(
                refused(s.$get(&[20, 21], &mut [0 as $t; 2])),
                message($name, 1, 2, 1)
            );)+
        };
    }
    integers! {
        get_int8 i8, "fmi3GetInt8";
        get_uint8 u8, "fmi3GetUInt8";
        get_int16 i16, "fmi3GetInt16";
        get_uint32 u32, "fmi3GetUInt32";
        get_int64 i64, "fmi3GetInt64";
        get_uint64 u64, "fmi3GetUInt64";
    }
    assert_eq!(
        refused(s.get_int32(&[5, 7], &mut [0; 2])),
        message("fmi3GetInt32", 1, 2, 1)
    );
    assert_eq!(
        refused(s.get_uint16(&[10], &mut [0])),
        message("fmi3GetUInt16", 1, 1, 0)
    );
    assert_eq!(
        refused(s.get_boolean(&[9, 13], &mut [false; 2])),
        message("fmi3GetBoolean", 1, 2, 1)
    );
    assert_eq!(
        refused(s.get_string(&[11], &mut [String::new()])),
        message("fmi3GetString", 1, 1, 0)
    );
    assert_eq!(
        refused(s.get_binary(&[12, 12], &mut [Vec::new(), Vec::new()])),
        message("fmi3GetBinary", 1, 2, 1)
    );
}
