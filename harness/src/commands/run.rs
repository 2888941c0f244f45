//! `harness run`: a system file, or an SSP ([`super::ssp::run_ssp`]).

#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use cosim::runtime::{self, FmuCache, Limits, LogOptions, Simulation};
use cosim::scenario::{Overrides, Scenario};
use cosim::signal::Signal;

use super::{refuse_overwriting_inputs, report, AppError, Report, Warn};

/// Options of `harness run`.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub overrides: Overrides,
    /// Default: `<system file stem>.csv` in the current directory.
    pub output: Option<PathBuf>,
    pub log: LogOptions,
    /// Record every N-th step (`--record-every`, default 1).
    pub record_every: u64,
    pub limits: Limits,
    /// `--parameter-set NAME` (SSP input only): apply only the parameter sets of that name.
    pub parameter_set: Option<String>,
    /// Where warnings go as they arise (default: into the report).
    pub warn: Warn,
    /// `--verbose`: list every alias of an FMU, not only their count, and what the SSP reader
    /// ignored.
    pub verbose: bool,
    /// Set it to stop the run between two steps ([`Report::cancelled_at`]).
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            overrides: Overrides::default(),
            output: None,
            log: LogOptions::default(),
            record_every: 1,
            limits: Limits::default(),
            parameter_set: None,
            warn: Warn::default(),
            verbose: false,
            cancel: None,
        }
    }
}

/// `harness run`: resolves the file, then runs it into a CSV file. An `.ssp`, an `.ssd` or a
/// directory is SSP input ([`super::run_ssp`]).
pub fn run(path: &Path, options: &RunOptions) -> Result<Report, AppError> {
    if cosim::ssp_front::is_ssp_input(path) {
        return super::ssp::run_ssp(path, options);
    }
    if options.parameter_set.is_some() {
        return Err(AppError::Usage(format!(
            "{}: --parameter-set applies to SSP input (.ssp, .ssd or a directory)",
            path.display()
        )));
    }
    let cache = FmuCache::new();
    let mut warnings = Vec::new();
    let scenario = Scenario::read(path)?;
    let (system, resolution) =
        runtime::resolve_scenario_reporting(&scenario, &options.overrides, &cache, &mut |fmu| {
            options.warn.fmu(&mut warnings, fmu, options.verbose)
        })?;
    for w in resolution {
        options.warn.emit(&mut warnings, w);
    }
    let output = options.output.clone().unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "results".into());
        PathBuf::from(format!("{stem}.csv"))
    });
    let mut inputs: Vec<(&str, &Path)> = vec![("system file", path)];
    inputs.extend(system.fmus.iter().map(|f| ("FMU", f.as_path())));
    inputs.extend(system.stimuli.iter().filter_map(|s| match &s.signal {
        Signal::Table(table) => Some(("table", table.file.as_path())),
        _ => None,
    }));
    refuse_overwriting_inputs(&output, &inputs)?;
    let simulation = Simulation::new(system, &cache)?;
    let run_options = runtime::RunOptions {
        record_every: options.record_every,
        limits: options.limits,
        log: options.log,
        cancel: options.cancel.clone(),
        inputs_before_initialization: true,
        ..runtime::RunOptions::default()
    };
    let outcome = simulation.run_to_csv(&run_options, &output)?;
    Ok(report(output, outcome, warnings))
}
