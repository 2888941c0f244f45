//! The co-simulation master: fixed-step Gauss-Seidel and Jacobi over the importer's
//! [`Slave`] trait.
//!
//! The master knows nothing about archives, XML, system files or CSV: it gets slaves, a
//! resolved [`System`] (value references, types, signals), a [`Grid`] and a [`Sink`] for the
//! rows. That keeps it testable with in-memory fakes, which is where the ordering, the time
//! grid and the failure policy are pinned down. It is cut along its concerns: the time grid
//! and its fmpy mimicry ([`grid`]), the algebraic-loop search ([`loops`]), the typed exchange
//! with the slaves (`exchange`, `inputs`) and the failure policy ([`policy`]); this module holds the
//! checks before a run ([`prepare`]) and the order of calls of one run.
//!
//! Algorithms, for a step from `t_k` to `t_{k+1}`:
//! - Gauss-Seidel: slaves in `order`; before slave `s` steps, its connected inputs take the
//!   sources' current outputs, so a source earlier in the order gives its value at `t_{k+1}`
//!   and a later one its value at `t_k`. A cycle of connections through outputs with direct
//!   feedthrough (an algebraic loop) cannot be ordered and is refused.
//! - Jacobi: all connected outputs are read at `t_k` first, then every slave steps: each
//!   coupling is delayed by one step.
//!
//! Before a slave steps, its connected and driven inputs are set, scalars of one type in one
//! call ([`inputs`]).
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
//! The stepping loop allocates nothing for scalar values: the values it passes live in
//! buffers made before the first step (one per connection, one per recorded column).

mod exchange;
pub mod grid;
mod inputs;
pub mod loops;
pub mod policy;

use std::sync::atomic::{AtomicBool, Ordering};

use fmi_import::{FmiVersion, Slave};

use crate::recorder::Num;
use crate::sink::{LimitExceeded, Sink, SinkError};
use crate::system::{Algorithm, Phase, System, SystemError, Value};

use exchange::RecordReads;
pub use grid::{check_resolution, ulp, Grid, MIN_STEP_ULPS};
use inputs::SlaveInputs;
pub use loops::find_algebraic_loop;
use policy::Life;
pub use policy::{EarlyReturn, FailureReport};

/// The default limit of steps of one run.
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000_000;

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

/// A run that ended early because a slave's step asked to end the simulation (FMI 2.0:
/// fmi2Discard, then fmi2Terminated = true).
#[derive(Debug, Clone, PartialEq)]
pub struct EarlyEnd {
    pub slave: String,
    /// The slave's FMI version, which says how it asked to end.
    pub fmi: FmiVersion,
    /// The slave's last successful time.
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
    /// Early, because a slave's step asked to end the simulation.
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
            values: self.system.records.iter().map(Value::zero_of).collect(),
            reads: RecordReads::new(&self.system.records),
            carried: self
                .system
                .connections
                .iter()
                .map(|c| Value::zero_of(&c.from))
                .collect(),
            inputs: SlaveInputs::of(self.system),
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
    let steps = grid.steps(system.experiment.start)?;
    grid.check(system.experiment.start, system.experiment.stop)?;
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
    // the last successful time of a terminating step.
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

/// One run in progress.
struct Master<'s, 'a> {
    slaves: &'s mut [Box<dyn Slave + 'a>],
    system: &'s System,
    grid: &'s Grid,
    control: Control<'s>,
    life: Vec<Life>,
    /// The row being recorded, one value per column.
    values: Vec<Value>,
    reads: RecordReads,
    /// Per connection, its output's value as last read.
    carried: Vec<Value>,
    /// Per instance, the inputs set before its step.
    inputs: Vec<SlaveInputs>,
    last_recorded: Option<f64>,
    steps: u64,
    rows: u64,
}

impl Master<'_, '_> {
    fn execute(&mut self, sink: &mut dyn Sink) -> Result<Outcome, MasterError> {
        let system = self.system;
        let experiment = &system.experiment;
        let t0 = experiment.start;
        let (tolerance, stop) = (experiment.tolerance, Some(experiment.stop));
        for &i in &system.order {
            let r = self.slaves[i].setup_experiment(tolerance, t0, stop);
            self.check_call(i, "SetupExperiment", t0, r)?;
        }
        self.apply_start_values(Phase::Instantiated)?;
        if self.control.inputs_before_initialization {
            for &i in &system.order {
                self.drive(i, t0, true)?;
            }
        }
        for &i in &system.order {
            let r = self.slaves[i].enter_initialization_mode(tolerance, t0, stop);
            self.check_call(i, "EnterInitializationMode", t0, r)?;
            self.life[i] = Life::Initializing;
        }
        self.apply_start_values(Phase::Initialization)?;
        self.initial_exchange(t0)?;
        for &i in &system.order {
            let r = self.slaves[i].exit_initialization_mode();
            self.check_call(i, "ExitInitializationMode", t0, r)?;
            self.life[i] = Life::Stepping;
        }
        self.record(t0, sink)?;

        let every = self.control.record_every;
        let mut steps = grid::Steps::new(self.grid, t0);
        // Steps left until the next recorded row (every `every`-th step), counted down rather
        // than divided; and the step after the one being made, asked of the grid once.
        let mut until_row = every;
        let mut upcoming = steps.next_step();
        while let Some((t, h, next)) = upcoming {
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
                for j in 0..system.connections.len() {
                    self.read_output(j, t)?;
                }
            }
            for &i in &system.order {
                if system.algorithm == Algorithm::GaussSeidel {
                    for k in 0..self.inputs[i].connections.len() {
                        self.read_output(self.inputs[i].connections[k], t)?;
                    }
                }
                self.set_inputs(i, t)?;
                match self.slaves[i].do_step(t, h) {
                    Ok(end) if !end.terminate && !end.early_return => {}
                    Ok(end) if end.terminate => {
                        return self.end_early(i, t, end.last_successful_time, sink);
                    }
                    Ok(end) => return Err(self.refuse_early_return(i, t, end)),
                    Err(f) => return Err(self.fail(i, "DoStep", t, f)),
                }
            }
            steps.advance(next);
            self.steps = steps.k;
            upcoming = steps.next_step();
            until_row -= 1;
            if until_row == 0 || upcoming.is_none() {
                until_row = every;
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
            let r = exchange::set(&mut *self.slaves[s.port.instance], s.port.vr, &s.value);
            self.check_call(s.port.instance, "Set (start value)", t0, r)?;
        }
        Ok(())
    }

    /// Sets the driven inputs at `t_0`, then propagates connected outputs to inputs until
    /// nothing changes (at most one pass per slave plus one): inside initialisation mode an
    /// output may depend on inputs, so one pass in execution order could leave a stale value.
    fn initial_exchange(&mut self, t0: f64) -> Result<(), MasterError> {
        for &i in &self.system.order {
            self.drive(i, t0, true)?;
        }
        let system = self.system;
        let mut last: Vec<Option<Value>> = vec![None; system.connections.len()];
        for _ in 0..=self.slaves.len() {
            let mut changed = false;
            for (c, previous) in system.connections.iter().zip(last.iter_mut()) {
                let mut v = Value::zero_of(&c.from);
                let r = exchange::get(&mut *self.slaves[c.from.instance], c.from.vr, &mut v);
                self.check_call(c.from.instance, "Get (initial output)", t0, r)?;
                if previous.as_ref() != Some(&v) {
                    let r = exchange::set_carried(&mut *self.slaves[c.to.instance], c, &v);
                    self.check_call(c.to.instance, "Set (initial input)", t0, r)?;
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

    /// Reads the output of connection `j` into its carried value.
    #[inline]
    fn read_output(&mut self, j: usize, t: f64) -> Result<(), MasterError> {
        let from = &self.system.connections[j].from;
        let r = exchange::get(
            &mut *self.slaves[from.instance],
            from.vr,
            &mut self.carried[j],
        );
        self.check_call(from.instance, "Get", t, r)
    }

    /// Sets the inputs of slave `i` before its step from `t`: the connected ones from the
    /// carried values, the driven ones from their signals ([`inputs`]).
    #[inline]
    fn set_inputs(&mut self, i: usize, t: f64) -> Result<(), MasterError> {
        let r = inputs::set_inputs(
            &mut *self.slaves[i],
            self.system,
            &self.carried,
            &mut self.inputs[i],
            t,
        );
        r.map_err(|(call, f)| self.fail(i, call, t, f))
    }

    /// Sets the signal-driven inputs of slave `i` at time `t`; `initial` in initialisation
    /// mode, where a table gives its value before an event at `t`
    /// ([`crate::signal::Signal::initial_value`], fmpy's rule), the first step then setting
    /// the value after it.
    fn drive(&mut self, i: usize, t: f64, initial: bool) -> Result<(), MasterError> {
        let system = self.system;
        for d in system.stimuli.iter().filter(|d| d.port.instance == i) {
            let value = if initial {
                d.signal.initial_value(t)
            } else {
                d.signal.value(t)
            };
            let v = exchange::signal_value(d.port.ty, value);
            let r = exchange::set(&mut *self.slaves[i], d.port.vr, &v);
            self.check_call(i, "Set (stimulus)", t, r)?;
        }
        Ok(())
    }

    fn record(&mut self, t: f64, sink: &mut dyn Sink) -> Result<(), MasterError> {
        for g in 0..self.reads.groups.len() {
            let group = &mut self.reads.groups[g];
            let instance = group.instance;
            if let Err(f) = group.read(&mut *self.slaves[instance], &mut self.values) {
                return Err(self.fail(instance, "Get (record)", t, f));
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
}

#[cfg(test)]
mod tests;
