//! The commands of the `harness` binary, written as library functions so that tests can call
//! them: `info`, `run` (a scenario) and `simulate` (one FMU, like `fmpy simulate`).
//!
//! This is the only module that knows all the others: it loads FMUs ([`crate::loader`]),
//! resolves scenarios against their model descriptions ([`crate::scenario`]), adapts
//! instances to the master's [`Slave`] trait, turns stimuli into signals
//! ([`crate::signal`]), and streams rows to the CSV recorder ([`crate::recorder`]). Each
//! error keeps its cause; [`AppError::exit_code`] maps it to the process exit code.

use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use model_description::{Causality, ModelDescription, ScalarVariable, Variability, VariableType};

use crate::loader::{self, Fmu, Instance, InstanceError, InstanceOptions, LogLine, Status};
use crate::master::{self, Failure, FailureKind, Slave, SlaveResult};
use crate::recorder::{self, Cell, CsvRecorder};
use crate::scenario::{self, Overrides, Scenario};
use crate::signal::{self, CsvColumns, Signal};

/// Exit codes of the binary.
pub mod exit {
    /// Bad command line, scenario, input file or value (clap also uses 2).
    pub const USAGE: u8 = 2;
    /// The FMU cannot be loaded or instantiated.
    pub const LOAD: u8 = 3;
    /// An FMU failed during the simulation (fmi2Error, fmi2Fatal, or fmi2Discard without
    /// fmi2Terminated).
    pub const SIMULATION: u8 = 4;
    /// The results could not be written.
    pub const OUTPUT: u8 = 5;
}

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Scenario(#[from] scenario::ScenarioError),
    #[error(transparent)]
    Signal(#[from] signal::SignalError),
    #[error(transparent)]
    Load(#[from] loader::LoadError),
    #[error(transparent)]
    Instantiate(#[from] InstanceError),
    #[error(transparent)]
    Master(#[from] master::MasterError),
    #[error(transparent)]
    Record(#[from] recorder::RecordError),
}

impl AppError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            AppError::Usage(_) | AppError::Scenario(_) | AppError::Signal(_) => exit::USAGE,
            AppError::Load(_) | AppError::Instantiate(_) => exit::LOAD,
            AppError::Master(master::MasterError::Setup(_))
            | AppError::Master(master::MasterError::AlgebraicLoop { .. }) => exit::USAGE,
            AppError::Master(master::MasterError::Slave(_)) => exit::SIMULATION,
            AppError::Master(master::MasterError::Observer { .. }) | AppError::Record(_) => {
                exit::OUTPUT
            }
        }
    }

    /// Further lines for the report: the failing FMU's last log lines.
    pub fn details(&self) -> Vec<String> {
        match self {
            AppError::Master(master::MasterError::Slave(report)) => {
                let mut lines: Vec<String> =
                    report.log.iter().map(|l| format!("log: {l}")).collect();
                lines.extend(report.cleanup_warnings.iter().cloned());
                lines
            }
            AppError::Instantiate(InstanceError::Instantiate { log, .. }) => {
                log.iter().map(|l| format!("log: {l}")).collect()
            }
            _ => Vec::new(),
        }
    }
}

/// What a successful `run` or `simulate` did.
#[derive(Debug, Clone)]
pub struct Report {
    pub output: PathBuf,
    pub rows: u64,
    pub end_time: f64,
    pub warnings: Vec<String>,
}

/// Logging of the FMU instances.
#[derive(Debug, Clone, Copy, Default)]
pub struct LogOptions {
    /// fmi2Instantiate(loggingOn = true) and every log line echoed to stderr; otherwise only
    /// lines with status fmi2Warning or worse are echoed.
    pub debug: bool,
}

fn instance_options(log: LogOptions) -> InstanceOptions {
    let debug = log.debug;
    InstanceOptions {
        visible: false,
        logging_on: debug,
        keep_lines: 32,
        on_line: Some(Arc::new(move |line: &LogLine| {
            if debug || !matches!(line.status, Status::Ok | Status::Pending) {
                eprintln!("log: {line}");
            }
        })),
    }
}

/// An FMU instance as a master slave.
struct InstanceSlave {
    name: String,
    instance: Option<Instance>,
    /// The log lines, kept when the instance goes away.
    last_log: Vec<String>,
}

impl InstanceSlave {
    fn new(instance: Instance) -> InstanceSlave {
        InstanceSlave {
            name: instance.name().to_string(),
            instance: Some(instance),
            last_log: Vec::new(),
        }
    }

    fn with<T>(
        &mut self,
        f: impl FnOnce(&mut Instance) -> Result<T, InstanceError>,
    ) -> SlaveResult<T> {
        let instance = self.instance.as_mut().ok_or_else(|| Failure {
            kind: FailureKind::Error,
            message: "the instance was already freed".into(),
        })?;
        f(instance).map_err(failure)
    }

    fn keep_log(&mut self) {
        if let Some(instance) = &self.instance {
            self.last_log = instance
                .recent_log()
                .iter()
                .map(|l| l.to_string())
                .collect();
        }
    }
}

fn failure(e: InstanceError) -> Failure {
    let kind = match &e {
        InstanceError::Call { status, .. } => match status {
            Status::Discard => FailureKind::Discard,
            Status::Fatal => FailureKind::Fatal,
            _ => FailureKind::Error,
        },
        InstanceError::AfterFatal { .. } => FailureKind::Fatal,
        _ => FailureKind::Error,
    };
    let message = match &e {
        InstanceError::Call { .. } => String::new(),
        other => other.to_string(),
    };
    Failure { kind, message }
}

fn ok(status: Status) -> SlaveResult {
    match status {
        Status::Pending => Err(Failure {
            kind: FailureKind::Error,
            message: "fmi2Pending: asynchronous steps are not supported".into(),
        }),
        _ => Ok(()),
    }
}

impl Slave for InstanceSlave {
    fn name(&self) -> &str {
        &self.name
    }
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> SlaveResult {
        self.with(|i| i.setup_experiment(tolerance, start, stop))
            .and_then(ok)
    }
    fn enter_initialization_mode(&mut self) -> SlaveResult {
        self.with(|i| i.enter_initialization_mode()).and_then(ok)
    }
    fn exit_initialization_mode(&mut self) -> SlaveResult {
        self.with(|i| i.exit_initialization_mode()).and_then(ok)
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> SlaveResult {
        self.with(|i| i.set_real(vrs, values)).and_then(ok)
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> SlaveResult {
        self.with(|i| i.get_real(vrs, values)).and_then(ok)
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> SlaveResult {
        self.with(|i| i.set_integer(vrs, values)).and_then(ok)
    }
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> SlaveResult {
        self.with(|i| i.get_integer(vrs, values)).and_then(ok)
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> SlaveResult {
        self.with(|i| i.set_boolean(vrs, values)).and_then(ok)
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> SlaveResult {
        self.with(|i| i.get_boolean(vrs, values)).and_then(ok)
    }
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> SlaveResult {
        self.with(|i| i.set_string(vrs, values)).and_then(ok)
    }
    fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> SlaveResult {
        self.with(|i| i.get_string(vrs, values)).and_then(ok)
    }
    fn do_step(&mut self, t: f64, h: f64) -> SlaveResult {
        self.with(|i| i.do_step(t, h, true)).and_then(ok)
    }
    fn last_successful_time(&mut self) -> SlaveResult<f64> {
        self.with(|i| i.last_successful_time())
    }
    fn terminated(&mut self) -> SlaveResult<bool> {
        self.with(|i| i.terminated())
    }
    fn terminate(&mut self) -> SlaveResult {
        self.with(|i| i.terminate()).and_then(ok)
    }
    fn free_instance(&mut self) {
        self.keep_log();
        // Dropping the instance calls fmi2FreeInstance (unless the FMU went fatal).
        self.instance = None;
    }
    fn abandon(&mut self) {
        self.keep_log();
        if let Some(instance) = self.instance.take() {
            instance.mark_fatal();
            drop(instance);
        }
    }
    fn recent_log(&self) -> Vec<String> {
        match &self.instance {
            Some(i) => i.recent_log().iter().map(|l| l.to_string()).collect(),
            None => self.last_log.clone(),
        }
    }
}

/// Streams master rows into a CSV recorder.
struct CsvObserver<'r, W: std::io::Write> {
    recorder: &'r mut CsvRecorder<W>,
    cells: Vec<Cell<'static>>,
    rows: u64,
}

impl<W: std::io::Write> master::Observer for CsvObserver<'_, W> {
    fn observe(&mut self, time: f64, values: &[master::Value]) -> Result<(), String> {
        let has_text = values.iter().any(|v| matches!(v, master::Value::String(_)));
        let result = if has_text {
            let cells: Vec<Cell<'_>> = values.iter().map(cell).collect();
            self.recorder.write_row(time, &cells)
        } else {
            self.cells.clear();
            self.cells.extend(values.iter().map(|v| match v {
                master::Value::Real(x) => Cell::Real(*x),
                master::Value::Integer(x) => Cell::Integer(*x),
                master::Value::Boolean(x) => Cell::Boolean(*x),
                master::Value::String(_) => Cell::Text(""),
            }));
            self.recorder.write_row(time, &self.cells)
        };
        self.rows += 1;
        result.map_err(|e| e.to_string())
    }
}

fn cell(v: &master::Value) -> Cell<'_> {
    match v {
        master::Value::Real(x) => Cell::Real(*x),
        master::Value::Integer(x) => Cell::Integer(*x),
        master::Value::Boolean(x) => Cell::Boolean(*x),
        master::Value::String(s) => Cell::Text(s),
    }
}

fn value_type(kind: scenario::Kind) -> master::ValueType {
    match kind {
        scenario::Kind::Real => master::ValueType::Real,
        scenario::Kind::Integer => master::ValueType::Integer,
        scenario::Kind::Boolean => master::ValueType::Boolean,
        scenario::Kind::String => master::ValueType::String,
    }
}

fn port(v: &scenario::VarRef) -> master::Port {
    master::Port {
        slave: v.instance,
        vr: v.vr,
        ty: value_type(v.kind),
        name: v.name.clone(),
    }
}

fn master_value(v: &scenario::Value) -> master::Value {
    match v {
        scenario::Value::Real(x) => master::Value::Real(*x),
        scenario::Value::Integer(x) => master::Value::Integer(*x),
        scenario::Value::Boolean(x) => master::Value::Boolean(*x),
        scenario::Value::String(x) => master::Value::String(x.clone()),
    }
}

fn phase(p: scenario::SetPhase) -> master::Phase {
    match p {
        scenario::SetPhase::Instantiated => master::Phase::Instantiated,
        scenario::SetPhase::Initialization => master::Phase::Initialization,
    }
}

fn drive(input: &scenario::VarRef, signal: Signal) -> master::Drive {
    master::Drive {
        port: port(input),
        signal: Box::new(move |t| signal.value(t)),
    }
}

/// The direct feedthrough of every output, from ModelStructure/Outputs: `dependencies`
/// lists 1-based ModelVariables indices; only the inputs among them matter to the master.
fn feedthrough(md: &ModelDescription) -> Vec<master::Feedthrough> {
    md.model_structure
        .outputs
        .iter()
        .filter_map(|unknown| {
            let output = md.variable_at(unknown.index)?;
            let dependencies = match &unknown.dependencies {
                None => master::Dependencies::All,
                Some(indices) => master::Dependencies::Inputs(
                    indices
                        .iter()
                        .filter_map(|&i| md.variable_at(i))
                        .filter(|v| v.causality == Causality::Input)
                        .map(|v| v.value_reference)
                        .collect(),
                ),
            };
            Some(master::Feedthrough {
                output: output.value_reference,
                dependencies,
            })
        })
        .collect()
}

/// Loads each distinct FMU path once; returns the FMUs and, per instance, its FMU's index.
fn load_all(paths: &[PathBuf]) -> Result<(Vec<Fmu>, Vec<usize>), AppError> {
    let mut fmus: Vec<Fmu> = Vec::new();
    let mut keys: Vec<PathBuf> = Vec::new();
    let mut index = Vec::new();
    for path in paths {
        let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.clone());
        match keys.iter().position(|k| *k == key) {
            Some(i) => index.push(i),
            None => {
                fmus.push(Fmu::load(path)?);
                keys.push(key);
                index.push(fmus.len() - 1);
            }
        }
    }
    Ok((fmus, index))
}

/// Options of `harness run`.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub overrides: Overrides,
    /// Default: `<scenario stem>.csv` in the current directory.
    pub output: Option<PathBuf>,
    pub log: LogOptions,
}

/// `harness run`: a scenario.
pub fn run(scenario_path: &Path, options: &RunOptions) -> Result<Report, AppError> {
    let scenario = Scenario::read(scenario_path)?;
    let specs = scenario.instances();
    let paths: Vec<PathBuf> = specs.iter().map(|s| s.path.clone()).collect();
    let (fmus, fmu_of) = load_all(&paths)?;
    let descriptions: Vec<&ModelDescription> = fmu_of
        .iter()
        .map(|&i| fmus[i].model_description())
        .collect();
    let plan = scenario.resolve(&descriptions, &options.overrides)?;

    let mut warnings: Vec<String> = fmus.iter().flat_map(|f| f.warnings().to_vec()).collect();
    warnings.extend(plan.warnings.iter().cloned());

    let output = options.output.clone().unwrap_or_else(|| {
        let stem = scenario_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "results".into());
        PathBuf::from(format!("{stem}.csv"))
    });

    let instance_options = instance_options(options.log);
    let mut slaves: Vec<Box<dyn Slave>> = Vec::new();
    for (spec, &f) in specs.iter().zip(&fmu_of) {
        let instance = fmus[f].instantiate(&spec.name, &instance_options)?;
        slaves.push(Box::new(InstanceSlave::new(instance)));
    }

    let setup = master::Setup {
        start: plan.start,
        stop: plan.stop,
        tolerance: plan.tolerance,
        grid: master::Grid::Fixed {
            step: plan.step,
            steps: plan.steps,
        },
        algorithm: match plan.algorithm {
            scenario::Algorithm::GaussSeidel => master::Algorithm::GaussSeidel,
            scenario::Algorithm::Jacobi => master::Algorithm::Jacobi,
        },
        order: plan.order.clone(),
        groups: fmu_of.clone(),
        start_values: plan
            .fixed
            .iter()
            .map(|f| master::StartValue {
                port: port(&f.var),
                value: master_value(&f.value),
                phase: phase(f.phase),
            })
            .collect(),
        connections: plan
            .connections
            .iter()
            .map(|(from, to)| master::Connection {
                from: port(from),
                to: port(to),
            })
            .collect(),
        drives: plan
            .stimuli
            .iter()
            .map(|s| drive(&s.input, s.signal.clone()))
            .collect(),
        records: plan.records.iter().map(port).collect(),
        feedthrough: descriptions.iter().map(|md| feedthrough(md)).collect(),
    };
    let names: Vec<String> = plan.records.iter().map(|r| r.name.clone()).collect();
    execute(&mut slaves, &setup, &output, &names, warnings)
}

/// Runs the master with a CSV recorder; the file is flushed whatever the outcome.
fn execute(
    slaves: &mut [Box<dyn Slave>],
    setup: &master::Setup,
    output: &Path,
    names: &[String],
    mut warnings: Vec<String>,
) -> Result<Report, AppError> {
    let mut recorder = CsvRecorder::create(output, names)?;
    let mut observer = CsvObserver {
        recorder: &mut recorder,
        cells: Vec::with_capacity(names.len()),
        rows: 0,
    };
    let result = master::run(slaves, setup, &mut observer);
    let rows = observer.rows;
    let flushed = recorder.flush();
    let outcome = result?;
    flushed?;
    if let Some(early) = &outcome.early_end {
        warnings.push(format!(
            "{}: fmi2DoStep from t = {} returned fmi2Discard with fmi2Terminated = true; the \
             simulation ended at its last successful time t = {}",
            early.slave, early.step_start, early.time
        ));
    }
    warnings.extend(outcome.warnings.iter().cloned());
    Ok(Report {
        output: output.to_path_buf(),
        rows,
        end_time: outcome.end_time,
        warnings,
    })
}

/// Options of `harness simulate`.
#[derive(Debug, Clone, Default)]
pub struct SimulateOptions {
    pub input_file: Option<PathBuf>,
    /// `name=value` pairs.
    pub start_values: Vec<String>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// The output interval, which is the communication step (fmpy's `--output-interval`).
    pub step: Option<f64>,
    /// Default: `<fmu stem>_out.csv` in the current directory.
    pub output: Option<PathBuf>,
    pub log: LogOptions,
}

/// fmpy's `auto_interval`: a round interval dividing `t` into 500 to 1000 steps.
pub fn auto_interval(t: f64) -> f64 {
    // `np.round` rounds half to even, as `f64::round_ties_even` does.
    let mut h = 10f64.powf(t.log10().round_ties_even() - 3.0);
    let n = t / h;
    if n >= 2500.0 {
        h *= 5.0;
    } else if n >= 2000.0 {
        h *= 4.0;
    } else if n >= 1000.0 {
        h *= 2.0;
    } else if n <= 200.0 {
        h /= 5.0;
    } else if n <= 250.0 {
        h /= 4.0;
    } else if n <= 500.0 {
        h /= 2.0;
    }
    h
}

/// The variables fmpy records by default, in the column order its recorder gives them: the
/// outputs (else the first five variables), Reals first, then Integers and Enumerations,
/// then Booleans; Strings and a variable named `time` are left out.
fn default_records(md: &ModelDescription) -> Vec<&ScalarVariable> {
    let outputs: Vec<&ScalarVariable> = md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    let chosen = if outputs.is_empty() {
        md.model_variables.iter().take(5).collect()
    } else {
        outputs
    };
    let of = |pred: fn(&VariableType) -> bool| {
        chosen
            .iter()
            .copied()
            .filter(move |v| v.name != "time" && pred(&v.ty))
    };
    of(|t| matches!(t, VariableType::Real { .. }))
        .chain(of(|t| {
            matches!(
                t,
                VariableType::Integer { .. } | VariableType::Enumeration { .. }
            )
        }))
        .chain(of(|t| matches!(t, VariableType::Boolean { .. })))
        .collect()
}

/// `harness simulate`: one FMU, the way `fmpy simulate` runs a co-simulation FMU.
pub fn simulate(fmu_path: &Path, options: &SimulateOptions) -> Result<Report, AppError> {
    let fmu = Fmu::load(fmu_path)?;
    let md = fmu.model_description();
    let mut warnings = fmu.warnings().to_vec();
    let instance_name = md
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.clone())
        .unwrap_or_default();
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let start = options.start_time.or(experiment.start_time).unwrap_or(0.0);
    let stop = options
        .stop_time
        .or(experiment.stop_time)
        .unwrap_or(start + 1.0);
    if !(start.is_finite() && stop.is_finite() && stop > start) {
        return Err(AppError::Usage(format!(
            "stop time {stop} must be after start time {start}"
        )));
    }
    let interval = match options.step {
        Some(h) => h,
        None => match experiment.step_size {
            Some(mut h) => {
                while (stop - start) / h > 1000.0 {
                    h *= 2.0;
                }
                h
            }
            None => auto_interval(stop - start),
        },
    };
    if !(interval.is_finite() && interval > 0.0) {
        return Err(AppError::Usage(format!(
            "step {interval} must be finite and > 0"
        )));
    }
    let variable = |name: &str| -> Result<&ScalarVariable, AppError> {
        md.variable(name).ok_or_else(|| {
            AppError::Usage(format!(
                "{}: no variable \"{name}\"{}",
                fmu_path.display(),
                scenario::suggest(name, md.model_variables.iter().map(|v| v.name.as_str()))
            ))
        })
    };
    let var_ref = |sv: &ScalarVariable| scenario::VarRef {
        instance: 0,
        vr: sv.value_reference,
        kind: match sv.ty.base_type() {
            model_description::BaseType::Real => scenario::Kind::Real,
            model_description::BaseType::Integer | model_description::BaseType::Enumeration => {
                scenario::Kind::Integer
            }
            model_description::BaseType::Boolean => scenario::Kind::Boolean,
            model_description::BaseType::String => scenario::Kind::String,
        },
        name: sv.name.clone(),
    };

    let mut start_values = Vec::new();
    for pair in &options.start_values {
        let (name, text) = pair.split_once('=').ok_or_else(|| {
            AppError::Usage(format!("--start-values {pair}: expected name=value"))
        })?;
        let sv = variable(name.trim())?;
        let value = scenario::text_value(md, sv, text.trim())
            .map_err(|m| AppError::Usage(format!("--start-values {pair}: {m}")))?;
        let set_phase = scenario::settable(sv)
            .map_err(|m| AppError::Usage(format!("--start-values {pair}: {name} {m}")))?;
        start_values.push(master::StartValue {
            port: port(&var_ref(sv)),
            value: master_value(&value),
            phase: phase(set_phase),
        });
    }

    let mut drives = Vec::new();
    let mut events = Vec::new();
    if let Some(input_file) = &options.input_file {
        let columns = CsvColumns::read(input_file)?;
        let mut used: HashSet<String> = HashSet::new();
        for (name, _) in &columns.columns {
            let sv = variable(name)?;
            if sv.causality != Causality::Input && sv.variability != Variability::Tunable {
                return Err(AppError::Usage(format!(
                    "{}: column \"{name}\" is not an input (nor a tunable variable) of {}",
                    input_file.display(),
                    fmu_path.display()
                )));
            }
            if matches!(sv.ty, VariableType::String { .. }) {
                return Err(AppError::Usage(format!(
                    "{}: column \"{name}\" is a String variable",
                    input_file.display()
                )));
            }
            let interpolation = scenario::default_interpolation(sv);
            // A present column always yields a table.
            if let Some(table) = columns.table(name, interpolation) {
                events.extend(table.event_times());
                drives.push(drive(&var_ref(sv), Signal::Table(table)));
            }
            used.insert(name.clone());
        }
        for sv in md
            .model_variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            if !used.contains(&sv.name) {
                warnings.push(format!(
                    "{}: no column for input \"{}\"",
                    input_file.display(),
                    sv.name
                ));
            }
        }
        // A repeated time is an event at that time (fmpy's findEvents).
        events.sort_by(f64::total_cmp);
        events.dedup();
    }
    for d in &drives {
        if start_values
            .iter()
            .any(|s| s.port.vr == d.port.vr && s.port.ty == d.port.ty)
        {
            return Err(AppError::Usage(format!(
                "{} is driven twice: by the input file and by --start-values",
                d.port.name
            )));
        }
    }

    let records: Vec<scenario::VarRef> = default_records(md).into_iter().map(var_ref).collect();
    let variable_step = md
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_handle_variable_communication_step_size);
    let setup = master::Setup {
        start,
        stop,
        tolerance: experiment.tolerance,
        grid: master::Grid::Fmpy {
            interval,
            stop,
            events,
            variable_step,
        },
        algorithm: master::Algorithm::GaussSeidel,
        order: vec![0],
        groups: vec![0],
        start_values,
        connections: Vec::new(),
        drives,
        records: records.iter().map(port).collect(),
        feedthrough: vec![feedthrough(md)],
    };
    let output = options.output.clone().unwrap_or_else(|| {
        let stem = fmu_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "fmu".into());
        PathBuf::from(format!("{stem}_out.csv"))
    });
    let instance = fmu.instantiate(&instance_name, &instance_options(options.log))?;
    let mut slaves: Vec<Box<dyn Slave>> = vec![Box::new(InstanceSlave::new(instance))];
    let names: Vec<String> = records.iter().map(|r| r.name.clone()).collect();
    execute(&mut slaves, &setup, &output, &names, warnings)
}

/// `harness info`: model, capabilities, variables.
pub fn info(fmu_path: &Path) -> Result<String, AppError> {
    // The description is shown even when the binary cannot be loaded here (a PythonFMU
    // binary without libpython preloaded, a missing function): that is reported as a line.
    let (description, mut warnings) = Fmu::describe(fmu_path)?;
    let loaded = Fmu::load(fmu_path);
    let md = match &loaded {
        Ok(fmu) => {
            warnings = fmu.warnings().to_vec();
            fmu.model_description()
        }
        Err(_) => &description,
    };
    let mut out = String::new();
    let _ = writeln!(out, "Model:        {}", md.model_name);
    if let Some(d) = &md.description {
        let _ = writeln!(out, "Description:  {d}");
    }
    match &loaded {
        Ok(fmu) => {
            let _ = writeln!(
                out,
                "FMI version:  {} (binary reports {})",
                md.fmi_version,
                fmu.version()
            );
        }
        Err(_) => {
            let _ = writeln!(out, "FMI version:  {}", md.fmi_version);
        }
    }
    let _ = writeln!(out, "GUID:         {}", md.guid);
    if let Some(tool) = &md.generation_tool {
        let _ = writeln!(out, "Generated by: {tool}");
    }
    if let Some(cs) = &md.co_simulation {
        match &loaded {
            Ok(fmu) => {
                let _ = writeln!(out, "Binary:       {}", fmu.binary());
            }
            Err(e) => {
                let _ = writeln!(out, "Binary:       not loadable: {e}");
            }
        }
        let flags = [
            (
                "canHandleVariableCommunicationStepSize",
                cs.can_handle_variable_communication_step_size,
            ),
            ("canInterpolateInputs", cs.can_interpolate_inputs),
            ("canRunAsynchronuously", cs.can_run_asynchronuously),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                cs.can_be_instantiated_only_once_per_process,
            ),
            (
                "canNotUseMemoryManagementFunctions",
                cs.can_not_use_memory_management_functions,
            ),
            ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
            ("canSerializeFMUstate", cs.can_serialize_fmu_state),
            (
                "providesDirectionalDerivative",
                cs.provides_directional_derivative,
            ),
            ("needsExecutionTool", cs.needs_execution_tool),
        ];
        let claimed: Vec<&str> = flags.iter().filter(|(_, v)| *v).map(|(n, _)| *n).collect();
        let _ = writeln!(
            out,
            "Capabilities: {}{}",
            if claimed.is_empty() {
                "none".to_string()
            } else {
                claimed.join(", ")
            },
            if cs.max_output_derivative_order > 0 {
                format!(
                    ", maxOutputDerivativeOrder={}",
                    cs.max_output_derivative_order
                )
            } else {
                String::new()
            }
        );
    }
    if let Some(e) = &md.default_experiment {
        let show = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            out,
            "Default experiment: start {}, stop {}, step {}, tolerance {}",
            show(e.start_time),
            show(e.stop_time),
            show(e.step_size),
            show(e.tolerance)
        );
    }
    let _ = writeln!(out, "Variables ({}):", md.model_variables.len());
    let _ = writeln!(
        out,
        "  {:<24} {:>6}  {:<20} {:<11} {:<22} {:<12} {:<8} description",
        "name", "vr", "causality", "variability", "type", "start", "unit"
    );
    for v in &md.model_variables {
        let (ty, start, unit) = describe_type(md, v);
        let _ = writeln!(
            out,
            "  {:<24} {:>6}  {:<20} {:<11} {:<22} {:<12} {:<8} {}",
            v.name,
            v.value_reference,
            format!("{:?}", v.causality).to_lowercase_first(),
            format!("{:?}", v.variability).to_lowercase(),
            ty,
            start,
            unit,
            v.description.clone().unwrap_or_default()
        );
    }
    for w in &warnings {
        let _ = writeln!(out, "warning: {w}");
    }
    Ok(out)
}

trait LowerFirst {
    fn to_lowercase_first(&self) -> String;
}

impl LowerFirst for String {
    /// `CalculatedParameter` -> `calculatedParameter`, as the XML spells causalities.
    fn to_lowercase_first(&self) -> String {
        let mut chars = self.chars();
        match chars.next() {
            Some(c) => c.to_lowercase().chain(chars).collect(),
            None => String::new(),
        }
    }
}

fn describe_type(md: &ModelDescription, v: &ScalarVariable) -> (String, String, String) {
    let show = |x: Option<String>| x.unwrap_or_else(|| "-".into());
    match &v.ty {
        VariableType::Real { start, unit, .. } => (
            "Real".into(),
            show(start.map(|s| s.to_string())),
            show(unit.clone()),
        ),
        VariableType::Integer { start, .. } => (
            "Integer".into(),
            show(start.map(|s| s.to_string())),
            "-".into(),
        ),
        VariableType::Boolean { start, .. } => (
            "Boolean".into(),
            show(start.map(|s| s.to_string())),
            "-".into(),
        ),
        VariableType::String { start, .. } => (
            "String".into(),
            show(start.as_ref().map(|s| format!("\"{s}\""))),
            "-".into(),
        ),
        VariableType::Enumeration {
            declared_type,
            start,
            ..
        } => {
            let item = start.and_then(|s| {
                md.simple_type(declared_type).and_then(|t| match &t.kind {
                    model_description::SimpleTypeKind::Enumeration { items, .. } => items
                        .iter()
                        .find(|i| i.value == s)
                        .map(|i| format!("{s} ({})", i.name)),
                    _ => None,
                })
            });
            (
                format!("Enumeration {declared_type}"),
                show(item.or_else(|| start.map(|s| s.to_string()))),
                "-".into(),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_interval_matches_fmpy() {
        // fmpy.util.auto_interval for a few spans (values computed by its formula).
        assert_eq!(auto_interval(1.0), 0.002);
        assert_eq!(auto_interval(10.0), 0.02);
        assert_eq!(auto_interval(2.0), 0.004);
        assert_eq!(auto_interval(3.0), 0.005);
        assert!((auto_interval(0.35) - 0.0005).abs() < 1e-18);
    }

    #[test]
    fn failures_map_to_master_kinds() {
        let call = |status| InstanceError::Call {
            instance: "i".into(),
            function: "fmi2DoStep",
            status,
        };
        assert_eq!(failure(call(Status::Discard)).kind, FailureKind::Discard);
        assert_eq!(failure(call(Status::Error)).kind, FailureKind::Error);
        assert_eq!(failure(call(Status::Fatal)).kind, FailureKind::Fatal);
        let after = InstanceError::AfterFatal {
            instance: "i".into(),
            function: "fmi2GetReal",
        };
        assert_eq!(failure(after).kind, FailureKind::Fatal);
        assert!(ok(Status::Pending).is_err());
        assert!(ok(Status::Warning).is_ok());
    }
}
