//! The co-simulation master: fixed-step Gauss-Seidel and Jacobi over a small [`Slave`] trait.
//!
//! The master knows nothing about archives, XML, system files or CSV: it gets slaves, a
//! resolved [`System`] (value references, types, signals), a [`Grid`] and a [`Sink`] for the
//! rows. That keeps it testable with in-memory fakes, which is where the ordering, the time
//! grid and the failure policy are pinned down.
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
//! A connection with a [`crate::system::Transform`] passes `factor * output + offset` instead
//! of the output, in the initial exchange and in every exchange of either algorithm.
//!
//! Recording. The row at `t_0`, then the row after every `record_every`-th step, and always
//! the row at the last communication point of a run that reaches its end.
//!
//! Before anything is called, [`prepare`] validates the system, looks for an algebraic loop,
//! counts steps and rows and refuses a run beyond [`Control::max_steps`] or beyond the sink's
//! own limit. Between two steps the master looks at [`Control::cancel`]: a cancelled run
//! terminates its slaves and returns with [`End::Cancelled`], its rows so far recorded.
//!
//! Failures, as FMI 2.0 allows a master to react:
//! - fmi2Discard: if the slave reports `fmi2Terminated = true`, the run ends cleanly at its
//!   `fmi2LastSuccessfulTime` (results up to there, a warning, success); otherwise it fails.
//! - fmi2Error: only fmi2FreeInstance is called on that instance (fmi2Terminate is illegal
//!   after an error); the others are terminated and freed.
//! - fmi2Fatal: nothing more is called on any instance of the same FMU, not even
//!   fmi2FreeInstance; the others are terminated and freed.
//!
//! In every case rows already given to the sink stay there, and the error names the slave,
//! the call, the time and the slave's last log lines.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::recorder::Num;
use crate::sink::{LimitExceeded, Sink, SinkError};
use crate::system::{Algorithm, Dependencies, Phase, Port, System, SystemError, Value, ValueType};

/// The default limit of steps of one run.
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000_000;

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

/// How a run is driven, besides the system.
#[derive(Debug, Clone, Copy)]
pub struct Control<'c> {
    /// Record the row after every this many steps (at least 1).
    pub record_every: u64,
    /// Refuse a run of more steps.
    pub max_steps: u64,
    /// Checked between steps: when it is set the run stops.
    pub cancel: Option<&'c AtomicBool>,
    /// Also set the stimuli's values at `t_0` before fmi2EnterInitializationMode (after the
    /// start values of the instantiated phase), not only inside initialisation mode: an FMU
    /// that solves its initialisation in fmi2EnterInitializationMode (OpenModelica's do)
    /// sees them only then. fmpy does not, so `simulate` leaves it off.
    pub inputs_before_initialization: bool,
}

impl Default for Control<'_> {
    fn default() -> Self {
        Control {
            record_every: 1,
            max_steps: DEFAULT_MAX_STEPS,
            cancel: None,
            inputs_before_initialization: false,
        }
    }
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

/// How a run that did not fail ended.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// At the end of its grid.
    Completed,
    /// Early, because a slave discarded a step and asked to terminate.
    Discarded(EarlyEnd),
    /// Early, because the cancel flag was set; `time` is the communication point reached.
    Cancelled { time: f64 },
}

/// A run that went to its end (possibly early, see [`End`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Steps completed.
    pub steps: u64,
    /// Rows given to the sink.
    pub rows: u64,
    /// Time of the last recorded row.
    pub end_time: f64,
    pub end: End,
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
            self.slave,
            self.call,
            self.kind,
            Num(self.time)
        )?;
        if !self.message.is_empty() {
            write!(f, ": {}", self.message)?;
        }
        match self.last_recorded {
            Some(t) => write!(f, " (results written up to t = {})", Num(t)),
            None => write!(f, " (no results written)"),
        }
    }
}

/// Why a run did not complete.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    #[error("invalid system: {0}")]
    System(#[from] SystemError),
    #[error("{0}")]
    Setup(String),
    #[error("algebraic loop under Gauss-Seidel: {cycle}; these outputs declare direct feedthrough (ModelStructure dependencies, an omitted attribute means all inputs): use the Jacobi algorithm, break the loop, or list the outputs that depend on no input within a step in the [[fmu]] key no_feedthrough")]
    AlgebraicLoop { cycle: String },
    #[error(transparent)]
    Limit(#[from] LimitExceeded),
    #[error("{0}")]
    Slave(Box<FailureReport>),
    #[error("recording at t = {}: {source}", Num(*.time))]
    Sink {
        time: f64,
        #[source]
        source: SinkError,
    },
    #[error("before the run: {0}")]
    SinkCheck(SinkError),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Life {
    Instantiated,
    Initializing,
    Stepping,
    Freed,
    Abandoned,
}

/// A run that passed every check, with its size known: what [`prepare`] returns.
pub struct Prepared<'a> {
    system: &'a System,
    grid: &'a Grid,
    control: Control<'a>,
    steps: u64,
    rows: u64,
}

impl Prepared<'_> {
    /// Steps the run will make (for the fmpy grid, an upper bound).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Rows the run will record at most.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Runs the co-simulation on `slaves` (one per instance of the system, instantiated).
    pub fn run(
        &self,
        slaves: &mut [Box<dyn Slave + '_>],
        sink: &mut dyn Sink,
    ) -> Result<Outcome, MasterError> {
        if slaves.len() != self.system.instances.len() {
            return Err(MasterError::Setup(format!(
                "{} slaves for {} instances",
                slaves.len(),
                self.system.instances.len()
            )));
        }
        sink.begin(&self.system.records, self.rows)
            .map_err(|source| MasterError::Sink {
                time: self.system.experiment.start,
                source,
            })?;
        let mut master = Master {
            life: vec![Life::Instantiated; slaves.len()],
            slaves,
            system: self.system,
            grid: self.grid,
            control: self.control,
            values: self
                .system
                .records
                .iter()
                .map(|p| Value::zero(p.ty))
                .collect(),
            reads: RecordReads::new(&self.system.records),
            last_recorded: None,
            steps: 0,
            rows: 0,
        };
        master.execute(sink)
    }
}

/// Checks everything that can be checked before a slave is called: the system
/// ([`System::validate`]), the grid, an algebraic loop under Gauss-Seidel, the number of steps
/// against [`Control::max_steps`], and the rows against the sink's limit ([`Sink::check`]).
pub fn prepare<'a>(
    system: &'a System,
    grid: &'a Grid,
    control: Control<'a>,
    sink: &dyn Sink,
) -> Result<Prepared<'a>, MasterError> {
    system.validate()?;
    if control.record_every == 0 {
        return Err(MasterError::Setup(
            "record every 0 steps: it must be at least 1".into(),
        ));
    }
    let steps = match grid {
        Grid::Fixed { step, steps } => {
            if !(step.is_finite() && *step > 0.0) {
                return Err(MasterError::Setup(format!(
                    "step {} must be finite and > 0",
                    Num(*step)
                )));
            }
            *steps
        }
        Grid::Fmpy {
            interval,
            stop,
            events,
            ..
        } => {
            if !(interval.is_finite() && *interval > 0.0) {
                return Err(MasterError::Setup(format!(
                    "output interval {} must be finite and > 0",
                    Num(*interval)
                )));
            }
            let regular = ((stop - system.experiment.start) / interval)
                .ceil()
                .max(0.0);
            // `as` saturates: an absurd count is refused by the limit below.
            (regular as u64).saturating_add(events.len() as u64)
        }
    };
    let (step, end) = match grid {
        // A saturated count gives no end: the stop time bounds the grid then.
        Grid::Fixed { step, steps } => (
            *step,
            (system.experiment.start + *steps as f64 * step).max(system.experiment.stop),
        ),
        Grid::Fmpy { interval, stop, .. } => (*interval, *stop),
    };
    check_resolution(system.experiment.start, end, step)?;
    if steps > control.max_steps {
        return Err(LimitExceeded {
            quantity: "steps".into(),
            needed: steps,
            limit: control.max_steps,
            option: "--max-steps",
            field: "Limits::max_steps",
        }
        .into());
    }
    if system.algorithm == Algorithm::GaussSeidel {
        if let Some(cycle) = find_algebraic_loop(system) {
            return Err(MasterError::AlgebraicLoop { cycle });
        }
    }
    // The row at t_0, every record_every-th step, the last point, and (fmpy grid) the row at
    // the last successful time of a terminating discard.
    let rows = (steps / control.record_every).saturating_add(3);
    sink.check(&system.records, rows)
        .map_err(MasterError::SinkCheck)?;
    Ok(Prepared {
        system,
        grid,
        control,
        steps,
        rows,
    })
}

/// The grid resolution: a step must span at least this many units in the last place of the
/// largest time of the grid, or its points cannot be told apart (nor steps made of equal
/// length) in floating point.
pub const MIN_STEP_ULPS: f64 = 256.0;

/// The distance from `x` (finite, >= 0) to the next larger `f64`.
pub fn ulp(x: f64) -> f64 {
    let x = x.abs();
    f64::from_bits(x.to_bits() + 1) - x
}

/// Refuses a grid from `start` to `end` whose `step` is below [`MIN_STEP_ULPS`] ULP of
/// `max(|start|, |end|)`.
pub fn check_resolution(start: f64, end: f64, step: f64) -> Result<(), MasterError> {
    let largest = start.abs().max(end.abs());
    if !largest.is_finite() {
        return Ok(());
    }
    let least = MIN_STEP_ULPS * ulp(largest);
    if step < least {
        return Err(MasterError::Setup(format!(
            "the time grid from t = {} to t = {} cannot be represented with step {}: the \
             times near {} are {} apart in floating point, and a step must span at least {} \
             of them ({}); use a larger step or a start time nearer 0",
            Num(start),
            Num(end),
            Num(step),
            Num(largest),
            Num(ulp(largest)),
            MIN_STEP_ULPS,
            Num(least)
        )));
    }
    Ok(())
}

/// Checks ([`prepare`]) and runs the co-simulation to the end of the grid.
pub fn run(
    slaves: &mut [Box<dyn Slave + '_>],
    system: &System,
    grid: &Grid,
    control: Control<'_>,
    sink: &mut dyn Sink,
) -> Result<Outcome, MasterError> {
    prepare(system, grid, control, sink)?.run(slaves, sink)
}

/// Looks for a cycle of connections through outputs with direct feedthrough. Nodes are the
/// connected outputs; an edge `a -> b` means `a` drives an input of `b`'s slave that `b`
/// depends on directly. Returns the cycle as text, e.g. `a.y -> b.u, b.z -> a.u`.
pub fn find_algebraic_loop(system: &System) -> Option<String> {
    let depends = |slave: usize, output: u32, input: u32| -> bool {
        match system.instances[slave]
            .feedthrough
            .iter()
            .find(|f| f.output == output)
            .map(|f| &f.dependencies)
        {
            None | Some(Dependencies::All) => true,
            Some(Dependencies::Inputs(inputs)) => inputs.contains(&input),
        }
    };
    let conns = &system.connections;
    // edges[i]: the connections j whose source output depends on the input that i drives.
    let edges: Vec<Vec<usize>> = conns
        .iter()
        .map(|ci| {
            conns
                .iter()
                .enumerate()
                .filter(|(_, cj)| {
                    cj.from.instance == ci.to.instance
                        && depends(cj.from.instance, cj.from.vr, ci.to.vr)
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

/// The reads of the recorded columns: one fmi2Get call per instance and type (a String
/// column alone), so that a row costs a few calls however many columns it has.
struct RecordReads {
    groups: Vec<ReadGroup>,
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
}

/// Columns of one instance and one type, read in one call.
struct ReadGroup {
    instance: usize,
    ty: ValueType,
    vrs: Vec<u32>,
    /// The column of each value reference.
    slots: Vec<usize>,
}

impl RecordReads {
    fn new(records: &[Port]) -> RecordReads {
        let mut groups: Vec<ReadGroup> = Vec::new();
        for (slot, p) in records.iter().enumerate() {
            let existing = groups
                .iter_mut()
                .find(|g| g.ty != ValueType::String && g.instance == p.instance && g.ty == p.ty);
            match existing {
                Some(g) => {
                    g.vrs.push(p.vr);
                    g.slots.push(slot);
                }
                None => groups.push(ReadGroup {
                    instance: p.instance,
                    ty: p.ty,
                    vrs: vec![p.vr],
                    slots: vec![slot],
                }),
            }
        }
        let longest = groups.iter().map(|g| g.vrs.len()).max().unwrap_or(0);
        RecordReads {
            groups,
            reals: vec![0.0; longest],
            integers: vec![0; longest],
            booleans: vec![false; longest],
        }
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
    system: &'s System,
    grid: &'s Grid,
    control: Control<'s>,
    life: Vec<Life>,
    values: Vec<Value>,
    reads: RecordReads,
    last_recorded: Option<f64>,
    steps: u64,
    rows: u64,
}

impl Master<'_, '_> {
    fn execute(&mut self, sink: &mut dyn Sink) -> Result<Outcome, MasterError> {
        let system = self.system;
        let experiment = &system.experiment;
        let t0 = experiment.start;
        for &i in &system.order {
            let r =
                self.slaves[i].setup_experiment(experiment.tolerance, t0, Some(experiment.stop));
            self.check_call(i, "fmi2SetupExperiment", t0, r)?;
        }
        self.apply_start_values(Phase::Instantiated)?;
        if self.control.inputs_before_initialization {
            for &i in &system.order {
                self.drive(i, t0)?;
            }
        }
        for &i in &system.order {
            let r = self.slaves[i].enter_initialization_mode();
            self.check_call(i, "fmi2EnterInitializationMode", t0, r)?;
            self.life[i] = Life::Initializing;
        }
        self.apply_start_values(Phase::Initialization)?;
        self.initial_exchange(t0)?;
        for &i in &system.order {
            let r = self.slaves[i].exit_initialization_mode();
            self.check_call(i, "fmi2ExitInitializationMode", t0, r)?;
            self.life[i] = Life::Stepping;
        }
        self.record(t0, sink)?;

        let every = self.control.record_every;
        let mut steps = Steps {
            grid: self.grid,
            start: t0,
            k: 0,
            time: t0,
            regular: 0,
        };
        let mut jacobi_buffer: Vec<Value> = system
            .connections
            .iter()
            .map(|c| Value::zero(c.from.ty))
            .collect();
        while let Some((t, h, next)) = steps.next_step() {
            if self
                .control
                .cancel
                .is_some_and(|flag| flag.load(Ordering::Relaxed))
            {
                let warnings = self.shutdown();
                return Ok(Outcome {
                    steps: self.steps,
                    rows: self.rows,
                    end_time: self.last_recorded.unwrap_or(t0),
                    end: End::Cancelled { time: t },
                    warnings,
                });
            }
            if system.algorithm == Algorithm::Jacobi {
                for (c, slot) in system.connections.iter().zip(jacobi_buffer.iter_mut()) {
                    let r = get(&mut *self.slaves[c.from.instance], &c.from, slot);
                    self.check_call(c.from.instance, "fmi2Get", t, r)?;
                }
                for (c, value) in system.connections.iter().zip(&jacobi_buffer) {
                    let r = set(&mut *self.slaves[c.to.instance], &c.to, &c.carry(value));
                    self.check_call(c.to.instance, "fmi2Set", t, r)?;
                }
            }
            for &i in &system.order {
                if system.algorithm == Algorithm::GaussSeidel {
                    self.exchange_into(i, t)?;
                }
                self.drive(i, t)?;
                match self.slaves[i].do_step(t, h) {
                    Ok(()) => {}
                    Err(f) if f.kind == FailureKind::Discard => {
                        return self.discarded(i, t, f, sink);
                    }
                    Err(f) => return Err(self.fail(i, "fmi2DoStep", t, f)),
                }
            }
            steps.advance(next);
            self.steps = steps.k;
            if steps.k.is_multiple_of(every) || steps.next_step().is_none() {
                self.record(next, sink)?;
            }
        }
        let warnings = self.shutdown();
        Ok(Outcome {
            steps: self.steps,
            rows: self.rows,
            end_time: self.last_recorded.unwrap_or(t0),
            end: End::Completed,
            warnings,
        })
    }

    fn apply_start_values(&mut self, phase: Phase) -> Result<(), MasterError> {
        let t0 = self.system.experiment.start;
        for s in self.system.start_values.iter().filter(|s| s.phase == phase) {
            let r = set(&mut *self.slaves[s.port.instance], &s.port, &s.value);
            self.check_call(s.port.instance, "fmi2Set (start value)", t0, r)?;
        }
        Ok(())
    }

    /// Sets the driven inputs at `t_0`, then propagates connected outputs to inputs until
    /// nothing changes (at most one pass per slave plus one): inside initialisation mode an
    /// output may depend on inputs, so one pass in execution order could leave a stale value.
    fn initial_exchange(&mut self, t0: f64) -> Result<(), MasterError> {
        for &i in &self.system.order {
            self.drive(i, t0)?;
        }
        let mut last: Vec<Option<Value>> = vec![None; self.system.connections.len()];
        for _ in 0..=self.slaves.len() {
            let mut changed = false;
            for (c, previous) in self.system.connections.iter().zip(last.iter_mut()) {
                let mut v = Value::zero(c.from.ty);
                let r = get(&mut *self.slaves[c.from.instance], &c.from, &mut v);
                self.check_call(c.from.instance, "fmi2Get (initial output)", t0, r)?;
                if previous.as_ref() != Some(&v) {
                    let r = set(&mut *self.slaves[c.to.instance], &c.to, &c.carry(&v));
                    self.check_call(c.to.instance, "fmi2Set (initial input)", t0, r)?;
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
        for c in self
            .system
            .connections
            .iter()
            .filter(|c| c.to.instance == i)
        {
            let mut v = Value::zero(c.from.ty);
            let r = get(&mut *self.slaves[c.from.instance], &c.from, &mut v);
            self.check_call(c.from.instance, "fmi2Get", t, r)?;
            let r = set(&mut *self.slaves[i], &c.to, &c.carry(&v));
            self.check_call(i, "fmi2Set", t, r)?;
        }
        Ok(())
    }

    /// Sets the signal-driven inputs of slave `i` at time `t`.
    fn drive(&mut self, i: usize, t: f64) -> Result<(), MasterError> {
        for d in self.system.stimuli.iter().filter(|d| d.port.instance == i) {
            let v = signal_value(d.port.ty, d.signal.value(t));
            let r = set(&mut *self.slaves[i], &d.port, &v);
            self.check_call(i, "fmi2Set (stimulus)", t, r)?;
        }
        Ok(())
    }

    fn record(&mut self, t: f64, sink: &mut dyn Sink) -> Result<(), MasterError> {
        let records = &self.system.records;
        let reads = &mut self.reads;
        for group in &reads.groups {
            let slave = &mut *self.slaves[group.instance];
            let n = group.vrs.len();
            let r = match group.ty {
                ValueType::Real => slave.get_real(&group.vrs, &mut reads.reals[..n]),
                ValueType::Integer => slave.get_integer(&group.vrs, &mut reads.integers[..n]),
                ValueType::Boolean => slave.get_boolean(&group.vrs, &mut reads.booleans[..n]),
                ValueType::String => get(
                    slave,
                    &records[group.slots[0]],
                    &mut self.values[group.slots[0]],
                ),
            };
            if let Err(f) = r {
                let instance = group.instance;
                return Err(self.fail(instance, "fmi2Get (record)", t, f));
            }
            for (k, &slot) in group.slots.iter().enumerate() {
                match group.ty {
                    ValueType::Real => self.values[slot] = Value::Real(reads.reals[k]),
                    ValueType::Integer => self.values[slot] = Value::Integer(reads.integers[k]),
                    ValueType::Boolean => self.values[slot] = Value::Boolean(reads.booleans[k]),
                    ValueType::String => {}
                }
            }
        }
        if let Err(source) = sink.row(t, &self.values) {
            let _ = self.shutdown();
            return Err(MasterError::Sink { time: t, source });
        }
        self.rows += 1;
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
        sink: &mut dyn Sink,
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
                    self.record(time, sink)?;
                }
                let warnings = self.shutdown();
                Ok(Outcome {
                    steps: self.steps,
                    rows: self.rows,
                    end_time: self.last_recorded.unwrap_or(t),
                    end: End::Discarded(EarlyEnd {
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
                let group = self.system.instances[i].fmu;
                for j in 0..self.slaves.len() {
                    if self.system.instances[j].fmu == group && self.life[j] != Life::Freed {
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
        for &i in &self.system.order {
            if self.life[i] == Life::Stepping {
                if let Err(f) = self.slaves[i].terminate() {
                    warnings.push(format!(
                        "{}: fmi2Terminate returned {}: {}",
                        self.slaves[i].name(),
                        f.kind,
                        f.message
                    ));
                    if f.kind == FailureKind::Fatal {
                        let group = self.system.instances[i].fmu;
                        for j in 0..self.slaves.len() {
                            if self.system.instances[j].fmu == group && self.life[j] != Life::Freed
                            {
                                self.slaves[j].abandon();
                                self.life[j] = Life::Abandoned;
                            }
                        }
                    }
                }
            }
        }
        for &i in &self.system.order {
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
