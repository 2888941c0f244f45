//! The in-memory run API: load each FMU once, instantiate per run, send the rows to a sink.
//!
//! The command line, the paper and (later) a Python package all run systems through this
//! module:
//!
//! - [`FmuCache`] unpacks and loads each FMU file once (by canonical path) and hands out
//!   shared [`Fmu`]s; [`FmuCache::loads`] counts the loads, so a caller can check that many
//!   runs unpacked each FMU once. An FMU that claims `canBeInstantiatedOnlyOncePerProcess` is
//!   loaded afresh for each run instead.
//! - [`Simulation`] is a resolved [`System`] with its FMUs loaded. [`Simulation::run`] sends
//!   the rows to any [`Sink`] (a [`CsvSink`] streams them to a file);
//!   [`Simulation::run_in_memory`] returns a [`Recording`] that the metrics read.
//! - [`RunOptions`] holds the [`Limits`] (steps, CSV bytes, memory), `record_every`, and the
//!   cancel flag, an `Arc<AtomicBool>` checked between steps: a cancelled run returns what it
//!   has recorded, with [`RunStatus::Cancelled`].
//!
//! A run is refused before any FMU is instantiated when it would exceed a limit
//! ([`crate::sink::LimitExceeded`] names the limit and the option that raises it).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use fmi_import::{
    self as loader, Fmu, InstanceError, InstanceOptions, LineHandler, LogLine, Slave, Status,
};

use crate::master::{self, Control, End, Grid, MasterError, Outcome};
use crate::recorder::Num;
use crate::scenario::{Overrides, Scenario, ScenarioError};
use crate::sink::{
    CsvSink, MemorySink, Recording, RunStatus, Sink, SinkError, DEFAULT_MAX_CSV_BYTES,
    DEFAULT_MAX_MEMORY_BYTES,
};
use crate::system::{System, SystemError};

/// Why a run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    System(#[from] SystemError),
    #[error(transparent)]
    Load(#[from] loader::LoadError),
    /// An FMU a system file names cannot be loaded: the file and the instance say which.
    #[error("{file}: fmu {instance}: {source}")]
    LoadOf {
        file: String,
        instance: String,
        #[source]
        source: Box<loader::LoadError>,
    },
    #[error(transparent)]
    Instantiate(#[from] InstanceError),
    #[error(transparent)]
    Master(#[from] MasterError),
    #[error(transparent)]
    Sink(#[from] SinkError),
}

impl RunError {
    /// Further lines for a report of the error: the failing FMU's last log lines, and what
    /// went wrong while the others were terminated and freed.
    pub fn details(&self) -> Vec<String> {
        match self {
            RunError::Master(MasterError::Slave(report)) => {
                let mut lines: Vec<String> =
                    report.log.iter().map(|l| format!("log: {l}")).collect();
                lines.extend(report.cleanup_warnings.iter().cloned());
                lines
            }
            RunError::Instantiate(
                InstanceError::Instantiate { log, .. } | InstanceError::Instantiate3 { log, .. },
            ) => log.iter().map(|l| format!("log: {l}")).collect(),
            _ => Vec::new(),
        }
    }
}

/// The documented limits of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Steps of the run (default 1e9; `--max-steps`).
    pub max_steps: u64,
    /// Estimated bytes of CSV output: rows x (columns + 1) x
    /// [`crate::sink::CSV_BYTES_PER_VALUE`] plus the header (default 10 GiB;
    /// `--max-output-bytes`).
    pub max_csv_bytes: u64,
    /// Bytes of in-memory values: rows x (columns + 1) x 8 (default 2 GiB).
    pub max_memory_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_steps: master::DEFAULT_MAX_STEPS,
            max_csv_bytes: DEFAULT_MAX_CSV_BYTES,
            max_memory_bytes: DEFAULT_MAX_MEMORY_BYTES,
        }
    }
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Record the row after every this many steps (the row at `t_0` and at the end always).
    pub record_every: u64,
    pub limits: Limits,
    /// Set it (from any thread) to stop the run between two steps.
    pub cancel: Option<Arc<AtomicBool>>,
    pub log: LogOptions,
    /// The communication points; default the fixed grid of the system's experiment.
    pub grid: Option<Grid>,
    /// Set the stimuli's values at `t_0` before fmi2EnterInitializationMode too (default
    /// true; [`Control::inputs_before_initialization`]); `simulate` turns it off, as fmpy.
    pub inputs_before_initialization: bool,
    /// Where the instances' log lines go as they arrive (every line, whatever `log.debug`
    /// says); default: stderr ([`instance_options`]).
    pub on_log: Option<LogHandler>,
}

/// A handler of the instances' log lines ([`RunOptions::on_log`]). It is called inside the
/// FMU's call, on the run's thread: it must neither block for long nor call back into a run.
#[derive(Clone)]
pub struct LogHandler(pub LineHandler);

impl std::fmt::Debug for LogHandler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("LogHandler")
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            record_every: 1,
            limits: Limits::default(),
            cancel: None,
            log: LogOptions::default(),
            grid: None,
            inputs_before_initialization: true,
            on_log: None,
        }
    }
}

/// Loaded FMUs by canonical path, each unpacked and loaded once.
#[derive(Default)]
pub struct FmuCache {
    fmus: Mutex<HashMap<PathBuf, Arc<Fmu>>>,
    loads: AtomicUsize,
}

impl FmuCache {
    pub fn new() -> FmuCache {
        FmuCache::default()
    }

    /// The FMU at `path`, loaded on first use.
    pub fn get(&self, path: &Path) -> Result<Arc<Fmu>, loader::LoadError> {
        self.get_as(path, None)
    }

    /// The FMU at `path`, loaded on first use and then named `label` in its messages
    /// ([`loader::LoadOptions::label`]; the path when `None`).
    pub fn get_as(&self, path: &Path, label: Option<&str>) -> Result<Arc<Fmu>, loader::LoadError> {
        let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        // The lock is held while loading, so two threads asking for the same file load it
        // once.
        let mut fmus = self
            .fmus
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(fmu) = fmus.get(&key) {
            return Ok(fmu.clone());
        }
        let options = loader::LoadOptions {
            label: label.map(str::to_owned),
            ..loader::LoadOptions::default()
        };
        let fmu = Arc::new(Fmu::load_with(path, &options)?);
        self.loads.fetch_add(1, Ordering::SeqCst);
        let once = fmu
            .model_description()
            .co_simulation
            .as_ref()
            .is_some_and(|cs| cs.can_be_instantiated_only_once_per_process);
        if !once {
            fmus.insert(key, fmu.clone());
        }
        Ok(fmu)
    }

    /// How many times an FMU was unpacked and loaded.
    pub fn loads(&self) -> usize {
        self.loads.load(Ordering::SeqCst)
    }
}

/// Reads a system file, loads its FMUs through `cache` and resolves it. Returns the system
/// and the warnings of loading and resolution.
pub fn load_system_file(
    path: &Path,
    overrides: &Overrides,
    cache: &FmuCache,
) -> Result<(System, Vec<String>), RunError> {
    resolve_scenario(&Scenario::read(path)?, overrides, cache)
}

/// Loads the FMUs of a parsed system file through `cache` and resolves it.
pub fn resolve_scenario(
    scenario: &Scenario,
    overrides: &Overrides,
    cache: &FmuCache,
) -> Result<(System, Vec<String>), RunError> {
    let mut warnings: Vec<String> = Vec::new();
    let system = resolve_scenario_reporting(scenario, overrides, cache, &mut |fmu: &Fmu| {
        warnings.extend(fmu.warnings().iter().cloned())
    })?;
    Ok((system.0, warnings.into_iter().chain(system.1).collect()))
}

/// [`resolve_scenario`], handing each distinct FMU to `loaded` as soon as it is loaded (so
/// that its warnings can be shown before the rest is read, and also when the rest fails).
/// Returns the system and the warnings of resolution.
pub fn resolve_scenario_reporting(
    scenario: &Scenario,
    overrides: &Overrides,
    cache: &FmuCache,
    loaded: &mut dyn FnMut(&Fmu),
) -> Result<(System, Vec<String>), RunError> {
    let mut fmus: Vec<Arc<Fmu>> = Vec::new();
    for spec in scenario.instances() {
        let fmu = cache.get(&spec.path).map_err(|source| RunError::LoadOf {
            file: scenario.name().to_string(),
            instance: spec.name.clone(),
            source: Box::new(source),
        })?;
        if !fmus.iter().any(|f| f.source() == fmu.source()) {
            loaded(&fmu);
        }
        fmus.push(fmu);
    }
    let descriptions: Vec<crate::scenario::Described<'_>> = fmus
        .iter()
        .map(|f| crate::scenario::Described::of(f))
        .collect();
    let resolved = scenario.resolve(&descriptions, overrides)?;
    Ok((resolved.system, resolved.warnings))
}

/// A resolved system with its FMUs loaded: instantiated afresh for every run.
pub struct Simulation {
    system: System,
    fmus: Vec<Arc<Fmu>>,
}

impl Simulation {
    /// Loads (through `cache`) the FMUs of `system`. The system is validated before each run
    /// ([`master::prepare`]), before any instance is made.
    pub fn new(system: System, cache: &FmuCache) -> Result<Simulation, RunError> {
        let fmus = system
            .fmus
            .iter()
            .map(|p| cache.get(p))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Simulation { system, fmus })
    }

    /// A system over FMUs already loaded, one per [`System::fmus`].
    pub fn with_fmus(system: System, fmus: Vec<Arc<Fmu>>) -> Result<Simulation, RunError> {
        if fmus.len() != system.fmus.len() {
            return Err(SystemError::Invalid(format!(
                "{} loaded FMUs for {} FMU files",
                fmus.len(),
                system.fmus.len()
            ))
            .into());
        }
        Ok(Simulation { system, fmus })
    }

    pub fn system(&self) -> &System {
        &self.system
    }

    /// The loaded FMU of each of [`System::fmus`].
    pub fn fmus(&self) -> &[Arc<Fmu>] {
        &self.fmus
    }

    /// Runs once, sending the rows to `sink` (its `finish` is called whatever the outcome).
    /// A run beyond a limit is refused before any instance is made.
    pub fn run(&self, options: &RunOptions, sink: &mut dyn Sink) -> Result<Outcome, RunError> {
        let grid = match &options.grid {
            Some(g) => g.clone(),
            None => Grid::Fixed {
                step: self.system.experiment.step,
                steps: self.system.experiment.steps().unwrap_or(0),
            },
        };
        let control = Control {
            record_every: options.record_every,
            max_steps: options.limits.max_steps,
            cancel: options.cancel.as_deref(),
            inputs_before_initialization: options.inputs_before_initialization,
        };
        let prepared = master::prepare(&self.system, &grid, control, sink)?;
        let mut instance_options = instance_options(options.log);
        if let Some(LogHandler(handler)) = &options.on_log {
            instance_options.on_line = Some(handler.clone());
        }
        let mut slaves: Vec<Box<dyn Slave>> = Vec::with_capacity(self.system.instances.len());
        for inst in &self.system.instances {
            let slave = self.fmus[inst.fmu].slave(&inst.name, &instance_options)?;
            slaves.push(slave);
        }
        let result = prepared.run(&mut slaves, sink);
        let finished = sink.finish();
        let outcome = result?;
        finished?;
        Ok(outcome)
    }

    /// Runs once into memory. A run that an FMU fails part-way is not an error here: the
    /// recording keeps the rows before the failure and says so ([`RunStatus::Failed`]), as do
    /// an early end and a cancelled run. Errors are what prevents a run from starting.
    pub fn run_in_memory(&self, options: &RunOptions) -> Result<Recording, RunError> {
        let mut sink = MemorySink::new(options.limits.max_memory_bytes);
        match self.run(options, &mut sink) {
            Ok(outcome) => {
                let mut warnings = Vec::new();
                let status = match outcome.end {
                    End::Completed => RunStatus::Completed,
                    End::Discarded(early) => {
                        warnings.push(early_end_warning(&early));
                        RunStatus::Discarded(early)
                    }
                    End::Cancelled { time } => RunStatus::Cancelled { time },
                };
                warnings.extend(outcome.warnings);
                Ok(sink.into_recording(status, warnings))
            }
            Err(RunError::Master(MasterError::Slave(report))) => {
                let warnings = report.cleanup_warnings.clone();
                Ok(sink.into_recording(RunStatus::Failed(report), warnings))
            }
            Err(e) => Err(e),
        }
    }

    /// Runs once into a CSV file.
    pub fn run_to_csv(&self, options: &RunOptions, path: &Path) -> Result<Outcome, RunError> {
        let mut sink = CsvSink::new(path, options.limits.max_csv_bytes);
        self.run(options, &mut sink)
    }
}

/// The warning for a run that an FMU ended early (FMI 2.0: with fmi2Discard and
/// fmi2Terminated).
pub fn early_end_warning(early: &master::EarlyEnd) -> String {
    format!(
        "{}: {}DoStep from t = {} returned {}; the simulation ended at its last successful \
         time t = {}",
        early.slave,
        early.fmi.prefix(),
        Num(early.step_start),
        early.fmi.termination(),
        Num(early.time)
    )
}

/// Logging of the FMU instances.
#[derive(Debug, Clone, Copy, Default)]
pub struct LogOptions {
    /// fmi2Instantiate(loggingOn = true) and every log line echoed to stderr; otherwise only
    /// lines with status fmi2Warning or worse are echoed.
    pub debug: bool,
}

/// The instance options for `log`: keep 32 lines, echo to stderr.
pub fn instance_options(log: LogOptions) -> InstanceOptions {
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
