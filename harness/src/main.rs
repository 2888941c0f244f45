//! The `harness` command line: parses arguments, calls [`commands`], prints warnings on
//! stderr as they arise, ends a failure's stderr with a block that begins with `error:`, and
//! maps errors to exit codes ([`commands::exit`]; 128 + the signal's number after SIGINT or
//! SIGTERM, see [`interrupt`]).

mod commands;
mod interrupt;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use commands::{LogOptions, RunOptions, SimulateOptions, Warn};
use cosim::runtime::Limits;
use cosim::scenario::Overrides;
use cosim::system::Algorithm;

#[derive(Parser)]
#[command(name = "harness", version, about = "FMI 2.0 co-simulation master")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    GaussSeidel,
    Jacobi,
}

/// The limits of a run, refused before it starts when it would exceed one.
#[derive(clap::Args)]
struct LimitArgs {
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
enum Command {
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let cancel = Arc::new(AtomicBool::new(false));
    if let Err(e) = interrupt::install(cancel.clone())
        .context("cannot install the handlers of SIGINT and SIGTERM")
    {
        eprintln!("error: {e:#}");
        return ExitCode::FAILURE;
    }
    let warn = Warn::to(|w| eprintln!("warning: {w}"));
    let result = match cli.command {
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
                    sets,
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
                    sets,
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
                input_file,
                start_values,
                start_time,
                stop_time,
                step,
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
    };
    match result {
        Ok(report) => {
            if let Some(report) = report {
                for n in &report.notes {
                    eprintln!("{n}");
                }
                for w in &report.warnings {
                    eprintln!("warning: {w}");
                }
                if let Some(time) = report.cancelled_at {
                    let (number, name) = interrupt::received().unwrap_or((2, "SIGINT"));
                    eprintln!(
                        "interrupted by {name} at t = {}: wrote {}: {} complete rows up to t = {}",
                        cosim::recorder::Num(time),
                        report.output.display(),
                        report.rows,
                        cosim::recorder::Num(report.end_time)
                    );
                    return ExitCode::from(128 + number as u8);
                }
                eprintln!(
                    "wrote {}: {} rows up to t = {}",
                    report.output.display(),
                    report.rows,
                    cosim::recorder::Num(report.end_time)
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            for line in e.details() {
                eprintln!("  {line}");
            }
            ExitCode::from(e.exit_code())
        }
    }
}
