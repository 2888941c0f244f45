//! The `harness` command line: parses arguments, calls [`harness::app`], prints warnings and
//! the one-line cause of a failure on stderr, and maps errors to exit codes
//! ([`harness::app::exit`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use harness::app::{self, LogOptions, RunOptions, SimulateOptions};
use harness::scenario::{Algorithm, Overrides};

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
        } => {
            let options = RunOptions {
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
        } => {
            let options = SimulateOptions {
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
                    report.end_time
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
