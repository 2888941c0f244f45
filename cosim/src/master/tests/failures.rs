//! The failure policy as the slaves see it: which calls follow a discard, an error, a fatal
//! failure, a step that ends the run, an early return, a type the slave lacks.

use super::*;

#[test]
fn discard_with_terminated_ends_cleanly_at_the_last_successful_time() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![failing(
        "a",
        &journal,
        2.0,
        FailureKind::Discard,
        "terminate please",
    )];
    let mut s = setup(1, fixed(1.0, 5), Algorithm::GaussSeidel);
    s.records.push(real(0, 1, "a.n"));
    let mut rows = Rows::default();
    let outcome = go(&mut slaves, &s, &mut rows).unwrap();
    let End::Discarded(early) = outcome.end else {
        panic!("not an early end: {:?}", outcome.end)
    };
    assert_eq!(early.slave, "a");
    assert_eq!(early.time, 2.5);
    assert_eq!(early.step_start, 2.0);
    assert_eq!(early.log, vec!["[a] last words".to_string()]);
    // One slave: its state at the last successful time is recorded, as fmpy does.
    let times: Vec<f64> = rows.0.iter().map(|r| r.0).collect();
    assert_eq!(times, vec![0.0, 1.0, 2.0, 2.5]);
    assert_eq!(outcome.end_time, 2.5);
    assert_eq!(calls_of(&journal, "a")[3..], ["terminate", "free"]);
}

#[test]
fn discard_with_terminated_among_several_slaves_keeps_the_last_full_row() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![
        counter("a", &journal),
        failing("b", &journal, 2.0, FailureKind::Discard, "terminate"),
    ];
    let mut s = setup(2, fixed(1.0, 5), Algorithm::GaussSeidel);
    s.records.push(real(0, 0, "a.y"));
    let mut rows = Rows::default();
    let outcome = go(&mut slaves, &s, &mut rows).unwrap();
    assert_eq!(outcome.end_time, 2.0);
    assert_eq!(rows.0.last().unwrap().0, 2.0);
    assert_eq!(calls_of(&journal, "a")[3..], ["terminate", "free"]);
}

#[test]
fn discard_without_terminated_fails_and_terminates_everyone() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![
        failing("a", &journal, 1.0, FailureKind::Discard, "too stiff"),
        counter("b", &journal),
    ];
    let s = setup(2, fixed(1.0, 5), Algorithm::GaussSeidel);
    let err = go(&mut slaves, &s, &mut Rows::default()).unwrap_err();
    let MasterError::Slave(report) = err else {
        panic!("{err}")
    };
    assert_eq!(report.kind, FailureKind::Discard);
    assert_eq!(report.message, "too stiff");
    assert_eq!(
        report.to_string(),
        "a: fmi2DoStep returned fmi2Discard at t = 1.0: too stiff (results written up to t = 1.0)"
    );
    assert_eq!(calls_of(&journal, "a")[3..], ["terminate", "free"]);
    assert_eq!(calls_of(&journal, "b")[3..], ["terminate", "free"]);
}

#[test]
fn error_frees_only_that_instance_and_terminates_the_others() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![
        counter("a", &journal),
        failing("b", &journal, 2.0, FailureKind::Error, "singular matrix"),
    ];
    let mut s = setup(2, fixed(1.0, 5), Algorithm::GaussSeidel);
    s.records.push(real(0, 0, "a.y"));
    let mut rows = Rows::default();
    let err = go(&mut slaves, &s, &mut rows).unwrap_err();
    let MasterError::Slave(report) = err else {
        panic!("{err}")
    };
    assert_eq!(report.slave, "b");
    assert_eq!(report.call, "fmi2DoStep");
    assert_eq!(report.time, 2.0);
    assert_eq!(report.kind, FailureKind::Error);
    assert_eq!(report.log, vec!["[b] last words".to_string()]);
    assert_eq!(report.last_recorded, Some(2.0));
    let text = report.to_string();
    assert!(
        text.contains("b: fmi2DoStep returned fmi2Error at t = 2.0: singular matrix"),
        "{text}"
    );
    assert_eq!(calls_of(&journal, "b")[3..], ["free"]);
    assert_eq!(calls_of(&journal, "a")[3..], ["terminate", "free"]);
    assert_eq!(rows.0.len(), 3, "rows up to t = 2 were written");
}

#[test]
fn fatal_abandons_every_instance_of_that_fmu_and_no_call_follows() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![
        counter("a", &journal),
        failing("b", &journal, 1.0, FailureKind::Fatal, "out of memory"),
        counter("c", &journal),
    ];
    let mut s = setup(3, fixed(1.0, 5), Algorithm::Jacobi);
    // a and b come from the same FMU.
    s.instances[1].fmu = 0;
    s.instances[2].fmu = 1;
    s.fmus.truncate(2);
    let err = go(&mut slaves, &s, &mut Rows::default()).unwrap_err();
    let MasterError::Slave(report) = err else {
        panic!("{err}")
    };
    assert_eq!(report.kind, FailureKind::Fatal);
    assert_eq!(calls_of(&journal, "a")[3..], ["abandon"]);
    assert_eq!(calls_of(&journal, "b")[3..], ["abandon"]);
    assert_eq!(calls_of(&journal, "c")[3..], ["terminate", "free"]);
    // Nothing at all reached a or b after b's fatal step.
    let j = journal.borrow();
    let fatal = j.iter().position(|e| e == "b:step 1").unwrap();
    assert!(j[fatal + 1..]
        .iter()
        .filter(|e| e.starts_with("a:") || e.starts_with("b:"))
        .all(|e| e.ends_with("abandon")));
}

#[test]
fn failure_during_initialisation_frees_without_terminate() {
    struct Refuses(Box<Fake>);
    impl Slave for Refuses {
        fn name(&self) -> &str {
            self.0.name()
        }
        fn fmi_version(&self) -> FmiVersion {
            self.0.fmi_version()
        }
        fn setup_experiment(&mut self, t: Option<f64>, a: f64, b: Option<f64>) -> SlaveResult {
            self.0.setup_experiment(t, a, b)
        }
        fn enter_initialization_mode(
            &mut self,
            t: Option<f64>,
            a: f64,
            b: Option<f64>,
        ) -> SlaveResult {
            self.0.enter_initialization_mode(t, a, b)
        }
        fn exit_initialization_mode(&mut self) -> SlaveResult {
            Err(Failure {
                kind: FailureKind::Error,
                message: "bad parameters".into(),
            })
        }
        fn set_float64(&mut self, v: &[u32], x: &[f64]) -> SlaveResult {
            self.0.set_float64(v, x)
        }
        fn get_float64(&mut self, v: &[u32], x: &mut [f64]) -> SlaveResult {
            self.0.get_float64(v, x)
        }
        fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd> {
            self.0.do_step(t, h)
        }
        fn terminate(&mut self) -> SlaveResult {
            self.0.terminate()
        }
        fn free_instance(&mut self) {
            self.0.free_instance()
        }
        fn abandon(&mut self) {
            self.0.abandon()
        }
        fn recent_log(&self) -> Vec<String> {
            self.0.recent_log()
        }
    }
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![
        counter("a", &journal),
        Box::new(Refuses(counter("b", &journal))),
    ];
    let s = setup(2, fixed(1.0, 5), Algorithm::GaussSeidel);
    let err = go(&mut slaves, &s, &mut Rows::default()).unwrap_err();
    assert!(
        err.to_string().contains("fmi2ExitInitializationMode"),
        "{err}"
    );
    // a had left initialisation mode, so it is terminated; b only freed.
    assert_eq!(calls_of(&journal, "a")[2..], ["exit", "terminate", "free"]);
    assert_eq!(calls_of(&journal, "b")[2..], ["free"]);
}

#[test]
fn a_type_the_slave_lacks_is_refused_naming_it() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal)];
    let mut s = setup(1, fixed(1.0, 2), Algorithm::GaussSeidel);
    s.start_values.push(StartValue {
        port: port(0, 5, ValueType::Int8, "a.small"),
        value: Value::Int8(1),
        phase: Phase::Instantiated,
    });
    let MasterError::Slave(report) = go(&mut slaves, &s, &mut Rows::default()).unwrap_err() else {
        panic!("not a slave failure")
    };
    assert_eq!(
        report.to_string(),
        "a: fmi2Set (start value) returned fmi2Error at t = 0.0: FMI 2.0 has no Int8 values \
         (value references [5]) (no results written)"
    );
    assert_eq!(calls_of(&journal, "a")[1..], ["free"]);
}

#[test]
fn an_early_return_that_does_not_terminate_is_a_failure() {
    struct Early(Box<Fake>);
    impl Slave for Early {
        fn name(&self) -> &str {
            self.0.name()
        }
        fn fmi_version(&self) -> FmiVersion {
            self.0.fmi_version()
        }
        fn setup_experiment(&mut self, t: Option<f64>, a: f64, b: Option<f64>) -> SlaveResult {
            self.0.setup_experiment(t, a, b)
        }
        fn enter_initialization_mode(
            &mut self,
            t: Option<f64>,
            a: f64,
            b: Option<f64>,
        ) -> SlaveResult {
            self.0.enter_initialization_mode(t, a, b)
        }
        fn exit_initialization_mode(&mut self) -> SlaveResult {
            self.0.exit_initialization_mode()
        }
        fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd> {
            Ok(StepEnd {
                terminate: false,
                early_return: true,
                last_successful_time: t + h / 4.0,
                warning: true,
            })
        }
        fn terminate(&mut self) -> SlaveResult {
            self.0.terminate()
        }
        fn free_instance(&mut self) {
            self.0.free_instance()
        }
        fn abandon(&mut self) {
            self.0.abandon()
        }
        fn recent_log(&self) -> Vec<String> {
            self.0.recent_log()
        }
    }
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![
        counter("a", &journal),
        Box::new(Early(counter("b", &journal))),
    ];
    let s = setup(2, fixed(1.0, 5), Algorithm::GaussSeidel);
    let MasterError::Slave(report) = go(&mut slaves, &s, &mut Rows::default()).unwrap_err() else {
        panic!("not a slave failure")
    };
    // Refused (ended as after a discard), and reported as what it was.
    assert_eq!(report.kind, FailureKind::Refused);
    assert_eq!(
        report.early_return,
        Some(EarlyReturn {
            last_successful_time: 0.25,
            warning: true
        })
    );
    assert_eq!(
        report.to_string(),
        "b: fmi2DoStep from t = 0.0 returned early (earlyReturn = true) at lastSuccessfulTime = \
         0.25 though early return was not allowed; its status was fmi2Warning (results \
         written up to t = 0.0)"
    );
    assert_eq!(calls_of(&journal, "a")[3..], ["terminate", "free"]);
    assert_eq!(calls_of(&journal, "b")[3..], ["terminate", "free"]);
}
