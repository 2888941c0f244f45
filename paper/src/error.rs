//! The one error type of the pipeline. Each variant names the thing at fault (the run, the
//! file, the column, the analysis) so that a failed `cargo xtask paper` says what to look at.

use std::path::PathBuf;

use fsic::analysis::AnalysisError;

/// Why the pipeline stopped.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    /// A packaged FMU is not where it was looked for.
    #[error("{path} is missing: run `cargo xtask package` first (or pass --fmu-dir)")]
    MissingFmu {
        /// The path looked at.
        path: PathBuf,
    },
    /// A packaged FMU was built from other maths than those this binary was built against.
    #[error(
        "{path} was built from maths build {found}, but this paper binary was built against \
         build {expected}: run `cargo xtask paper` (it packages the FMUs from the same source \
         first)"
    )]
    BuildMismatch {
        /// The FMU.
        path: PathBuf,
        /// The build id in its generationTool ("none" when it has none).
        found: String,
        /// The build id of the maths crate's sources this binary was built against.
        expected: String,
    },
    /// The harness refused or failed a run that had to succeed.
    #[error("co-simulation {case}: {source}{}", details_text(.details))]
    Harness {
        /// The run's name.
        case: String,
        /// The harness error (boxed: it is large, and rare).
        #[source]
        source: Box<cosim::runtime::RunError>,
        /// The failing FMU's last log lines.
        details: Vec<String>,
    },
    /// A scenario could not be written as TOML.
    #[error("co-simulation {case}: cannot write its scenario: {message}")]
    Scenario {
        /// The run's name.
        case: String,
        /// What the serialiser said.
        message: String,
    },
    /// A file could not be read, written or created.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A CSV file could not be read or written.
    #[error("{path}: {source}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: csv::Error,
    },
    /// A result file lacks a column the analysis needs, or holds a value that is not a number.
    #[error("{path}: {message}")]
    ResultFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A co-simulated signal cannot be fitted (too short, or singular).
    #[error("co-simulation {case}: sine fit of {signal}: {message}")]
    Fit {
        /// The run's name.
        case: String,
        /// Which signal.
        signal: String,
        /// Why.
        message: String,
    },
    /// An analytic computation failed.
    #[error("analysis of {what}: {source}")]
    Analysis {
        /// What was being computed.
        what: String,
        /// The cause.
        #[source]
        source: AnalysisError,
    },
    /// A plot could not be drawn.
    #[error("plot {path}: {message}")]
    Plot {
        /// The SVG file.
        path: PathBuf,
        /// What the plotting library said.
        message: String,
    },
    /// The configuration asks for something the pipeline cannot do.
    #[error("configuration: {0}")]
    Config(String),
}

fn details_text(details: &[String]) -> String {
    if details.is_empty() {
        String::new()
    } else {
        format!(" ({})", details.join("; "))
    }
}

impl PaperError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        PaperError::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn csv(path: impl Into<PathBuf>, source: csv::Error) -> Self {
        PaperError::Csv {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn analysis(what: impl Into<String>, source: AnalysisError) -> Self {
        PaperError::Analysis {
            what: what.into(),
            source,
        }
    }
}
