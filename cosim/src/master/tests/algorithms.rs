//! The order of calls of both algorithms, the time grids, start values, stimuli, records,
//! cancellation, and the checks before a run.

use super::*;

fn counter_to_sampler(algorithm: Algorithm, order: Vec<usize>) -> Vec<(f64, f64)> {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal), sampler("b", &journal)];
    let mut s = setup(2, fixed(1.0, 3), algorithm);
    s.order = order;
    s.connections
        .push(Connection::new(real(0, 0, "a.y"), real(1, 0, "b.u")));
    s.records.push(real(1, 1, "b.z"));
    let mut rows = Rows::default();
    go(&mut slaves, &s, &mut rows).unwrap();
    reals(&rows)
}

#[test]
fn gauss_seidel_passes_the_new_output_and_jacobi_is_one_step_late() {
    let gs = counter_to_sampler(Algorithm::GaussSeidel, vec![0, 1]);
    assert_eq!(gs, vec![(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]);
    let jacobi = counter_to_sampler(Algorithm::Jacobi, vec![0, 1]);
    assert_eq!(jacobi, vec![(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (3.0, 2.0)]);
    // Gauss-Seidel with the consumer first sees the old value too.
    let reversed = counter_to_sampler(Algorithm::GaussSeidel, vec![1, 0]);
    assert_eq!(reversed, jacobi);
}

fn transformed_counter_to_sampler(algorithm: Algorithm) -> (Vec<(f64, f64)>, Vec<String>) {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal), sampler("b", &journal)];
    let mut s = setup(2, fixed(1.0, 3), algorithm);
    let mut c = Connection::new(real(0, 0, "a.y"), real(1, 0, "b.u"));
    c.transform = Some(crate::system::Transform {
        factor: 2.5,
        offset: -0.5,
    });
    s.connections.push(c);
    s.records.push(real(1, 1, "b.z"));
    let mut rows = Rows::default();
    go(&mut slaves, &s, &mut rows).unwrap();
    let sets = journal
        .borrow()
        .iter()
        .filter(|e| e.starts_with("b:set 0="))
        .cloned()
        .collect();
    (reals(&rows), sets)
}

#[test]
fn a_linear_transformation_applies_in_every_exchange() {
    // b.u = 2.5 a.y - 0.5 in the initial exchange (a.y = 0) and at every step.
    let (gs, sets) = transformed_counter_to_sampler(Algorithm::GaussSeidel);
    assert_eq!(gs, vec![(0.0, 0.0), (1.0, 2.0), (2.0, 4.5), (3.0, 7.0)]);
    assert_eq!(sets[0], "b:set 0=-0.5", "{sets:?}");
    let (jacobi, sets) = transformed_counter_to_sampler(Algorithm::Jacobi);
    assert_eq!(
        jacobi,
        vec![(0.0, 0.0), (1.0, -0.5), (2.0, 2.0), (3.0, 4.5)]
    );
    assert_eq!(sets[0], "b:set 0=-0.5", "{sets:?}");
}

#[test]
fn jacobi_reads_every_output_before_any_slave_steps() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal), sampler("b", &journal)];
    let mut s = setup(2, fixed(1.0, 1), Algorithm::Jacobi);
    s.connections
        .push(Connection::new(real(0, 0, "a.y"), real(1, 0, "b.u")));
    go(&mut slaves, &s, &mut Rows::default()).unwrap();
    let j = journal.borrow();
    let set = j.iter().position(|e| e == "b:set 0=0").unwrap();
    let step_a = j.iter().position(|e| e == "a:step 0").unwrap();
    assert!(set < step_a, "{j:?}");
}

#[test]
fn communication_points_come_from_an_integer_counter() {
    let journal = Journal::default();
    let h = 0.1;
    let n: u64 = 1_000_000;
    let mut k = 0u64;
    let checker = Fake::new(
        "a",
        &journal,
        Box::new(move |_, t, step| {
            // t_k = t_0 + k H exactly, and the same H at every step.
            assert_eq!(t.to_bits(), (k as f64 * 0.1).to_bits(), "step {k}");
            assert_eq!(step.to_bits(), 0.1f64.to_bits());
            k += 1;
            Ok(())
        }),
    );
    // Keep the journal small: the fake notes every step otherwise.
    let mut slaves: Vec<Box<dyn Slave>> = vec![checker];
    let s = setup(1, fixed(h, n), Algorithm::GaussSeidel);
    let mut last = Rows::default();
    struct LastOnly<'a>(&'a mut Rows);
    impl Sink for LastOnly<'_> {
        fn check(&self, _: &[Port], _: u64) -> Result<(), SinkError> {
            Ok(())
        }
        fn begin(&mut self, _: &[Port], _: u64) -> Result<(), SinkError> {
            Ok(())
        }
        fn row(&mut self, time: f64, values: &[Value]) -> Result<(), SinkError> {
            self.0 .0.clear();
            self.0 .0.push((time, values.to_vec()));
            Ok(())
        }
        fn finish(&mut self) -> Result<(), SinkError> {
            Ok(())
        }
    }
    let outcome = go(&mut slaves, &s, &mut LastOnly(&mut last)).unwrap();
    assert_eq!(outcome.steps, n);
    assert_eq!(outcome.end_time, 100_000.0);
    assert_eq!(last.0[0].0, 100_000.0);
    // A running sum would have drifted: this is what the counter avoids.
    let mut sum = 0.0f64;
    for _ in 0..n {
        sum += h;
    }
    assert!((sum - 100_000.0).abs() > 1e-7, "running sum {sum}");
}

#[test]
fn fmpy_grid_passes_point_differences_clips_and_inserts_events() {
    let journal = Journal::default();
    let seen: Rc<RefCell<Vec<(f64, f64)>>> = Rc::default();
    let log = seen.clone();
    let slave = Fake::new(
        "a",
        &journal,
        Box::new(move |_, t, h| {
            log.borrow_mut().push((t, h));
            Ok(())
        }),
    );
    let mut slaves: Vec<Box<dyn Slave>> = vec![slave];
    let grid = Grid::Fmpy {
        interval: 0.1,
        stop: 0.35,
        events: vec![0.15],
        variable_step: true,
    };
    let s = setup(1, grid, Algorithm::GaussSeidel);
    let mut rows = Rows::default();
    go(&mut slaves, &s, &mut rows).unwrap();
    let times: Vec<f64> = rows.0.iter().map(|r| r.0).collect();
    assert_eq!(times, vec![0.0, 0.1, 0.15, 0.2, 0.30000000000000004, 0.35]);
    let steps = seen.borrow();
    assert_eq!(steps[0], (0.0, 0.1));
    assert_eq!(steps[1], (0.1, 0.15 - 0.1));
    assert_eq!(steps[3].1, 0.30000000000000004 - 0.2);
    assert_ne!(steps[3].1, 0.1, "the step is t_next - t, not the interval");
    assert_eq!(steps[4], (0.30000000000000004, 0.35 - 0.30000000000000004));

    // Without a variable step the run ends at the last regular point and skips events.
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal)];
    let grid = Grid::Fmpy {
        interval: 0.1,
        stop: 0.35,
        events: vec![0.15],
        variable_step: false,
    };
    let mut rows = Rows::default();
    go(
        &mut slaves,
        &setup(1, grid, Algorithm::GaussSeidel),
        &mut rows,
    )
    .unwrap();
    let times: Vec<f64> = rows.0.iter().map(|r| r.0).collect();
    assert_eq!(times, vec![0.0, 0.1, 0.2, 0.30000000000000004]);
}

#[test]
fn initialisation_sets_start_values_then_propagates_initial_outputs() {
    let journal = Journal::default();
    let mut a = counter("a", &journal);
    a.reals.insert(0, 7.0);
    let mut slaves: Vec<Box<dyn Slave>> = vec![a, sampler("b", &journal)];
    let mut s = setup(2, fixed(1.0, 1), Algorithm::GaussSeidel);
    s.connections
        .push(Connection::new(real(0, 0, "a.y"), real(1, 0, "b.u")));
    s.start_values.push(StartValue {
        port: real(0, 5, "a.p"),
        value: Value::Float64(2.5),
        phase: Phase::Instantiated,
    });
    s.start_values.push(StartValue {
        port: real(1, 6, "b.q"),
        value: Value::Float64(-1.0),
        phase: Phase::Initialization,
    });
    go(&mut slaves, &s, &mut Rows::default()).unwrap();
    let j = journal.borrow().clone();
    let at = |e: &str| {
        j.iter()
            .position(|x| x == e)
            .unwrap_or_else(|| panic!("{e} not in {j:?}"))
    };
    assert!(at("a:setup 0") < at("a:set 5=2.5"));
    assert!(at("a:set 5=2.5") < at("a:enter"));
    assert!(at("b:enter") < at("b:set 6=-1"));
    assert!(at("b:set 0=7") < at("b:exit"), "{j:?}");
    assert!(at("b:exit") < at("a:step 0"));
}

#[test]
fn drives_are_applied_at_each_communication_point() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![sampler("b", &journal)];
    let mut s = setup(1, fixed(0.5, 2), Algorithm::GaussSeidel);
    // 10 t + 1 over the run.
    s.stimuli.push(Stimulus {
        port: real(0, 0, "b.u"),
        signal: Signal::Ramp {
            start_time: 0.0,
            duration: 1.0,
            height: 10.0,
            offset: 1.0,
        },
        label: "stimulus #1 on b.u".into(),
    });
    s.records.push(real(0, 1, "b.z"));
    let mut rows = Rows::default();
    go(&mut slaves, &s, &mut rows).unwrap();
    // z(t_{k+1}) is u(t_k): the signal at the start of each step.
    assert_eq!(reals(&rows), vec![(0.0, 0.0), (0.5, 1.0), (1.0, 6.0)]);
    let j = journal.borrow();
    // Set at t_0 before fmi2ExitInitializationMode, then again before the step from t_0.
    assert_eq!(j[2..5], ["b:set 0=1", "b:exit", "b:set 0=1"]);
    assert!(j.contains(&"b:set 0=6".to_string()));
}

fn looped(dependencies_of_y: Dependencies, algorithm: Algorithm) -> Result<Outcome, MasterError> {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![sampler("a", &journal), sampler("b", &journal)];
    let mut s = setup(2, fixed(1.0, 2), algorithm);
    s.connections
        .push(Connection::new(real(0, 1, "a.y"), real(1, 0, "b.u")));
    s.connections
        .push(Connection::new(real(1, 1, "b.z"), real(0, 0, "a.v")));
    s.instances[0].feedthrough.push(Feedthrough {
        output: 1,
        dependencies: dependencies_of_y,
    });
    s.instances[1].feedthrough.push(Feedthrough {
        output: 1,
        dependencies: Dependencies::Inputs(vec![0]),
    });
    go(&mut slaves, &s, &mut Rows::default())
}

#[test]
fn gauss_seidel_refuses_an_algebraic_loop() {
    let err = looped(Dependencies::Inputs(vec![0]), Algorithm::GaussSeidel).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("a.y -> b.u") && text.contains("b.z -> a.v"),
        "{text}"
    );
    // Omitted dependencies mean all inputs: still a loop.
    assert!(matches!(
        looped(Dependencies::All, Algorithm::GaussSeidel),
        Err(MasterError::AlgebraicLoop { .. })
    ));
    // No feedthrough on one output breaks it; Jacobi never has one.
    assert!(looped(Dependencies::Inputs(vec![]), Algorithm::GaussSeidel).is_ok());
    assert!(looped(Dependencies::All, Algorithm::Jacobi).is_ok());
}

#[test]
fn setup_refuses_an_input_driven_twice_and_type_mismatches() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal), sampler("b", &journal)];
    let mut s = setup(2, fixed(1.0, 2), Algorithm::Jacobi);
    s.connections
        .push(Connection::new(real(0, 0, "a.y"), real(1, 0, "b.u")));
    s.stimuli.push(Stimulus {
        port: real(1, 0, "b.u"),
        signal: Signal::Constant { value: 0.0 },
        label: "stimulus #1 on b.u".into(),
    });
    let err = go(&mut slaves, &s, &mut Rows::default()).unwrap_err();
    assert!(err.to_string().contains("b.u is driven twice"), "{err}");
    assert!(
        journal.borrow().is_empty(),
        "nothing is called on a bad setup"
    );

    s.stimuli.clear();
    s.connections[0].to.ty = ValueType::Int32;
    let err = go(&mut slaves, &s, &mut Rows::default()).unwrap_err();
    assert!(
        err.to_string().contains("a Real output cannot drive"),
        "{err}"
    );
}

#[test]
fn a_sink_failure_stops_and_cleans_up() {
    struct Full;
    impl Sink for Full {
        fn check(&self, _: &[Port], _: u64) -> Result<(), SinkError> {
            Ok(())
        }
        fn begin(&mut self, _: &[Port], _: u64) -> Result<(), SinkError> {
            Ok(())
        }
        fn row(&mut self, time: f64, _: &[Value]) -> Result<(), SinkError> {
            if time > 0.5 {
                Err(SinkError::Other("disk full".into()))
            } else {
                Ok(())
            }
        }
        fn finish(&mut self) -> Result<(), SinkError> {
            Ok(())
        }
    }
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal)];
    let s = setup(1, fixed(1.0, 3), Algorithm::GaussSeidel);
    let err = go(&mut slaves, &s, &mut Full).unwrap_err();
    assert!(err.to_string().contains("disk full"), "{err}");
    assert_eq!(calls_of(&journal, "a")[3..], ["terminate", "free"]);
}

#[test]
fn signal_values_are_converted_to_the_port_type() {
    assert_eq!(signal_value(ValueType::Int32, 2.9), Value::Int32(2));
    assert_eq!(signal_value(ValueType::Int32, -2.9), Value::Int32(-2));
    assert_eq!(signal_value(ValueType::Boolean, 0.0), Value::Boolean(false));
    assert_eq!(signal_value(ValueType::Boolean, 0.2), Value::Boolean(true));
}

#[test]
fn record_every_keeps_every_nth_row_and_the_last() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal)];
    let mut s = setup(1, fixed(1.0, 7), Algorithm::GaussSeidel);
    s.records.push(real(0, 0, "a.y"));
    s.control.record_every = 3;
    let mut rows = Rows::default();
    let outcome = go(&mut slaves, &s, &mut rows).unwrap();
    // Rows at t_0, t_3, t_6 and the last point t_7; the values are those of every step.
    assert_eq!(
        reals(&rows),
        vec![(0.0, 0.0), (3.0, 3.0), (6.0, 6.0), (7.0, 7.0)]
    );
    assert_eq!(outcome.rows, 4);
    assert_eq!(outcome.steps, 7);
    assert_eq!(outcome.end, End::Completed);
    s.control.record_every = 0;
    assert!(go(&mut slaves, &s, &mut Rows::default()).is_err());
}

#[test]
fn a_cancelled_run_stops_between_steps_and_keeps_its_rows() {
    static CANCEL: AtomicBool = AtomicBool::new(false);
    let journal = Journal::default();
    let canceller = Fake::new(
        "a",
        &journal,
        Box::new(|r, t, _| {
            *r.entry(0).or_insert(0.0) += 1.0;
            if t >= 2.0 {
                // Another thread would set the flag; here the step after t = 2 does.
                CANCEL.store(true, Ordering::SeqCst);
            }
            Ok(())
        }),
    );
    let mut slaves: Vec<Box<dyn Slave>> = vec![canceller];
    let mut s = setup(1, fixed(1.0, 100), Algorithm::GaussSeidel);
    s.records.push(real(0, 0, "a.y"));
    s.control.cancel = Some(&CANCEL);
    let mut rows = Rows::default();
    let outcome = go(&mut slaves, &s, &mut rows).unwrap();
    assert_eq!(outcome.end, End::Cancelled { time: 3.0 });
    assert_eq!(outcome.steps, 3);
    assert_eq!(outcome.end_time, 3.0);
    assert_eq!(
        reals(&rows),
        vec![(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]
    );
    // The slave is terminated and freed as after a normal end.
    assert_eq!(calls_of(&journal, "a")[3..], ["terminate", "free"]);
}

#[test]
fn a_run_beyond_the_step_limit_is_refused_before_any_call() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> = vec![counter("a", &journal)];
    let mut s = setup(1, fixed(1e-12, 1_000_000_000_000), Algorithm::GaussSeidel);
    let err = go(&mut slaves, &s, &mut Rows::default()).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("1000000000000 steps")
            && text.contains("limit of 1000000000")
            && text.contains("--max-steps"),
        "{text}"
    );
    assert!(journal.borrow().is_empty());
    // The fmpy grid counts its regular points and events.
    s.grid = Grid::Fmpy {
        interval: 1e-12,
        stop: 1.0,
        events: Vec::new(),
        variable_step: false,
    };
    assert!(matches!(
        go(&mut slaves, &s, &mut Rows::default()),
        Err(MasterError::Limit(_))
    ));
    s.control.max_steps = u64::MAX;
    // A sink's own limit is asked before anything runs too.
    struct Small;
    impl Sink for Small {
        fn check(&self, _: &[Port], rows: u64) -> Result<(), SinkError> {
            Err(SinkError::Other(format!("{rows} rows do not fit")))
        }
        fn begin(&mut self, _: &[Port], _: u64) -> Result<(), SinkError> {
            unreachable!("begin after a refused check")
        }
        fn row(&mut self, _: f64, _: &[Value]) -> Result<(), SinkError> {
            unreachable!()
        }
        fn finish(&mut self) -> Result<(), SinkError> {
            Ok(())
        }
    }
    let err = go(&mut slaves, &s, &mut Small).unwrap_err();
    assert!(matches!(err, MasterError::SinkCheck(_)), "{err}");
    assert!(journal.borrow().is_empty());
}

#[test]
fn a_grid_finer_than_256_ulp_of_its_times_is_refused() {
    // Near 1e15 doubles are 0.125 apart: the least step is 256 x 0.125 = 32.
    assert_eq!(ulp(1e15), 0.125);
    let check = |start: f64, step: f64, fmpy: bool| {
        let grid = if fmpy {
            Grid::Fmpy {
                interval: step,
                stop: start + 10.0 * step,
                events: Vec::new(),
                variable_step: false,
            }
        } else {
            fixed(step, 10)
        };
        let mut s = setup(1, grid, Algorithm::GaussSeidel);
        s.experiment.start = start;
        s.experiment.stop = start + 10.0 * step;
        s.experiment.step = step;
        let sink = crate::sink::MemorySink::new(1 << 20);
        prepare(&s.system, &s.grid, s.control, &sink).map(|_| ())
    };
    let below = f64::from_bits(32f64.to_bits() - 1);
    for fmpy in [false, true] {
        check(1e15, 32.0, fmpy).unwrap();
        let e = check(1e15, below, fmpy).unwrap_err().to_string();
        assert!(
            e.contains("cannot be represented with step 31.999999999999996")
                && e.contains("0.125 apart")
                && e.contains("at least 256 of them (32.0)"),
            "{e}"
        );
        // The brief's case: 1e-3 from 1e15.
        assert!(check(1e15, 1e-3, fmpy).is_err());
        // Ordinary grids pass.
        check(0.0, 1e-3, fmpy).unwrap();
        check(0.0, 1e-300, fmpy).unwrap();
    }
}

/// Slave 1 of two samplers, with input vr 0 connected from slave 0's output and inputs vr 2
/// and 3 driven by constants: three Float64 inputs of one slave.
fn three_inputs(algorithm: Algorithm, journal: &Journal) -> ([Box<Fake>; 2], Setup) {
    let slaves = [sampler("a", journal), sampler("b", journal)];
    let mut s = setup(2, fixed(1.0, 2), algorithm);
    s.connections
        .push(Connection::new(real(0, 1, "a.y"), real(1, 0, "b.u")));
    for (vr, value) in [(2, 5.0), (3, 7.0)] {
        s.stimuli.push(Stimulus {
            port: real(1, vr, &format!("b.w{vr}")),
            signal: Signal::Constant { value },
            label: format!("stimulus on b.w{vr}"),
        });
    }
    (slaves, s)
}

#[test]
fn the_scalar_inputs_of_one_type_are_set_in_one_call_connections_first() {
    for algorithm in [Algorithm::GaussSeidel, Algorithm::Jacobi] {
        let journal = Journal::default();
        let (slaves, s) = three_inputs(algorithm, &journal);
        let mut slaves: Vec<Box<dyn Slave>> = slaves.into_iter().map(|b| b as _).collect();
        go(&mut slaves, &s, &mut Rows::default()).unwrap();
        let j = journal.borrow();
        let before_steps: Vec<&str> = j
            .iter()
            .map(String::as_str)
            .skip_while(|e| *e != "b:exit")
            .filter(|e| e.starts_with("b:"))
            .collect();
        // After initialisation, each step of b is one call of three values, in the order of
        // the system: the connection, then the stimuli.
        assert_eq!(
            before_steps,
            [
                "b:exit",
                "b:batch [0, 2, 3]",
                "b:set 0=0",
                "b:set 2=5",
                "b:set 3=7",
                "b:step 0",
                "b:batch [0, 2, 3]",
                "b:set 0=0",
                "b:set 2=5",
                "b:set 3=7",
                "b:step 1",
                "b:terminate",
                "b:free",
            ],
            "{algorithm:?}"
        );
    }
}

#[test]
fn a_refused_batch_names_every_input_of_the_call() {
    let journal = Journal::default();
    let (mut slaves, s) = three_inputs(Algorithm::GaussSeidel, &journal);
    slaves[1].refuse_batches = Some(Failure {
        kind: FailureKind::Error,
        message: "a value is out of range".into(),
    });
    let mut slaves: Vec<Box<dyn Slave>> = slaves.into_iter().map(|b| b as _).collect();
    let text = go(&mut slaves, &s, &mut Rows::default())
        .unwrap_err()
        .to_string();
    assert!(
        text.starts_with("b: fmi2Set (inputs) returned fmi2Error at t = 0.0")
            && text.contains("setting b.u, b.w2, b.w3 in one call: a value is out of range"),
        "{text}"
    );
}
