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
