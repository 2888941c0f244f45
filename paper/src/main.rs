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
    /// Rewrite the block between `<!-- paper:begin -->` and `<!-- paper:end -->` of this
    /// documentation page from the results, and copy compliance.svg, which it shows, into the
    /// page's directory.
    #[arg(long)]
    page: Option<PathBuf>,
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
            if let Some(page) = &cli.page {
                if let Err(e) = write_page(&config, &results, page, &cli.out) {
                    eprintln!("paper: error: {e}");
                    return ExitCode::FAILURE;
                }
                println!("rewrote the generated block of {}", page.display());
            }
            let failed = paper::checks::failed(&results.checks);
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

fn write_page(
    config: &paper::Config,
    results: &paper::Results,
    page: &std::path::Path,
    out: &std::path::Path,
) -> Result<(), paper::PaperError> {
    let io = |p: &std::path::Path| {
        let p = p.to_path_buf();
        move |source| paper::PaperError::Io { path: p, source }
    };
    let text = std::fs::read_to_string(page).map_err(io(page))?;
    let block = paper::readme::block(config, results)?;
    let new = paper::readme::rewrite(&text, &block)?;
    if new != text {
        std::fs::write(page, new).map_err(io(page))?;
    }
    if config.plots {
        let to = page
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join("compliance.svg");
        std::fs::copy(out.join("compliance.svg"), &to).map_err(io(&to))?;
    }
    Ok(())
}
