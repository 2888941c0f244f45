//! The `harness` command line: parses arguments, calls [`harness::app`], prints warnings and
//! the one-line cause of a failure on stderr, and maps errors to exit codes
//! ([`harness::app::exit`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use harness::app::{self, LogOptions, RunOptions, SimulateOptions};
use harness::runtime::Limits;
use harness::scenario::Overrides;
use harness::system::Algorithm;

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
    #[arg(long, default_value_t = harness::master::DEFAULT_MAX_STEPS)]
    max_steps: u64,
    /// Refuse a run whose CSV output could exceed this many bytes (estimated from rows x
    /// columns x 25 bytes, the longest text of one value).
    #[arg(long, default_value_t = harness::sink::DEFAULT_MAX_CSV_BYTES)]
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
    /// Show an FMU's model, capabilities and variables.
    Info { fmu: PathBuf },
    /// Run a scenario file.
    Run {
        scenario: PathBuf,
        /// Set a variable: instance.variable=value (Enumerations by item name or integer).
        #[arg(long = "set", value_name = "INSTANCE.VARIABLE=VALUE")]
        sets: Vec<String>,
        #[arg(long)]
        stop_time: Option<f64>,
        /// Communication step H.
        #[arg(long)]
        step: Option<f64>,
        #[arg(long, value_enum)]
        algorithm: Option<AlgorithmArg>,
        /// Results CSV (default: <scenario stem>.csv).
        #[arg(long)]
        output: Option<PathBuf>,
        /// Turn the FMUs' debug logging on and echo every log line.
        #[arg(long)]
        debug_logging: bool,
        /// Record every N-th step (the first and the last row always).
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        record_every: u64,
        #[command(flatten)]
        limits: LimitArgs,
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
        #[arg(long)]
        start_time: Option<f64>,
        #[arg(long)]
        stop_time: Option<f64>,
        /// Communication step (fmpy's --output-interval).
        #[arg(long)]
        step: Option<f64>,
        /// Results CSV (default: <fmu stem>_out.csv).
        #[arg(long)]
        output: Option<PathBuf>,
        #[arg(long)]
        debug_logging: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { fmu } => app::info(&fmu).map(|text| {
            print!("{text}");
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
            record_every,
            limits,
        } => {
            let options = RunOptions {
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
            };
            app::run(&scenario, &options).map(Some)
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
            };
            app::simulate(&fmu, &options).map(Some)
        }
    };
    match result {
        Ok(report) => {
            if let Some(report) = report {
                for w in &report.warnings {
                    eprintln!("warning: {w}");
                }
                eprintln!(
                    "wrote {}: {} rows up to t = {}",
                    report.output.display(),
                    report.rows,
                    harness::recorder::Num(report.end_time)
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
