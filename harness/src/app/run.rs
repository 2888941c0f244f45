//! `harness run`: a system file.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::runtime::{self, FmuCache, Limits, LogOptions, Simulation};
use crate::scenario::{Overrides, Scenario};
use crate::signal::Signal;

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
    /// Where warnings go as they arise (default: into the report).
    pub warn: Warn,
    /// List every alias of an FMU, not only their count.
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
            warn: Warn::default(),
            verbose: false,
            cancel: None,
        }
    }
}

/// `harness run`: resolves the file, then runs it into a CSV file.
pub fn run(path: &Path, options: &RunOptions) -> Result<Report, AppError> {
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
