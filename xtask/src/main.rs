//! Build automation for the workspace, run as `cargo xtask <command>` (the alias is in
//! `.cargo/config.toml`), so that a fresh machine needs nothing but the Rust toolchain and
//! python3:
//!
//! - `package`: build every FMU crate (a workspace member with a `cdylib` target) in release
//!   mode and write `target/fmu/<modelIdentifier>.fmu` (FMI 2.0) and
//!   `target/fmu/fmi3/<modelIdentifier>.fmu` (FMI 3.0), both around the same library. The
//!   modelDescription.xml and the documentation are read out of the freshly built library
//!   itself (its exported `fmi2rs_model_description` / `fmi2rs_documentation` and their
//!   `fmi3rs_` twins), so XML and binary cannot drift; the XML is checked before it is zipped. Then `target/fmu/fsic_joint.ssp`: the closed
//!   loop of the two FMUs as an SSP 1.0 archive, one SSD per controller mode and plant model
//!   (see `ssp_export`).
//! - `test`: `package`, then every test: `cargo test --workspace`, then the Python tests
//!   (fmpy, libcosim, ecos, PythonFMU) in a virtual environment `.venv/` inside the repository,
//!   created with the pinned versions of `tests/python/requirements.txt` and
//!   `python/requirements.txt` when missing or when the pins changed; then the Python package
//!   `fsic_cosim` (python/) is built with maturin into that environment, and its tests and
//!   mypy's stubtest run; then the code blocks of the README and of docs/ (tests/docs); last,
//!   `pip install ./python` into a fresh environment, whose wheel carries the FMUs, and the
//!   package's example on them. The time of each phase is printed at the end.
//! - `bench-python`: `package`, the environment and the package as for `test`, then the
//!   parallel-efficiency benchmark of sweeps on Dask (`python -m fsic_cosim.bench`).
//! - `paper`: `package`, then the `paper` binary in release mode on the packaged FMUs: the
//!   paper's analysis and co-simulated experiments, written to `results/paper/`; it rewrites
//!   the generated block of `docs/paper.md` (and `docs/compliance.svg`) and fails when one of the
//!   paper's checks fails.
//! - `python-data`: `package`, then the FMUs copied into `python/fsic_cosim/fmus/` for the
//!   wheel (run by the package's build backend, `python/build_backend/`).
//! - `scenarios`: writes the committed `scenarios/*.toml` from the crate `closed_loop`.
//! - `bench`: `package`, then the cost of one step of the closed loop in the harness, the
//!   maths in process, a native C loop over the FMU binaries, fmpy, libcosim and ecos: one
//!   table, also written as CSV (see `bench`).
//! - `study montecarlo|tuning [ARGS]`: `package`, the environment and the package as for
//!   `test`, then `python -m fsic_cosim.studies montecarlo|tuning ARGS` on the packaged FMUs
//!   (output in `target/studies/` unless `--out` says otherwise).

mod bench;
mod package;
mod python;
mod ssp_export;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "xtask", about = "Build, package and test the FSIC FMUs")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Build the FMU cdylibs in release mode and write target/fmu/<modelIdentifier>.fmu,
    /// target/fmu/fmi3/<modelIdentifier>.fmu and target/fmu/fsic_joint.ssp.
    Package,
    /// Package the FMUs, then run every test: cargo tests, then the Python tests with fmpy.
    Test {
        /// Extra arguments passed to pytest (for example `-k simulate`).
        #[arg(last = true)]
        pytest_args: Vec<String>,
    },
    /// Package the FMUs, build the Python package, then measure the parallel efficiency of a
    /// 200-case sweep on Dask with 1 and 2 workers.
    BenchPython {
        /// Extra arguments passed to `python -m fsic_cosim.bench` (for example `--cases 50`).
        #[arg(last = true)]
        bench_args: Vec<String>,
    },
    /// Package the FMUs, build the Python package, then run a study beyond the paper:
    /// `cargo xtask study montecarlo --cases 20`, `cargo xtask study tuning --grid 3`.
    Study {
        /// `montecarlo` or `tuning`, then the arguments of `python -m fsic_cosim.studies`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, required = true)]
        study_args: Vec<String>,
    },
    /// Package the FMUs, then run the paper's analysis and experiments into results/paper/.
    Paper {
        /// Extra arguments passed to the paper binary (for example `--keep-runs`).
        #[arg(last = true)]
        paper_args: Vec<String>,
    },
    /// Write the committed scenario files scenarios/*.toml from the crate closed_loop.
    Scenarios,
    /// Package the FMUs and copy them into python/fsic_cosim/fmus/, for the wheel (the
    /// package's build backend calls it).
    PythonData,
    /// Package the FMUs, then measure the cost of one step in every engine: a table on
    /// stdout, written as CSV to target/bench/bench.csv.
    Bench(bench::BenchArgs),
    /// One timed run of `bench` (in a child process of its own).
    #[command(hide = true)]
    BenchChild {
        key: String,
        model: i32,
        steps: u64,
        csv: PathBuf,
    },
}

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives inside the workspace")
        .to_path_buf()
}

/// Run a command, failing with its command line when it does not succeed.
pub fn run(cmd: &mut Command) -> Result<()> {
    let line = format!("{cmd:?}");
    eprintln!("xtask: {line}");
    let status = cmd
        .status()
        .with_context(|| format!("cannot start {line}"))?;
    if !status.success() {
        bail!("{line} failed with {status}");
    }
    Ok(())
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(workspace_root());
    c
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Cmd::Package => package::package_all().map(|fmus| {
            for f in fmus {
                println!("{}", f.display());
            }
        }),
        Cmd::Test { pytest_args } => test(&pytest_args),
        Cmd::BenchPython { bench_args } => bench_python(&bench_args),
        Cmd::Study { study_args } => study(&study_args),
        Cmd::Paper { paper_args } => paper(&paper_args),
        Cmd::Scenarios => scenarios(),
        Cmd::PythonData => python_data().map(|dir| println!("{}", dir.display())),
        Cmd::Bench(args) => bench::bench(&args),
        Cmd::BenchChild {
            key,
            model,
            steps,
            csv,
        } => bench::child(&key, model, steps, &csv),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Times the phases of a command and prints them.
struct Phases(Vec<(&'static str, f64)>);

impl Phases {
    fn time<T>(&mut self, name: &'static str, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let start = Instant::now();
        let result = f();
        let seconds = start.elapsed().as_secs_f64();
        eprintln!("xtask: phase {name}: {seconds:.1} s");
        self.0.push((name, seconds));
        result
    }

    fn print(&self) {
        eprintln!("xtask: phases:");
        for (name, seconds) in &self.0 {
            eprintln!("xtask:   {name:<28} {seconds:>7.1} s");
        }
        let total: f64 = self.0.iter().map(|(_, s)| s).sum();
        eprintln!("xtask:   {:<28} {total:>7.1} s", "total");
    }
}

/// The cargo target directory the FMUs were built in (`target/`, the parent of `target/fmu`),
/// where the Python package is built too.
fn python_target(fmu_dir: &Path) -> Result<PathBuf> {
    Ok(fmu_dir
        .parent()
        .context("the FMU directory has no parent")?
        .to_path_buf())
}

fn test(pytest_args: &[String]) -> Result<()> {
    let mut phases = Phases(Vec::new());
    let result = test_phases(pytest_args, &mut phases);
    phases.print();
    result
}

fn test_phases(pytest_args: &[String], phases: &mut Phases) -> Result<()> {
    let fmus = phases.time("package", package::package_all)?;
    let fmu_dir = fmus
        .first()
        .and_then(|p| p.parent())
        .context("no FMU was packaged")?;
    // The Rust integration tests drive fmpy and PythonFMU too, so the environment comes first.
    let python = phases.time("python environment", python::ensure_venv)?;
    phases.time("cargo test", || {
        run(cargo()
            .args(["test", "--workspace", "--release"])
            .env("FSIC_FMU_DIR", fmu_dir)
            .env("FSIC_PYTHON", &python))
    })?;
    // `cargo test --workspace --release` has built the harness binary for its own CLI tests.
    let harness = fmu_dir
        .parent()
        .context("the FMU directory has no parent")?
        .join("release")
        .join("harness");
    phases.time("pytest tests/python", || {
        python::run_pytest(&python, fmu_dir, &harness, pytest_args)
    })?;
    let target = python_target(fmu_dir)?;
    phases.time("build fsic_cosim (maturin)", || {
        python::stage_fmus(&fmus, fmu_dir)?;
        python::build_package(&python, &target)
    })?;
    phases.time("pytest python/tests", || {
        python::run_package_tests(&python, fmu_dir, pytest_args)
    })?;
    phases.time("stubtest", || python::run_stubtest(&python))?;
    phases.time("pytest tests/docs", || {
        python::run_docs_tests(&python, fmu_dir, &harness, pytest_args)
    })?;
    phases.time("pip install ./python (fresh venv)", || {
        python::test_wheel(fmu_dir, &python_target(fmu_dir)?)
    })
}

/// `cargo xtask package`: the files written, and the directory of the FMI 2.0 FMUs.
fn packaged() -> Result<(Vec<PathBuf>, PathBuf)> {
    let fmus = package::package_all()?;
    let fmu_dir = fmus
        .first()
        .and_then(|p| p.parent())
        .context("no FMU was packaged")?
        .to_path_buf();
    Ok((fmus, fmu_dir))
}

fn python_data() -> Result<PathBuf> {
    let (fmus, fmu_dir) = packaged()?;
    python::stage_fmus(&fmus, &fmu_dir)
}

fn scenarios() -> Result<()> {
    for name in closed_loop::SCENARIOS {
        let path = workspace_root()
            .join("scenarios")
            .join(format!("{name}.toml"));
        let text = closed_loop::scenario_file(name).context("a scenario of SCENARIOS")?;
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
        println!("{}", path.display());
    }
    Ok(())
}

fn bench_python(bench_args: &[String]) -> Result<()> {
    let (fmus, fmu_dir) = packaged()?;
    let fmu_dir = fmu_dir.as_path();
    let python = python::ensure_venv()?;
    python::stage_fmus(&fmus, fmu_dir)?;
    python::build_package(&python, &python_target(fmu_dir)?)?;
    python::run_bench(&python, bench_args)
}

fn study(study_args: &[String]) -> Result<()> {
    let (fmus, fmu_dir) = packaged()?;
    let fmu_dir = fmu_dir.as_path();
    let python = python::ensure_venv()?;
    python::stage_fmus(&fmus, fmu_dir)?;
    python::build_package(&python, &python_target(fmu_dir)?)?;
    python::run_study(&python, fmu_dir, study_args)
}

fn paper(paper_args: &[String]) -> Result<()> {
    let (_, fmu_dir) = packaged()?;
    let fmu_dir = fmu_dir.as_path();
    // The paper binary gets a target directory of its own: its dependencies enable other
    // features of crates the FMUs share (num-traits' `default`, through plotters), so building
    // it where the FMUs are built would rebuild the controller crate on every alternation
    // between `package` and `paper`.
    let target = fmu_dir
        .parent()
        .context("the FMU directory has no parent")?
        .join("paper");
    let out = workspace_root().join("results").join("paper");
    run(cargo()
        .args(["run", "--release", "--package", "paper", "--target-dir"])
        .arg(&target)
        .arg("--")
        .arg("--fmu-dir")
        .arg(fmu_dir)
        .arg("--out")
        .arg(&out)
        .arg("--page")
        .arg(workspace_root().join("docs").join("paper.md"))
        .args(paper_args))
}
