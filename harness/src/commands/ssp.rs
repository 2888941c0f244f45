//! `harness run` of an SSP (an `.ssp` archive, an `.ssd`, or a directory holding a
//! `SystemStructure.ssd`), and `harness export-ssp`.

#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};

use cosim::runtime::{self, FmuCache, Simulation};
use cosim::scenario::{Overrides, Scenario};
use cosim::ssp_front::{self, ExportOptions, SspOptions};

use super::{refuse_overwriting_inputs, report, AppError, Report, RunOptions};

/// `harness run` of an SSP: resolves it ([`ssp_front::load`]), then runs it into a CSV file.
/// With `options.verbose`, the report's notes list what the reader ignored.
pub fn run_ssp(path: &Path, options: &RunOptions) -> Result<Report, AppError> {
    let cache = FmuCache::new();
    let input = ssp_front::load(
        path,
        &SspOptions {
            overrides: options.overrides.clone(),
            parameter_set: options.parameter_set.clone(),
        },
        &cache,
    )?;
    // Load-time warnings are printed as they arise, before the run (which may fail).
    let mut warnings = Vec::new();
    for w in &input.warnings {
        options.warn.emit(&mut warnings, w.clone());
    }
    let output = options
        .output
        .clone()
        .unwrap_or_else(|| default_output(path));
    // The files read include `path` itself: the archive, or the SSD.
    let mut inputs: Vec<(&str, &Path)> = files_read(&input.loaded).collect();
    inputs.extend(input.system.fmus.iter().map(|f| ("FMU", f.as_path())));
    refuse_overwriting_inputs(&output, &inputs)?;
    let simulation = Simulation::new(input.system.clone(), &cache)?;
    let run_options = runtime::RunOptions {
        record_every: options.record_every,
        limits: options.limits,
        log: options.log,
        cancel: options.cancel.clone(),
        inputs_before_initialization: true,
        ..runtime::RunOptions::default()
    };
    let outcome = simulation.run_to_csv(&run_options, &output)?;
    let mut report = report(output, outcome, warnings);
    if options.verbose {
        report.notes = input.ignored.clone();
    }
    // The FMUs unpacked from an archive are removed only now.
    drop(input);
    Ok(report)
}

/// The files on disk the reader read, each with what it is: the archive (the system file), or
/// the SSD and then the `.ssv`s of its bindings.
fn files_read(loaded: &::ssp::Loaded) -> impl Iterator<Item = (&'static str, &Path)> {
    let first = match loaded.origin {
        ::ssp::Origin::Archive { .. } => "system file",
        ::ssp::Origin::File(_) => "SSD",
    };
    loaded
        .files
        .iter()
        .enumerate()
        .map(move |(i, f)| (if i == 0 { first } else { "SSV" }, f.as_path()))
}

/// `<stem>.csv` in the current directory (a directory's name for a directory).
fn default_output(path: &Path) -> PathBuf {
    let stem = if path.is_dir() {
        std::fs::canonicalize(path)
            .ok()
            .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
    } else {
        path.file_stem().map(|s| s.to_string_lossy().into_owned())
    };
    PathBuf::from(format!("{}.csv", stem.unwrap_or_else(|| "results".into())))
}

/// Options of `harness export-ssp`.
#[derive(Debug, Clone, Default)]
pub struct ExportSspOptions {
    /// `--set`, `--stop-time`, `--step`, `--algorithm` applied before the export.
    pub overrides: Overrides,
    /// `--drop-stimuli`: drop the stimuli instead of refusing them.
    pub drop_stimuli: bool,
    /// `--name`: the SSD's, the system's and every parameter set's name (default: the
    /// system file's stem).
    pub name: Option<String>,
}

/// What `export-ssp` did.
#[derive(Debug, Clone)]
pub struct ExportReport {
    pub output: PathBuf,
    pub components: usize,
    pub connections: usize,
    pub warnings: Vec<String>,
}

/// `harness export-ssp`: resolves a system file and writes it as an `.ssp` archive.
pub fn export_ssp(
    scenario: &Path,
    out: &Path,
    options: &ExportSspOptions,
) -> Result<ExportReport, AppError> {
    let parsed = Scenario::read(scenario)?;
    let name = options.name.clone().unwrap_or_else(|| {
        scenario
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "system".into())
    });
    let (exported, warnings) = ssp_front::export_scenario(
        &parsed,
        &options.overrides,
        &ExportOptions {
            drop_stimuli: options.drop_stimuli,
            name,
            ..ExportOptions::default()
        },
        out,
    )?;
    Ok(ExportReport {
        output: out.to_path_buf(),
        components: exported.ssd.system.components.len(),
        connections: exported.ssd.system.connections.len(),
        warnings,
    })
}
