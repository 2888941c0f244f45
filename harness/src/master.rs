//! The co-simulation master: fixed-step Gauss-Seidel and Jacobi over a small [`Slave`] trait.
//!
//! The master knows nothing about archives, XML, scenario files or CSV: it gets slaves, a
//! [`Setup`] of value references and signals, and an [`Observer`] for the rows. That keeps it
//! testable with in-memory fakes, which is where the ordering, the time grid and the failure
//! policy are pinned down.
//!
//! Time grid. Communication points come from an integer step counter, `t_k = t_0 + k H`,
//! never from a running sum (which drifts by `k` roundings), and every step is called with the
//! same `H`. [`Grid::Fmpy`] instead reproduces `fmpy simulate`: the same points, but each step
//! is passed as `t_{k+1} - t_k` (which differs from `H` in its last bits), the last step may
//! be clipped to the stop time, and input discontinuities become extra points when the FMU can
//! handle a variable step.
//!
//! Algorithms, for a step from `t_k` to `t_{k+1}`:
//! - Gauss-Seidel: slaves in `order`; before slave `s` steps, its connected inputs take the
//!   sources' current outputs, so a source earlier in the order gives its value at `t_{k+1}`
//!   and a later one its value at `t_k`. A cycle of connections through outputs with direct
//!   feedthrough (an algebraic loop) cannot be ordered and is refused.
//! - Jacobi: all connected outputs are read at `t_k` first, then every slave steps: each
//!   coupling is delayed by one step.
//!
//! Failures, as FMI 2.0 allows a master to react:
//! - fmi2Discard: if the slave reports `fmi2Terminated = true`, the run ends cleanly at its
//!   `fmi2LastSuccessfulTime` (results up to there, a warning, success); otherwise it fails.
//! - fmi2Error: only fmi2FreeInstance is called on that instance (fmi2Terminate is illegal
//!   after an error); the others are terminated and freed.
//! - fmi2Fatal: nothing more is called on any instance of the same FMU, not even
//!   fmi2FreeInstance; the others are terminated and freed.
//!
//! In every case rows already given to the observer stay written, and the error names the
//! slave, the call, the time and the slave's last log lines.

use std::collections::HashMap;
use std::fmt;

/// The base type of a port, as the fmi2Get/Set functions see it (Enumeration is Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    Real,
    Integer,
    Boolean,
    String,
}

/// A value of one port.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    /// The type of this value.
    pub fn value_type(&self) -> ValueType {
        match self {
            Value::Real(_) => ValueType::Real,
            Value::Integer(_) => ValueType::Integer,
            Value::Boolean(_) => ValueType::Boolean,
            Value::String(_) => ValueType::String,
        }
    }
}

impl fmt::Display for ValueType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ValueType::Real => "Real",
            ValueType::Integer => "Integer",
            ValueType::Boolean => "Boolean",
            ValueType::String => "String",
        })
    }
}

/// How a slave call failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    Discard,
    Error,
    Fatal,
}

impl fmt::Display for FailureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FailureKind::Discard => "fmi2Discard",
            FailureKind::Error => "fmi2Error",
            FailureKind::Fatal => "fmi2Fatal",
        })
    }
}

/// A failed slave call.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub kind: FailureKind,
    pub message: String,
}

/// The result of a slave call.
pub type SlaveResult<T = ()> = Result<T, Failure>;

/// What the master needs from one co-simulation slave (an FMU instance, or a fake).
pub trait Slave {
    /// The instance name, for messages.
    fn name(&self) -> &str;
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> SlaveResult;
    fn enter_initialization_mode(&mut self) -> SlaveResult;
    fn exit_initialization_mode(&mut self) -> SlaveResult;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> SlaveResult;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> SlaveResult;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> SlaveResult;
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> SlaveResult;
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> SlaveResult;
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> SlaveResult;
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> SlaveResult;
    fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> SlaveResult;
    /// fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true).
    fn do_step(&mut self, t: f64, h: f64) -> SlaveResult;
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    fn last_successful_time(&mut self) -> SlaveResult<f64>;
    /// fmi2GetBooleanStatus(fmi2Terminated).
    fn terminated(&mut self) -> SlaveResult<bool>;
    fn terminate(&mut self) -> SlaveResult;
    /// fmi2FreeInstance, now; no call follows.
    fn free_instance(&mut self);
    /// After fmi2Fatal: never call the FMU again, not even fmi2FreeInstance.
    fn abandon(&mut self);
    /// The slave's most recent log lines, oldest first, for error reports.
    fn recent_log(&self) -> Vec<String>;
}

/// One variable of one slave.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// Index into the slave slice.
    pub slave: usize,
    pub vr: u32,
    pub ty: ValueType,
    /// `instance.variable`, for messages.
    pub name: String,
}

/// An output driving an input.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub from: Port,
    pub to: Port,
}

/// When a start value is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After fmi2SetupExperiment, before fmi2EnterInitializationMode.
    Instantiated,
    /// Inside initialisation mode (variables settable only there).
    Initialization,
}

/// A value set once, before the first step.
#[derive(Debug, Clone, PartialEq)]
pub struct StartValue {
    pub port: Port,
    pub value: Value,
    pub phase: Phase,
}

/// An input driven by a signal of time, set at `t_0` before fmi2ExitInitializationMode and at
/// each `t_k` before the step from `t_k`. The signal's value is converted to the port's type:
/// Integer truncates toward zero (as numpy's cast does), Boolean is `value != 0`.
pub struct Drive {
    pub port: Port,
    pub signal: Box<dyn Fn(f64) -> f64>,
}

/// The inputs an output depends on directly (ModelStructure `dependencies`).
#[derive(Debug, Clone, PartialEq)]
pub enum Dependencies {
    /// Attribute omitted: the output may depend on every input.
    All,
    /// Value references of the inputs it depends on (empty: no direct feedthrough).
    Inputs(Vec<u32>),
}

/// Direct feedthrough of one output of a slave.
#[derive(Debug, Clone, PartialEq)]
pub struct Feedthrough {
    pub output: u32,
    pub dependencies: Dependencies,
}

/// The master algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    GaussSeidel,
    Jacobi,
}

/// The communication points.
#[derive(Debug, Clone, PartialEq)]
pub enum Grid {
    /// `t_k = start + k step` for `k = 0..=steps`, every step called with `step`.
    Fixed { step: f64, steps: u64 },
    /// `fmpy simulate`'s co-simulation loop: regular points `start + n interval`, each step
    /// `t_next - t`; points in `events` (input discontinuities) are inserted when
    /// `variable_step` (canHandleVariableCommunicationStepSize), and then the last step is
    /// clipped to `stop`; without it the run ends at the last regular point not past `stop`.
    Fmpy {
        interval: f64,
        stop: f64,
        events: Vec<f64>,
        variable_step: bool,
    },
}

/// Everything the master needs besides the slaves.
pub struct Setup {
    pub start: f64,
    /// Passed to fmi2SetupExperiment as the stop time.
    pub stop: f64,
    pub tolerance: Option<f64>,
    pub grid: Grid,
    pub algorithm: Algorithm,
    /// Execution order: a permutation of the slave indices.
    pub order: Vec<usize>,
    /// For each slave, the FMU it was instantiated from: after fmi2Fatal nothing more is
    /// called on any slave of the same group.
    pub groups: Vec<usize>,
    pub start_values: Vec<StartValue>,
    pub connections: Vec<Connection>,
    pub drives: Vec<Drive>,
    pub records: Vec<Port>,
    /// For each slave, the direct feedthrough of its outputs; an output not listed is taken
    /// to depend on every input.
    pub feedthrough: Vec<Vec<Feedthrough>>,
}

/// Receives one row per communication point.
pub trait Observer {
    /// `values` are the record ports' values, in the order of [`Setup::records`].
    fn observe(&mut self, time: f64, values: &[Value]) -> Result<(), String>;
}

/// A run that ended early because a slave discarded a step and asked to terminate.
#[derive(Debug, Clone, PartialEq)]
pub struct EarlyEnd {
    pub slave: String,
    /// The slave's fmi2LastSuccessfulTime.
    pub time: f64,
    /// The communication point the step started from.
    pub step_start: f64,
    pub log: Vec<String>,
}

/// A run that went to its end (possibly early, see [`EarlyEnd`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub steps: u64,
    /// Time of the last recorded row.
    pub end_time: f64,
    pub early_end: Option<EarlyEnd>,
    /// Problems met while terminating and freeing.
    pub warnings: Vec<String>,
}

/// A slave call that stopped the run.
#[derive(Debug, Clone, PartialEq)]
pub struct FailureReport {
    pub slave: String,
    pub call: &'static str,
    pub time: f64,
    pub kind: FailureKind,
    pub message: String,
    pub log: Vec<String>,
    /// Time of the last row given to the observer, if any.
    pub last_recorded: Option<f64>,
    pub cleanup_warnings: Vec<String>,
}

impl fmt::Display for FailureReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} returned {} at t = {}",
            self.slave, self.call, self.kind, self.time
        )?;
        if !self.message.is_empty() {
            write!(f, ": {}", self.message)?;
        }
        match self.last_recorded {
            Some(t) => write!(f, " (results written up to t = {t})"),
            None => write!(f, " (no results written)"),
        }
    }
}

/// Why a run did not complete.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    #[error("invalid setup: {0}")]
    Setup(String),
    #[error("algebraic loop under Gauss-Seidel: {cycle}; these outputs declare direct feedthrough (ModelStructure dependencies, an omitted attribute means all inputs): use the Jacobi algorithm or break the loop")]
    AlgebraicLoop { cycle: String },
    #[error("{0}")]
    Slave(Box<FailureReport>),
    #[error("writing results at t = {time}: {message}")]
    Observer { time: f64, message: String },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Life {
    Instantiated,
    Initializing,
    Stepping,
    Freed,
    Abandoned,
}

/// Runs the co-simulation to the end of the grid.
pub fn run(
    slaves: &mut [Box<dyn Slave + '_>],
    setup: &Setup,
    observer: &mut dyn Observer,
) -> Result<Outcome, MasterError> {
    check(slaves.len(), setup)?;
    if setup.algorithm == Algorithm::GaussSeidel {
        if let Some(cycle) = find_algebraic_loop(setup) {
            return Err(MasterError::AlgebraicLoop { cycle });
        }
    }
    let mut master = Master {
        slaves,
        setup,
        life: Vec::new(),
        values: setup.records.iter().map(|p| zero_value(p.ty)).collect(),
        last_recorded: None,
        steps: 0,
    };
    master.life = vec![Life::Instantiated; master.slaves.len()];
    master.execute(observer)
}

/// Checks indices, types and that no input is driven twice.
fn check(n: usize, setup: &Setup) -> Result<(), MasterError> {
    let bad = |m: String| Err(MasterError::Setup(m));
    let mut seen = vec![false; n];
    for &i in &setup.order {
        if i >= n || seen[i] {
            return bad(format!(
                "order {:?} is not a permutation of 0..{n}",
                setup.order
            ));
        }
        seen[i] = true;
    }
    if setup.order.len() != n {
        return bad(format!(
            "order {:?} is not a permutation of 0..{n}",
            setup.order
        ));
    }
    if setup.groups.len() != n || setup.feedthrough.len() != n {
        return bad(format!(
            "groups and feedthrough need one entry per slave ({n})"
        ));
    }
    let ports = setup
        .connections
        .iter()
        .flat_map(|c| [&c.from, &c.to])
        .chain(setup.drives.iter().map(|d| &d.port))
        .chain(setup.records.iter())
        .chain(setup.start_values.iter().map(|s| &s.port));
    for p in ports {
        if p.slave >= n {
            return bad(format!("{} refers to slave {} of {n}", p.name, p.slave));
        }
    }
    for c in &setup.connections {
        if c.from.ty != c.to.ty {
            return bad(format!(
                "{} ({}) cannot drive {} ({})",
                c.from.name, c.from.ty, c.to.name, c.to.ty
            ));
        }
    }
    for d in &setup.drives {
        if d.port.ty == ValueType::String {
            return bad(format!(
                "{}: a String input cannot follow a signal",
                d.port.name
            ));
        }
    }
    for s in &setup.start_values {
        if s.value.value_type() != s.port.ty {
            return bad(format!(
                "{}: a {} value for a {} variable",
                s.port.name,
                s.value.value_type(),
                s.port.ty
            ));
        }
    }
    let mut driven: HashMap<(usize, u32), &str> = HashMap::new();
    let targets = setup
        .connections
        .iter()
        .map(|c| (&c.to, c.from.name.as_str()))
        .chain(setup.drives.iter().map(|d| (&d.port, "a stimulus")));
    for (port, by) in targets {
        if let Some(first) = driven.insert((port.slave, port.vr), by) {
            return bad(format!(
                "{} is driven twice (by {first} and by {by})",
                port.name
            ));
        }
    }
    if !(setup.start.is_finite() && setup.stop.is_finite()) {
        return bad(format!(
            "start {} and stop {} must be finite",
            setup.start, setup.stop
        ));
    }
    match &setup.grid {
        Grid::Fixed { step, .. } if !(step.is_finite() && *step > 0.0) => {
            bad(format!("step {step} must be finite and > 0"))
        }
        Grid::Fmpy { interval, .. } if !(interval.is_finite() && *interval > 0.0) => {
            bad(format!("output interval {interval} must be finite and > 0"))
        }
        _ => Ok(()),
    }
}

/// Looks for a cycle of connections through outputs with direct feedthrough. Nodes are the
/// connected outputs; an edge `a -> b` means `a` drives an input of `b`'s slave that `b`
/// depends on directly. Returns the cycle as text, e.g. `a.y -> b.u, b.z -> a.u`.
pub fn find_algebraic_loop(setup: &Setup) -> Option<String> {
    let depends = |slave: usize, output: u32, input: u32| -> bool {
        match setup.feedthrough[slave]
            .iter()
            .find(|f| f.output == output)
            .map(|f| &f.dependencies)
        {
            None | Some(Dependencies::All) => true,
            Some(Dependencies::Inputs(inputs)) => inputs.contains(&input),
        }
    };
    let conns = &setup.connections;
    // edges[i]: the connections j whose source output depends on the input that i drives.
    let edges: Vec<Vec<usize>> = conns
        .iter()
        .map(|ci| {
            conns
                .iter()
                .enumerate()
                .filter(|(_, cj)| {
                    cj.from.slave == ci.to.slave && depends(cj.from.slave, cj.from.vr, ci.to.vr)
                })
                .map(|(j, _)| j)
                .collect()
        })
        .collect();
    // Depth-first search with colours: 0 unvisited, 1 on the stack, 2 done.
    let mut colour = vec![0u8; conns.len()];
    let mut stack: Vec<usize> = Vec::new();
    fn visit(
        i: usize,
        edges: &[Vec<usize>],
        colour: &mut [u8],
        stack: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        colour[i] = 1;
        stack.push(i);
        for &j in &edges[i] {
            if colour[j] == 1 {
                let start = stack.iter().position(|&s| s == j).unwrap_or(0);
                return Some(stack[start..].to_vec());
            }
            if colour[j] == 0 {
                if let Some(cycle) = visit(j, edges, colour, stack) {
                    return Some(cycle);
                }
            }
        }
        stack.pop();
        colour[i] = 2;
        None
    }
    for i in 0..conns.len() {
        if colour[i] == 0 {
            if let Some(cycle) = visit(i, &edges, &mut colour, &mut stack) {
                return Some(
                    cycle
                        .iter()
                        .map(|&c| format!("{} -> {}", conns[c].from.name, conns[c].to.name))
                        .collect::<Vec<_>>()
                        .join(", "),
                );
            }
        }
    }
    None
}

/// `first; second`, or `second` alone when `first` is empty.
fn join_message(first: &str, second: &str) -> String {
    if first.is_empty() {
        second.trim().to_string()
    } else {
        format!("{first}; {}", second.trim())
    }
}

fn zero_value(ty: ValueType) -> Value {
    match ty {
        ValueType::Real => Value::Real(0.0),
        ValueType::Integer => Value::Integer(0),
        ValueType::Boolean => Value::Boolean(false),
        ValueType::String => Value::String(String::new()),
    }
}

/// Reads one port.
fn get(slave: &mut dyn Slave, port: &Port, into: &mut Value) -> SlaveResult {
    let vr = [port.vr];
    match port.ty {
        ValueType::Real => {
            let mut v = [0.0];
            slave.get_real(&vr, &mut v)?;
            *into = Value::Real(v[0]);
        }
        ValueType::Integer => {
            let mut v = [0];
            slave.get_integer(&vr, &mut v)?;
            *into = Value::Integer(v[0]);
        }
        ValueType::Boolean => {
            let mut v = [false];
            slave.get_boolean(&vr, &mut v)?;
            *into = Value::Boolean(v[0]);
        }
        ValueType::String => {
            let mut v = [String::new()];
            slave.get_string(&vr, &mut v)?;
            let [s] = v;
            *into = Value::String(s);
        }
    }
    Ok(())
}

/// Writes one port.
fn set(slave: &mut dyn Slave, port: &Port, value: &Value) -> SlaveResult {
    let vr = [port.vr];
    match value {
        Value::Real(v) => slave.set_real(&vr, &[*v]),
        Value::Integer(v) => slave.set_integer(&vr, &[*v]),
        Value::Boolean(v) => slave.set_boolean(&vr, &[*v]),
        Value::String(v) => slave.set_string(&vr, &[v.as_str()]),
    }
}

/// Converts a signal value to the port's type.
fn signal_value(ty: ValueType, v: f64) -> Value {
    match ty {
        ValueType::Real => Value::Real(v),
        // `as` saturates at the i32 range and maps NaN to 0; truncation toward zero is what
        // numpy's float-to-int32 cast does with fmpy's input tables.
        ValueType::Integer => Value::Integer(v as i32),
        ValueType::Boolean => Value::Boolean(v != 0.0),
        ValueType::String => Value::String(String::new()),
    }
}

/// The step sequence: yields `(t, h, t_next)`.
struct Steps<'g> {
    grid: &'g Grid,
    start: f64,
    k: u64,
    time: f64,
    /// The fmpy loop's `n_steps`: regular points passed.
    regular: u64,
}

impl Steps<'_> {
    fn next_step(&self) -> Option<(f64, f64, f64)> {
        match self.grid {
            Grid::Fixed { step, steps } => {
                if self.k >= *steps {
                    return None;
                }
                let t = self.start + self.k as f64 * step;
                let next = self.start + (self.k + 1) as f64 * step;
                Some((t, *step, next))
            }
            Grid::Fmpy {
                interval,
                stop,
                events,
                variable_step,
            } => {
                use crate::signal::isclose;
                let time = self.time;
                if time > *stop || isclose(time, *stop) {
                    return None;
                }
                let regular = self.start + (self.regular + 1) as f64 * interval;
                let mut next = regular;
                let event = events
                    .iter()
                    .copied()
                    .find(|&e| e > time && !isclose(e, time))
                    .unwrap_or(f64::INFINITY);
                if *variable_step && next > event && !isclose(next, event) {
                    next = event;
                }
                if next > *stop && !isclose(next, *stop) {
                    if *variable_step {
                        next = *stop;
                    } else {
                        return None;
                    }
                }
                Some((time, next - time, next))
            }
        }
    }

    fn advance(&mut self, next: f64) {
        self.k += 1;
        self.time = next;
        if let Grid::Fmpy { interval, .. } = self.grid {
            let regular = self.start + (self.regular + 1) as f64 * interval;
            if crate::signal::isclose(next, regular) {
                self.regular += 1;
            }
        }
    }
}

struct Master<'s, 'a> {
    slaves: &'s mut [Box<dyn Slave + 'a>],
    setup: &'s Setup,
    life: Vec<Life>,
    values: Vec<Value>,
    last_recorded: Option<f64>,
    steps: u64,
}

impl Master<'_, '_> {
    fn execute(&mut self, observer: &mut dyn Observer) -> Result<Outcome, MasterError> {
        let setup = self.setup;
        let t0 = setup.start;
        for &i in &setup.order {
            let r = self.slaves[i].setup_experiment(setup.tolerance, t0, Some(setup.stop));
            self.check_call(i, "fmi2SetupExperiment", t0, r)?;
        }
        self.apply_start_values(Phase::Instantiated)?;
        for &i in &setup.order {
            let r = self.slaves[i].enter_initialization_mode();
            self.check_call(i, "fmi2EnterInitializationMode", t0, r)?;
            self.life[i] = Life::Initializing;
        }
        self.apply_start_values(Phase::Initialization)?;
        self.initial_exchange(t0)?;
        for &i in &setup.order {
            let r = self.slaves[i].exit_initialization_mode();
            self.check_call(i, "fmi2ExitInitializationMode", t0, r)?;
            self.life[i] = Life::Stepping;
        }
        self.record(t0, observer)?;

        let mut steps = Steps {
            grid: &setup.grid,
            start: t0,
            k: 0,
            time: t0,
            regular: 0,
        };
        let mut jacobi_buffer: Vec<Value> = setup
            .connections
            .iter()
            .map(|c| zero_value(c.from.ty))
            .collect();
        while let Some((t, h, next)) = steps.next_step() {
            if setup.algorithm == Algorithm::Jacobi {
                for (c, slot) in setup.connections.iter().zip(jacobi_buffer.iter_mut()) {
                    let r = get(&mut *self.slaves[c.from.slave], &c.from, slot);
                    self.check_call(c.from.slave, "fmi2Get", t, r)?;
                }
                for (c, value) in setup.connections.iter().zip(&jacobi_buffer) {
                    let r = set(&mut *self.slaves[c.to.slave], &c.to, value);
                    self.check_call(c.to.slave, "fmi2Set", t, r)?;
                }
            }
            for &i in &setup.order {
                if setup.algorithm == Algorithm::GaussSeidel {
                    self.exchange_into(i, t)?;
                }
                self.drive(i, t)?;
                match self.slaves[i].do_step(t, h) {
                    Ok(()) => {}
                    Err(f) if f.kind == FailureKind::Discard => {
                        return self.discarded(i, t, f, observer);
                    }
                    Err(f) => return Err(self.fail(i, "fmi2DoStep", t, f)),
                }
            }
            steps.advance(next);
            self.steps = steps.k;
            self.record(next, observer)?;
        }
        let warnings = self.shutdown();
        Ok(Outcome {
            steps: self.steps,
            end_time: self.last_recorded.unwrap_or(t0),
            early_end: None,
            warnings,
        })
    }

    fn apply_start_values(&mut self, phase: Phase) -> Result<(), MasterError> {
        let t0 = self.setup.start;
        for s in self.setup.start_values.iter().filter(|s| s.phase == phase) {
            let r = set(&mut *self.slaves[s.port.slave], &s.port, &s.value);
            self.check_call(s.port.slave, "fmi2Set (start value)", t0, r)?;
        }
        Ok(())
    }

    /// Sets the driven inputs at `t_0`, then propagates connected outputs to inputs until
    /// nothing changes (at most one pass per slave plus one): inside initialisation mode an
    /// output may depend on inputs, so one pass in execution order could leave a stale value.
    fn initial_exchange(&mut self, t0: f64) -> Result<(), MasterError> {
        for &i in &self.setup.order {
            self.drive(i, t0)?;
        }
        let mut last: Vec<Option<Value>> = vec![None; self.setup.connections.len()];
        for _ in 0..=self.slaves.len() {
            let mut changed = false;
            for (c, previous) in self.setup.connections.iter().zip(last.iter_mut()) {
                let mut v = zero_value(c.from.ty);
                let r = get(&mut *self.slaves[c.from.slave], &c.from, &mut v);
                self.check_call(c.from.slave, "fmi2Get (initial output)", t0, r)?;
                if previous.as_ref() != Some(&v) {
                    let r = set(&mut *self.slaves[c.to.slave], &c.to, &v);
                    self.check_call(c.to.slave, "fmi2Set (initial input)", t0, r)?;
                    *previous = Some(v);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        Ok(())
    }

    /// Gauss-Seidel: sets the connected inputs of slave `i` from the sources' current outputs.
    fn exchange_into(&mut self, i: usize, t: f64) -> Result<(), MasterError> {
        for c in self.setup.connections.iter().filter(|c| c.to.slave == i) {
            let mut v = zero_value(c.from.ty);
            let r = get(&mut *self.slaves[c.from.slave], &c.from, &mut v);
            self.check_call(c.from.slave, "fmi2Get", t, r)?;
            let r = set(&mut *self.slaves[i], &c.to, &v);
            self.check_call(i, "fmi2Set", t, r)?;
        }
        Ok(())
    }

    /// Sets the signal-driven inputs of slave `i` at time `t`.
    fn drive(&mut self, i: usize, t: f64) -> Result<(), MasterError> {
        for d in self.setup.drives.iter().filter(|d| d.port.slave == i) {
            let v = signal_value(d.port.ty, (d.signal)(t));
            let r = set(&mut *self.slaves[i], &d.port, &v);
            self.check_call(i, "fmi2Set (stimulus)", t, r)?;
        }
        Ok(())
    }

    fn record(&mut self, t: f64, observer: &mut dyn Observer) -> Result<(), MasterError> {
        for (p, slot) in self.setup.records.iter().zip(self.values.iter_mut()) {
            if let Err(f) = get(&mut *self.slaves[p.slave], p, slot) {
                return Err(self.fail(p.slave, "fmi2Get (record)", t, f));
            }
        }
        if let Err(message) = observer.observe(t, &self.values) {
            let _ = self.shutdown();
            return Err(MasterError::Observer { time: t, message });
        }
        self.last_recorded = Some(t);
        Ok(())
    }

    fn check_call(
        &mut self,
        i: usize,
        call: &'static str,
        t: f64,
        r: SlaveResult,
    ) -> Result<(), MasterError> {
        r.map_err(|f| self.fail(i, call, t, f))
    }

    /// A step was discarded: end cleanly if the slave asks to terminate, fail otherwise.
    fn discarded(
        &mut self,
        i: usize,
        t: f64,
        f: Failure,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, MasterError> {
        let terminated = self.slaves[i].terminated();
        match terminated {
            Ok(true) => {
                let time = self.slaves[i].last_successful_time().unwrap_or(t);
                let log = self.slaves[i].recent_log();
                // With a single slave its state at the last successful time is consistent,
                // so it is recorded as fmpy does; with several, the others may already be at
                // t_{k+1} and the last consistent row is the one at t_k.
                if self.slaves.len() == 1 && time > t {
                    self.record(time, observer)?;
                }
                let warnings = self.shutdown();
                Ok(Outcome {
                    steps: self.steps,
                    end_time: self.last_recorded.unwrap_or(t),
                    early_end: Some(EarlyEnd {
                        slave: self.slaves[i].name().to_string(),
                        time,
                        step_start: t,
                        log,
                    }),
                    warnings,
                })
            }
            Ok(false) => Err(self.fail(
                i,
                "fmi2DoStep",
                t,
                Failure {
                    kind: FailureKind::Discard,
                    message: join_message(&f.message, "fmi2Terminated is false"),
                },
            )),
            Err(g) => Err(self.fail(
                i,
                "fmi2DoStep",
                t,
                Failure {
                    kind: FailureKind::Discard,
                    message: join_message(
                        &f.message,
                        &format!(
                            "then fmi2GetBooleanStatus(fmi2Terminated) returned {} {}",
                            g.kind, g.message
                        ),
                    ),
                },
            )),
        }
    }

    /// Applies the failure policy and builds the report.
    fn fail(&mut self, i: usize, call: &'static str, t: f64, f: Failure) -> MasterError {
        let log = self.slaves[i].recent_log();
        let slave = self.slaves[i].name().to_string();
        match f.kind {
            FailureKind::Fatal => {
                let group = self.setup.groups[i];
                for j in 0..self.slaves.len() {
                    if self.setup.groups[j] == group && self.life[j] != Life::Freed {
                        self.slaves[j].abandon();
                        self.life[j] = Life::Abandoned;
                    }
                }
            }
            FailureKind::Error => {
                self.slaves[i].free_instance();
                self.life[i] = Life::Freed;
            }
            FailureKind::Discard => {}
        }
        let cleanup_warnings = self.shutdown();
        MasterError::Slave(Box::new(FailureReport {
            slave,
            call,
            time: t,
            kind: f.kind,
            message: f.message,
            log,
            last_recorded: self.last_recorded,
            cleanup_warnings,
        }))
    }

    /// Terminates the slaves that may be terminated, then frees every slave not yet freed or
    /// abandoned. Returns the problems met.
    fn shutdown(&mut self) -> Vec<String> {
        let mut warnings = Vec::new();
        for &i in &self.setup.order {
            if self.life[i] == Life::Stepping {
                if let Err(f) = self.slaves[i].terminate() {
                    warnings.push(format!(
                        "{}: fmi2Terminate returned {}: {}",
                        self.slaves[i].name(),
                        f.kind,
                        f.message
                    ));
                    if f.kind == FailureKind::Fatal {
                        let group = self.setup.groups[i];
                        for j in 0..self.slaves.len() {
                            if self.setup.groups[j] == group && self.life[j] != Life::Freed {
                                self.slaves[j].abandon();
                                self.life[j] = Life::Abandoned;
                            }
                        }
                    }
                }
            }
        }
        for &i in &self.setup.order {
            if matches!(
                self.life[i],
                Life::Instantiated | Life::Initializing | Life::Stepping
            ) {
                self.slaves[i].free_instance();
                self.life[i] = Life::Freed;
            }
        }
        warnings
    }
}

#[cfg(test)]
mod tests;
