//! The commands of the `harness` binary, each a thin adapter over the engine: `info`
//! ([`info`]), `run` (a system file, [`run()`], or an SSP), `simulate` (one FMU, like
//! `fmpy simulate`, [`simulate()`]) and `export-ssp` (a system file as an `.ssp` archive,
//! [`export_ssp`]).
//!
//! What is the command line's own is here: the options' defaults (the output file's name),
//! the refusal of an output that would overwrite an input, where warnings go as they arise
//! ([`Warn`]), the report of a run, and the classes of failure that become exit codes
//! ([`AppError::exit_code`]). The systems come from the engine's front-ends and run through
//! its in-memory run API into a CSV sink; each error keeps its cause.

#![forbid(unsafe_code)]

mod info;
mod info3;
mod run;
mod simulate;
mod ssp;

use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use cosim::runtime::LogOptions;
pub use info::info;
pub use run::{run, RunOptions};
pub use simulate::{simulate, SimulateOptions};
pub use ssp::{export_ssp, ExportSspOptions};

use cosim::master::{self, MasterError};
use cosim::runtime::RunError;
use cosim::scenario::ScenarioError;
use cosim::signal;
use cosim::simulate::SimulateError;
use cosim::sink::SinkError;
use cosim::ssp_front::{ExportError, ScenarioExportError, SspInputError};
use cosim::system::SystemError;
use fmi_import::{InstanceError, LoadError};

/// Exit codes of the binary.
pub mod exit {
    /// Bad command line, system file, input file or value, or a run beyond a limit (clap
    /// also uses 2).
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
    Signal(#[from] signal::SignalError),
    /// What the engine's run API refused or met: a system, a load, a run.
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    SspInput(#[from] SspInputError),
    #[error(transparent)]
    SspExport(#[from] ExportError),
}

/// The errors the engine's run API wraps, each kept in its [`RunError`] variant.
macro_rules! through_run_error {
    ($($error:ty),*) => {$(
        impl From<$error> for AppError {
            fn from(e: $error) -> Self {
                AppError::Run(e.into())
            }
        }
    )*};
}

through_run_error!(
    ScenarioError,
    SystemError,
    LoadError,
    InstanceError,
    MasterError,
    SinkError
);

impl From<ScenarioExportError> for AppError {
    fn from(e: ScenarioExportError) -> Self {
        match e {
            ScenarioExportError::Run(e) => AppError::Run(e),
            ScenarioExportError::Export(e) => AppError::SspExport(e),
        }
    }
}

impl From<SimulateError> for AppError {
    fn from(e: SimulateError) -> Self {
        match e {
            SimulateError::Usage(message) => AppError::Usage(message),
            SimulateError::Signal(e) => AppError::Signal(e),
        }
    }
}

impl AppError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            AppError::Usage(_) | AppError::Signal(_) => exit::USAGE,
            AppError::Run(RunError::Scenario(_) | RunError::System(_)) => exit::USAGE,
            AppError::Run(
                RunError::Load(_) | RunError::LoadOf { .. } | RunError::Instantiate(_),
            ) => exit::LOAD,
            AppError::SspInput(SspInputError::Load(_)) => exit::LOAD,
            AppError::SspInput(_) => exit::USAGE,
            AppError::SspExport(ExportError::Io { .. }) => exit::OUTPUT,
            AppError::SspExport(ExportError::Ssp(
                ::ssp::SspError::Io { .. } | ::ssp::SspError::Zip { .. },
            )) => exit::OUTPUT,
            AppError::SspExport(_) => exit::USAGE,
            AppError::Run(RunError::Master(
                MasterError::System(_)
                | MasterError::Setup(_)
                | MasterError::AlgebraicLoop { .. }
                | MasterError::Limit(_)
                | MasterError::SinkCheck(_),
            )) => exit::USAGE,
            AppError::Run(RunError::Master(MasterError::Slave(_))) => exit::SIMULATION,
            AppError::Run(RunError::Sink(SinkError::Limit(_))) => exit::USAGE,
            AppError::Run(RunError::Master(MasterError::Sink { .. }) | RunError::Sink(_)) => {
                exit::OUTPUT
            }
        }
    }

    /// Further lines for the report: the failing FMU's last log lines.
    pub fn details(&self) -> Vec<String> {
        match self {
            AppError::Run(e) => e.details(),
            _ => Vec::new(),
        }
    }
}

/// What a successful `run` or `simulate` did.
#[derive(Debug, Clone)]
pub struct Report {
    pub output: PathBuf,
    pub rows: u64,
    /// The time of the last row written.
    pub end_time: f64,
    /// The communication point a cancelled run stopped at (the cancel flag was set).
    pub cancelled_at: Option<f64>,
    /// The warnings not yet handed to the options' [`Warn`] (all of them without one).
    pub warnings: Vec<String>,
    /// What `--verbose` lists (for SSP input, what the reader ignored).
    pub notes: Vec<String>,
}

/// The report of a run written to `output`, with the warnings of its end.
fn report(output: PathBuf, outcome: master::Outcome, mut warnings: Vec<String>) -> Report {
    let mut cancelled_at = None;
    match &outcome.end {
        master::End::Completed => {}
        master::End::Discarded(early) => warnings.push(cosim::runtime::early_end_warning(early)),
        master::End::Cancelled { time } => cancelled_at = Some(*time),
    }
    warnings.extend(outcome.warnings.iter().cloned());
    Report {
        output,
        rows: outcome.rows,
        end_time: outcome.end_time,
        cancelled_at,
        warnings,
        notes: Vec::new(),
    }
}

/// Where the warnings of loading and resolving go as they arise: to a handler (the binary
/// prints them on stderr at once, so that they are not lost when the run then fails or is
/// interrupted), or, without one, into [`Report::warnings`].
#[derive(Clone, Default)]
pub struct Warn(Option<WarningHandler>);

/// What [`Warn::to`] hands each warning to.
pub type WarningHandler = Arc<dyn Fn(&str) + Send + Sync>;

impl Warn {
    /// Hands every warning to `handler` as it arises.
    pub fn to(handler: impl Fn(&str) + Send + Sync + 'static) -> Warn {
        Warn(Some(Arc::new(handler)))
    }

    /// Emits `warning`, or keeps it in `held` without a handler.
    fn emit(&self, held: &mut Vec<String>, warning: String) {
        match &self.0 {
            Some(handler) => handler(&warning),
            None => held.push(warning),
        }
    }

    /// Emits the warnings of a loaded FMU, and with `verbose` one line per alias.
    fn fmu(&self, held: &mut Vec<String>, fmu: &fmi_import::Fmu, verbose: bool) {
        for w in fmu.warnings() {
            self.emit(held, w.clone());
        }
        if verbose {
            for a in fmu.aliases() {
                self.emit(held, a.clone());
            }
        }
    }
}

impl std::fmt::Debug for Warn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Warn(handler)"
        } else {
            "Warn(held)"
        })
    }
}

/// The path `path` names, for comparing two paths: canonical when it exists, else its
/// canonical parent directory joined with its file name.
fn identity(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match (std::fs::canonicalize(parent), path.file_name()) {
        (Ok(dir), Some(name)) => dir.join(name),
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
    }
}

/// Whether `output` names the file `input`: the same canonical path, or the same inode on
/// the same device (a hard link has a path of its own).
fn same_file(output: &Path, input: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    if identity(output) == identity(input) {
        return true;
    }
    match (std::fs::metadata(output), std::fs::metadata(input)) {
        (Ok(o), Ok(i)) => o.dev() == i.dev() && o.ino() == i.ino(),
        _ => false,
    }
}

/// Refuses an output file that is one of the run's inputs (`what`, path), which writing the
/// results would overwrite.
fn refuse_overwriting_inputs(output: &Path, inputs: &[(&str, &Path)]) -> Result<(), AppError> {
    for (what, input) in inputs {
        if same_file(output, input) {
            return Err(AppError::Usage(format!(
                "--output {} is the {what} {}: writing the results would overwrite it; choose \
                 another output file",
                output.display(),
                input.display()
            )));
        }
    }
    Ok(())
}
