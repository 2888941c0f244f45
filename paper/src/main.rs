//! `paper`: runs the paper's analysis and experiments on the packaged FMUs and writes the
//! report, tables and figures. `cargo xtask paper` packages the FMUs and then runs this.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;

#[derive(Parser)]
#[command(
    name = "paper",
    about = "Reproduce the FSIC paper's analysis and experiments with the packaged FMUs"
)]
struct Cli {
    /// Directory holding fsic_controller.fmu and joint_plant.fmu.
    #[arg(long, default_value = "target/fmu")]
    fmu_dir: PathBuf,
    /// Output directory (created).
    #[arg(long, default_value = "results/paper")]
    out: PathBuf,
    /// Co-simulations run in parallel.
    #[arg(long, default_value_t = 2)]
    workers: usize,
    /// Also write the CSV result of every run under <out>/runs/ (about 200 MB; each run is
    /// made a second time into its file).
    #[arg(long)]
    keep_runs: bool,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let config = paper::Config {
        workers: cli.workers,
        keep_runs: cli.keep_runs,
        progress: !cli.quiet,
        ..paper::Config::paper()
    };
    let start = Instant::now();
    match paper::run(&config, &cli.fmu_dir, &cli.out) {
        Ok(results) => {
            println!("{}", paper::report::summary(&results));
            println!(
                "wrote {} files to {} in {:.1} s",
                results.files.len(),
                cli.out.display(),
                start.elapsed().as_secs_f64()
            );
            let failed = paper::findings::failed(&results.checks);
            if failed.is_empty() {
                ExitCode::SUCCESS
            } else {
                eprintln!("paper: {} check(s) failed:", failed.len());
                for name in failed {
                    eprintln!("  - {name}");
                }
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("paper: error: {e}");
            ExitCode::FAILURE
        }
    }
}
