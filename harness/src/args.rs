//! The command line's arguments (clap) and their translation into the options of the
//! commands: every option's name, default and help text is here, and nothing else.

#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use clap::{Parser, Subcommand, ValueEnum};
use cosim::runtime::Limits;
use cosim::scenario::{Overrides, Set};
use cosim::system::Algorithm;

use crate::commands::{self, AppError, LogOptions, Report, RunOptions, SimulateOptions, Warn};

#[derive(Parser)]
#[command(name = "harness", version, about = "FMI 2.0 co-simulation master")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum AlgorithmArg {
    GaussSeidel,
    Jacobi,
}

/// The limits of a run, refused before it starts when it would exceed one.
#[derive(clap::Args)]
pub struct LimitArgs {
    /// Refuse a run of more steps.
    #[arg(long, default_value_t = cosim::master::DEFAULT_MAX_STEPS)]
    max_steps: u64,
    /// Refuse a run whose CSV output could exceed this many bytes (estimated from rows x
    /// columns x 25 bytes, the longest text of one value).
    #[arg(long, default_value_t = cosim::sink::DEFAULT_MAX_CSV_BYTES)]
    max_output_bytes: u64,
}

impl LimitArgs {
    fn limits(&self) -> Limits {
        Limits {
            max_steps: self.max_steps,
            max_csv_bytes: self.max_output_bytes,
            ..Limits::default()
        }
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Show an FMU's model, capabilities and variables (warnings go to stderr; exit 0 also for
    /// a model-exchange FMU, which is said to be one).
    Info { fmu: PathBuf },
    /// Run a scenario file, or an SSP: an .ssp archive, a .ssd, or a directory holding a
    /// SystemStructure.ssd.
    Run {
        scenario: PathBuf,
        /// Set a variable: instance.variable=value (Enumerations by item name or integer).
        #[arg(long = "set", value_name = "INSTANCE.VARIABLE=VALUE")]
        sets: Vec<String>,
        #[arg(long, allow_negative_numbers = true)]
        stop_time: Option<f64>,
        /// Communication step H.
        #[arg(long, allow_negative_numbers = true)]
        step: Option<f64>,
        #[arg(long, value_enum)]
        algorithm: Option<AlgorithmArg>,
        /// Results CSV (default: <scenario stem>.csv).
        #[arg(long)]
        output: Option<PathBuf>,
        /// Turn the FMUs' debug logging on and echo every log line.
        #[arg(long)]
        debug_logging: bool,
        /// List every alias of an FMU, not only their count; for SSP input, also what the reader
        /// ignored (annotations of other tools, geometry, units that need no conversion).
        #[arg(long)]
        verbose: bool,
        /// Record every N-th step (the first and the last row always).
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        record_every: u64,
        /// SSP input: apply only the parameter sets of this name.
        #[arg(long, value_name = "NAME")]
        parameter_set: Option<String>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Convert a scenario file to an SSP 1.0 archive.
    ExportSsp {
        scenario: PathBuf,
        /// The .ssp archive to write.
        output: PathBuf,
        /// Drop the stimuli (SSP holds none) instead of refusing them.
        #[arg(long)]
        drop_stimuli: bool,
        /// The name of the SSD, its system and its parameter sets (default: the scenario
        /// file's stem).
        #[arg(long)]
        name: Option<String>,
        /// Set a variable before the export: instance.variable=value.
        #[arg(long = "set", value_name = "INSTANCE.VARIABLE=VALUE")]
        sets: Vec<String>,
        #[arg(long)]
        stop_time: Option<f64>,
        #[arg(long)]
        step: Option<f64>,
    },
    /// Simulate one FMU the way `fmpy simulate` does.
    Simulate {
        fmu: PathBuf,
        /// CSV with a "time" column and one column per input.
        #[arg(long)]
        input_file: Option<PathBuf>,
        /// name=value pairs.
        #[arg(long, num_args = 1.., value_name = "NAME=VALUE")]
        start_values: Vec<String>,
        #[arg(long, allow_negative_numbers = true)]
        start_time: Option<f64>,
        #[arg(long, allow_negative_numbers = true)]
        stop_time: Option<f64>,
        /// Communication step (fmpy's --output-interval).
        #[arg(long, allow_negative_numbers = true)]
        step: Option<f64>,
        /// Results CSV (default: <fmu stem>_out.csv).
        #[arg(long)]
        output: Option<PathBuf>,
        #[arg(long)]
        debug_logging: bool,
        /// List every alias of the FMU, not only their count.
        #[arg(long)]
        verbose: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
}

impl Command {
    /// Runs the command: `info` and `export-ssp` print what they made, `run` and `simulate`
    /// return the report of the run for `main` to print. Warnings go to `warn` as they arise;
    /// `cancel` is the flag the signal handlers set.
    pub fn execute(self, cancel: &Arc<AtomicBool>, warn: Warn) -> Result<Option<Report>, AppError> {
        match self {
            Command::Info { fmu } => commands::info(&fmu).map(|info| {
                for w in &info.warnings {
                    eprintln!("warning: {w}");
                }
                print!("{}", info.text);
                None
            }),
            Command::Run {
                scenario,
                sets,
                stop_time,
                step,
                algorithm,
                output,
                debug_logging,
                verbose,
                record_every,
                parameter_set,
                limits,
            } => {
                let options = RunOptions {
                    parameter_set,
                    record_every,
                    limits: limits.limits(),
                    overrides: Overrides {
                        sets: sets.into_iter().map(Set::Text).collect(),
                        stop: stop_time,
                        step,
                        algorithm: algorithm.map(|a| match a {
                            AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
                            AlgorithmArg::Jacobi => Algorithm::Jacobi,
                        }),
                    },
                    output,
                    log: LogOptions {
                        debug: debug_logging,
                    },
                    warn: warn.clone(),
                    verbose,
                    cancel: Some(cancel.clone()),
                };
                commands::run(&scenario, &options).map(Some)
            }
            Command::ExportSsp {
                scenario,
                output,
                drop_stimuli,
                name,
                sets,
                stop_time,
                step,
            } => {
                let options = commands::ExportSspOptions {
                    overrides: Overrides {
                        sets: sets.into_iter().map(Set::Text).collect(),
                        stop: stop_time,
                        step,
                        algorithm: None,
                    },
                    drop_stimuli,
                    name,
                };
                commands::export_ssp(&scenario, &output, &options).map(|r| {
                    for w in &r.warnings {
                        eprintln!("warning: {w}");
                    }
                    eprintln!(
                        "wrote {}: {} components, {} connections",
                        r.output.display(),
                        r.components,
                        r.connections
                    );
                    None
                })
            }
            Command::Simulate {
                fmu,
                input_file,
                start_values,
                start_time,
                stop_time,
                step,
                output,
                debug_logging,
                verbose,
                limits,
            } => {
                let options = SimulateOptions {
                    limits: limits.limits(),
                    run: cosim::simulate::SimulateOptions {
                        input_file,
                        start_values,
                        start_time,
                        stop_time,
                        step,
                    },
                    output,
                    log: LogOptions {
                        debug: debug_logging,
                    },
                    warn,
                    verbose,
                    cancel: Some(cancel.clone()),
                };
                commands::simulate(&fmu, &options).map(Some)
            }
        }
    }
}
