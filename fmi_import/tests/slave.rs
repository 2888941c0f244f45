//! The FMI 2.0 slave over the C test FMU: a discarded step becomes the end FMI 3.0's
//! fmi3DoStep would report, through the FMU's own status queries (its call trace shows which,
//! and in which order), and a type FMI 2.0 lacks is refused naming the variable.

mod support;

use fmi_import::{FailureKind, Fmu, InstanceOptions, StepEnd};

/// One test, since the trace goes through an environment variable of the process.
#[test]
fn a_discarded_step_ends_the_run_only_when_the_fmu_says_it_terminated() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::load(&support::fake_fmu(dir.path(), "fake")).unwrap();
    let trace = dir.path().join("trace.txt");
    std::env::set_var("HARNESS_FAKE_TRACE", &trace);
    let start = |name: &str, terminates: bool| {
        let mut slave = fmu.slave(name, &InstanceOptions::default()).unwrap();
        slave.setup_experiment(None, 0.0, Some(1.0)).unwrap();
        // fail_at, fail_status = fmi2Discard, discard_terminates.
        slave.set_float64(&[6], &[0.25]).unwrap();
        slave.set_int32(&[7], &[2]).unwrap();
        slave.set_boolean(&[8], &[terminates]).unwrap();
        slave
            .enter_initialization_mode(None, 0.0, Some(1.0))
            .unwrap();
        slave.exit_initialization_mode().unwrap();
        assert_eq!(slave.do_step(0.0, 0.1).unwrap(), StepEnd::complete(0.1));
        slave
    };
    let calls = |name: &str| -> Vec<String> {
        support::trace(&trace)
            .into_iter()
            .filter_map(|l| l.strip_prefix(&format!("{name} ")).map(str::to_string))
            .filter(|l| !l.starts_with("fmi2Set"))
            .collect()
    };

    let mut slave = start("a", true);
    let end = slave.do_step(0.2, 0.1).unwrap();
    assert_eq!(
        end,
        StepEnd {
            terminate: true,
            early_return: true,
            last_successful_time: 0.25,
            warning: false,
        }
    );
    assert_eq!(
        calls("a")[calls("a").len() - 3..],
        [
            "fmi2DoStep 0.20000000000000001 0.10000000000000001",
            "fmi2GetBooleanStatus 3",
            "fmi2GetRealStatus 2"
        ]
    );

    let mut slave = start("b", false);
    let f = slave.do_step(0.2, 0.1).unwrap_err();
    assert_eq!(f.kind, FailureKind::Discard);
    // The reason the FMU logged goes with the failure.
    assert_eq!(
        f.message,
        "the FMU logged: state not finite after t = 0.25; fmi2Terminated is false"
    );
    assert_eq!(calls("b").last().unwrap(), "fmi2GetBooleanStatus 3");

    // Types FMI 2.0 lacks never reach the FMU.
    let before = support::trace(&trace).len();
    let f = slave.get_float32(&[2, 4], &mut [0.0; 2]).unwrap_err();
    assert_eq!(f.kind, FailureKind::Error);
    assert_eq!(
        f.message,
        "FMI 2.0 has no Float32 type (its types are Real, Integer, Boolean and String): value \
         reference 2 (x), value reference 4 (n) cannot be read or written as one"
    );
    assert!(slave
        .set_binary(&[99], &[&[1u8][..]])
        .unwrap_err()
        .message
        .contains("value reference 99 cannot"));
    assert_eq!(support::trace(&trace).len(), before);
    std::env::remove_var("HARNESS_FAKE_TRACE");
}

/// An FMI 2.0 FMU whose gets return fmi2OK but leave the last value unwritten: each get of
/// each type is refused, with a message naming the function, the status and the values left.
/// The same FMU compiled whole is read as before (no false alarm, also for a value equal to
/// the importer's canary, which the second call tells apart).
#[test]
fn a_get_that_writes_fewer_values_than_asked_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = support::fake_fmu_with(dir.path(), "short", &["SHORT_WRITE"]);
    let fmu = Fmu::load(&path).unwrap();
    let mut s = fmu.slave("s", &InstanceOptions::default()).unwrap();
    s.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    s.enter_initialization_mode(None, 0.0, Some(1.0)).unwrap();
    s.exit_initialization_mode().unwrap();
    let refused = |r: fmi_import::SlaveResult| {
        let f = r.unwrap_err();
        assert_eq!(f.kind, FailureKind::Refused);
        f.message
    };
    assert_eq!(
        refused(s.get_float64(&[0, 1, 2], &mut [0.0; 3])),
        "s: fmi2GetReal returned fmi2OK but left 1 of the 3 values asked for unwritten (the \
         first at index 2)"
    );
    assert_eq!(
        refused(s.get_int32(&[4], &mut [0])),
        "s: fmi2GetInteger returned fmi2OK but left 1 of the 1 values asked for unwritten (the \
         first at index 0)"
    );
    assert_eq!(
        refused(s.get_boolean(&[8, 8], &mut [false; 2])),
        "s: fmi2GetBoolean returned fmi2OK but left 1 of the 2 values asked for unwritten (the \
         first at index 1)"
    );
    assert_eq!(
        refused(s.get_string(&[9], &mut [String::new()])),
        "s: fmi2GetString returned fmi2OK but left 1 of the 1 values asked for unwritten (the \
         first at index 0)"
    );

    let fmu = Fmu::load(&support::fake_fmu(dir.path(), "whole")).unwrap();
    let mut s = fmu.slave("w", &InstanceOptions::default()).unwrap();
    s.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    // k = the Real canary's bits, fail_status = the Integer canary: written, and read back.
    let real_canary = f64::from_bits(0x7FF8_5A5A_5A5A_5A5A);
    s.set_float64(&[0], &[real_canary]).unwrap();
    s.set_int32(&[7], &[0x5A5A_5A5A]).unwrap();
    s.enter_initialization_mode(None, 0.0, Some(1.0)).unwrap();
    s.exit_initialization_mode().unwrap();
    let mut reals = [0.0; 3];
    s.get_float64(&[0, 1, 2], &mut reals).unwrap();
    assert_eq!(reals[0].to_bits(), real_canary.to_bits());
    let mut n = [0];
    s.get_int32(&[7], &mut n).unwrap();
    assert_eq!(n, [0x5A5A_5A5A]);
    let mut b = [true];
    s.get_boolean(&[8], &mut b).unwrap();
    let mut label = [String::new()];
    s.get_string(&[9], &mut label).unwrap();
    assert_eq!(label[0], "a");
}
