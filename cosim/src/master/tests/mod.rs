//! Master tests with in-memory slaves: every call is written to a shared journal, so the
//! tests can check the order of calls and which calls a failure policy makes or omits. The
//! fakes and builders are here; the tests of the order of calls, the grid and the checks
//! before a run are in `algorithms`, those of the failure policy in `failures`, and those of
//! the value types beyond FMI 2.0's in `types`.

use super::*;
use crate::signal::Signal;
use crate::sink::SinkError;
use crate::system::{
    Connection, Dependencies, Experiment, Feedthrough, Instance, Port, StartValue, Stimulus,
    ValueType,
};
use fmi_import::{Failure, FailureKind, SlaveResult, StepEnd};

use super::exchange::signal_value;
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::PathBuf;
use std::rc::Rc;

type Journal = Rc<RefCell<Vec<String>>>;
type StepFn = Box<dyn FnMut(&mut HashMap<u32, f64>, f64, f64) -> SlaveResult>;

/// A slave of FMI 2.0's numeric types: a discard whose message says "terminate" asks to
/// end the run, half-way through the step.
struct Fake {
    name: String,
    journal: Journal,
    reals: HashMap<u32, f64>,
    step: StepFn,
    /// The failure of every fmi2SetReal of more than one value, when set.
    refuse_batches: Option<Failure>,
}

impl Fake {
    fn new(name: &str, journal: &Journal, step: StepFn) -> Box<Fake> {
        Box::new(Fake {
            name: name.to_string(),
            journal: journal.clone(),
            reals: HashMap::new(),
            step,
            refuse_batches: None,
        })
    }

    fn note(&self, what: String) {
        self.journal
            .borrow_mut()
            .push(format!("{}:{}", self.name, what));
    }
}

impl Slave for Fake {
    fn name(&self) -> &str {
        &self.name
    }
    fn fmi_version(&self) -> FmiVersion {
        FmiVersion::Fmi2
    }
    fn setup_experiment(&mut self, _: Option<f64>, start: f64, _: Option<f64>) -> SlaveResult {
        self.note(format!("setup {start}"));
        Ok(())
    }
    fn enter_initialization_mode(&mut self, _: Option<f64>, _: f64, _: Option<f64>) -> SlaveResult {
        self.note("enter".into());
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> SlaveResult {
        self.note("exit".into());
        Ok(())
    }
    fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> SlaveResult {
        if vrs.len() > 1 {
            self.note(format!("batch {vrs:?}"));
            if let Some(f) = self.refuse_batches.clone() {
                return Err(f);
            }
        }
        for (vr, v) in vrs.iter().zip(values) {
            self.note(format!("set {vr}={v}"));
            self.reals.insert(*vr, *v);
        }
        Ok(())
    }
    fn get_float64(&mut self, vrs: &[u32], values: &mut [f64]) -> SlaveResult {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = self.reals.get(vr).copied().unwrap_or(0.0);
        }
        Ok(())
    }
    fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> SlaveResult {
        for (vr, v) in vrs.iter().zip(values) {
            self.note(format!("set {vr}={v}i"));
            self.reals.insert(*vr, f64::from(*v));
        }
        Ok(())
    }
    fn get_int32(&mut self, vrs: &[u32], values: &mut [i32]) -> SlaveResult {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = self.reals.get(vr).copied().unwrap_or(0.0) as i32;
        }
        Ok(())
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> SlaveResult {
        for (vr, v) in vrs.iter().zip(values) {
            self.note(format!("set {vr}={v}"));
            self.reals.insert(*vr, if *v { 1.0 } else { 0.0 });
        }
        Ok(())
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> SlaveResult {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = self.reals.get(vr).copied().unwrap_or(0.0) != 0.0;
        }
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd> {
        self.note(format!("step {t}"));
        match (self.step)(&mut self.reals, t, h) {
            Ok(()) => Ok(StepEnd::complete(t + h)),
            Err(f) if f.kind == FailureKind::Discard && f.message.contains("terminate") => {
                Ok(StepEnd {
                    terminate: true,
                    early_return: true,
                    last_successful_time: t + h / 2.0,
                    warning: false,
                })
            }
            Err(f) => Err(f),
        }
    }
    fn terminate(&mut self) -> SlaveResult {
        self.note("terminate".into());
        Ok(())
    }
    fn free_instance(&mut self) {
        self.note("free".into());
    }
    fn abandon(&mut self) {
        self.note("abandon".into());
    }
    fn recent_log(&self) -> Vec<String> {
        vec![format!("[{}] last words", self.name)]
    }
}

#[derive(Default)]
struct Rows(Vec<(f64, Vec<Value>)>);

impl Sink for Rows {
    fn check(&self, _: &[Port], _: u64) -> Result<(), SinkError> {
        Ok(())
    }
    fn begin(&mut self, _: &[Port], _: u64) -> Result<(), SinkError> {
        Ok(())
    }
    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), SinkError> {
        self.0.push((time, values.to_vec()));
        Ok(())
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

fn port(instance: usize, vr: u32, ty: ValueType, name: &str) -> Port {
    Port::scalar(instance, vr, ty, name)
}

fn real(instance: usize, vr: u32, name: &str) -> Port {
    Port::scalar(instance, vr, ValueType::Float64, name)
}

/// A system and its grid, as the tests build them.
struct Setup {
    system: System,
    grid: Grid,
    control: Control<'static>,
}

impl std::ops::Deref for Setup {
    type Target = System;
    fn deref(&self) -> &System {
        &self.system
    }
}

impl std::ops::DerefMut for Setup {
    fn deref_mut(&mut self) -> &mut System {
        &mut self.system
    }
}

fn setup(n: usize, grid: Grid, algorithm: Algorithm) -> Setup {
    Setup {
        system: System {
            fmus: (0..n)
                .map(|i| PathBuf::from(format!("/f{i}.fmu")))
                .collect(),
            instances: (0..n)
                .map(|i| Instance {
                    name: format!("s{i}"),
                    fmu: i,
                    feedthrough: Vec::new(),
                    no_feedthrough: Vec::new(),
                })
                .collect(),
            experiment: Experiment {
                start: 0.0,
                stop: 10.0,
                step: 1.0,
                tolerance: None,
            },
            algorithm,
            order: (0..n).collect(),
            start_values: Vec::new(),
            connections: Vec::new(),
            stimuli: Vec::new(),
            records: Vec::new(),
        },
        grid,
        control: Control::default(),
    }
}

fn go(
    slaves: &mut [Box<dyn Slave + '_>],
    s: &Setup,
    sink: &mut dyn Sink,
) -> Result<Outcome, MasterError> {
    run(slaves, &s.system, &s.grid, s.control, sink)
}

/// A slave whose output vr 0 counts its steps.
fn counter(name: &str, journal: &Journal) -> Box<Fake> {
    Fake::new(
        name,
        journal,
        Box::new(|r, _, _| {
            *r.entry(0).or_insert(0.0) += 1.0;
            Ok(())
        }),
    )
}

/// A slave that samples input vr 0 into output vr 1 at each step.
fn sampler(name: &str, journal: &Journal) -> Box<Fake> {
    Fake::new(
        name,
        journal,
        Box::new(|r, _, _| {
            let u = r.get(&0).copied().unwrap_or(0.0);
            r.insert(1, u);
            Ok(())
        }),
    )
}

fn fixed(step: f64, steps: u64) -> Grid {
    Grid::Fixed { step, steps }
}

fn reals(rows: &Rows) -> Vec<(f64, f64)> {
    rows.0
        .iter()
        .map(|(t, v)| match v[0] {
            Value::Float64(x) => (*t, x),
            ref other => panic!("not a real: {other:?}"),
        })
        .collect()
}

fn failing(name: &str, journal: &Journal, at: f64, kind: FailureKind, msg: &str) -> Box<Fake> {
    let msg = msg.to_string();
    Fake::new(
        name,
        journal,
        Box::new(move |r, t, _| {
            if t >= at {
                return Err(Failure {
                    kind,
                    message: msg.clone(),
                });
            }
            *r.entry(1).or_insert(0.0) += 1.0;
            Ok(())
        }),
    )
}

fn calls_of(journal: &Journal, name: &str) -> Vec<String> {
    let prefix = format!("{name}:");
    journal
        .borrow()
        .iter()
        .filter_map(|e| e.strip_prefix(&prefix).map(str::to_string))
        .filter(|e| !["step ", "set ", "batch "].iter().any(|p| e.starts_with(p)))
        .collect()
}

mod algorithms;
mod failures;
mod types;
