//! The Python side of `cargo xtask test`: a virtual environment `.venv/` in the repository
//! with the pinned versions of `tests/python/requirements.txt` and `python/requirements.txt`,
//! the package `fsic_cosim` (python/) built with maturin and installed into it, then pytest on
//! `tests/python` and `python/tests`, and mypy's stubtest on the package's type stubs.
//!
//! The environment is (re)built when it is missing or when a requirements file changed since
//! it was built (their content is stored in `.venv/requirements.installed`), so the pins in the
//! repository are always the versions the tests ran with.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result};

use crate::{run, workspace_root};

/// The virtual environment's interpreter, after creating or updating the environment.
pub fn ensure_venv() -> Result<PathBuf> {
    let root = workspace_root();
    let venv = root.join(".venv");
    let requirements = root.join("tests/python/requirements.txt");
    let package_requirements = root.join("python/requirements.txt");
    let mut wanted = String::new();
    for r in [&requirements, &package_requirements] {
        wanted += &fs::read_to_string(r).with_context(|| format!("cannot read {}", r.display()))?;
    }
    let stamp = venv.join("requirements.installed");
    let python = venv.join("bin/python");
    let current = fs::read_to_string(&stamp).ok();
    if python.exists() && current.as_deref() == Some(wanted.as_str()) {
        return Ok(python);
    }
    if !python.exists() {
        let host = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
        run(Command::new(&host).arg("-m").arg("venv").arg(&venv))
            .context("cannot create the virtual environment (is python3 with venv installed?)")?;
    }
    run(Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "-r",
        ])
        .arg(&requirements)
        .arg("-r")
        .arg(&package_requirements))?;
    fs::write(&stamp, wanted).with_context(|| format!("cannot write {}", stamp.display()))?;
    Ok(python)
}

/// `python -m pytest DIR -q` from the workspace root, without pytest's cache (which would
/// write into the source tree), with `extra` arguments.
fn pytest(python: &Path, dir: &str, extra: &[String]) -> Command {
    let mut cmd = Command::new(python);
    cmd.current_dir(workspace_root())
        .args(["-m", "pytest", dir, "-q", "-p", "no:cacheprovider"])
        .args(extra);
    cmd
}

/// Run the Python tests against the packaged FMUs in `fmu_dir`, with `harness` the release
/// binary of the Rust master (the engine tests compare libcosim and ecos with it).
pub fn run_pytest(python: &Path, fmu_dir: &Path, harness: &Path, extra: &[String]) -> Result<()> {
    let mut cmd = pytest(python, "tests/python", extra);
    cmd.env("FSIC_FMU_DIR", fmu_dir)
        .env("FSIC_PYTHON", python)
        .env("FSIC_HARNESS", harness);
    run(&mut cmd)
}

/// The package's own FMUs: every file `cargo xtask package` wrote (`packaged`, below
/// `fmu_dir`), copied into the git-ignored `python/fsic_cosim/fmus/` with the layout of
/// `fmu_dir` (FMI 3.0 archives in `fmi3/`), where the wheel takes them from
/// (`[tool.maturin] include`) and `fsic_cosim.examples` finds them.
pub fn stage_fmus(packaged: &[PathBuf], fmu_dir: &Path) -> Result<PathBuf> {
    let dest = workspace_root().join("python/fsic_cosim/fmus");
    if dest.exists() {
        fs::remove_dir_all(&dest).with_context(|| format!("cannot remove {}", dest.display()))?;
    }
    for file in packaged {
        let relative = file
            .strip_prefix(fmu_dir)
            .with_context(|| format!("{} is not below {}", file.display(), fmu_dir.display()))?;
        let to = dest.join(relative);
        if let Some(parent) = to.parent() {
            fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        fs::copy(file, &to)
            .with_context(|| format!("cannot copy {} to {}", file.display(), to.display()))?;
    }
    Ok(dest)
}

/// Builds the package `fsic_cosim` (python/) with the pinned maturin in the workspace's target
/// directory `target`, where `cargo test` has built the same crates with the same flags (only
/// pyo3's interpreter configuration and the extension itself are built again, and again by
/// the next `cargo test`: seconds, where a target directory of its own rebuilt every crate),
/// and installs the wheel (written to `target/python/wheels`) into the environment.
pub fn build_package(python: &Path, target: &Path) -> Result<()> {
    let root = workspace_root();
    let wheels = target.join("python").join("wheels");
    let _ = fs::remove_dir_all(&wheels);
    let venv = python
        .parent()
        .and_then(Path::parent)
        .context("the interpreter is not inside a virtual environment")?;
    run(Command::new(python)
        .current_dir(root.join("python"))
        .args([
            "-m",
            "maturin",
            "build",
            "--release",
            "--quiet",
            "--target-dir",
        ])
        .arg(target)
        .arg("--out")
        .arg(&wheels)
        .arg("--interpreter")
        .arg(python)
        .env("VIRTUAL_ENV", venv))?;
    let wheel = fs::read_dir(&wheels)
        .with_context(|| format!("cannot read {}", wheels.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "whl"))
        .context("maturin built no wheel")?;
    run(Command::new(python)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--no-deps",
            "--force-reinstall",
        ])
        .arg(&wheel))
}

/// The package's tests (python/tests) against the packaged FMUs in `fmu_dir`, then mypy's
/// stubtest on the extension module's stubs.
pub fn run_package_tests(python: &Path, fmu_dir: &Path, extra: &[String]) -> Result<()> {
    let mut cmd = pytest(python, "python/tests", extra);
    cmd.env("FSIC_FMU_DIR", fmu_dir)
        .env("FSIC_SCENARIOS", workspace_root().join("scenarios"));
    run(&mut cmd)
}

/// The code blocks of the README and of docs/ (tests/docs), run with the installed package,
/// the packaged FMUs and `harness` on the path.
pub fn run_docs_tests(
    python: &Path,
    fmu_dir: &Path,
    harness: &Path,
    extra: &[String],
) -> Result<()> {
    let mut cmd = pytest(python, "tests/docs", extra);
    cmd.env("FSIC_FMU_DIR", fmu_dir)
        .env("FSIC_HARNESS", harness);
    run(&mut cmd)
}

/// The package as a user installs it: `pip install ./python` into a fresh virtual environment
/// (`target/python/wheel-venv`, made anew), through the package's own build backend, which builds the
/// FMUs the wheel carries; then, away from the sources and without `FSIC_FMU_DIR`, the
/// package's example runs on those FMUs, and each carried file is the one `cargo xtask
/// package` wrote. maturin builds in `target`, the workspace's target directory, where the
/// package was just built; pip may use its cache.
pub fn test_wheel(fmu_dir: &Path, target: &Path) -> Result<()> {
    let root = workspace_root();
    let venv = target.join("python").join("wheel-venv");
    if venv.exists() {
        fs::remove_dir_all(&venv).with_context(|| format!("cannot remove {}", venv.display()))?;
    }
    run(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
    let python = venv.join("bin/python");
    run(Command::new(&python)
        .current_dir(&root)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "./python",
        ])
        .env(
            "MATURIN_PEP517_ARGS",
            format!("--target-dir {}", target.display()),
        )
        .env_remove("FSIC_FMU_DIR"))?;
    // A directory with no `fsic_cosim/` in it, so that the installed package is imported.
    let outside = venv.join("check");
    fs::create_dir_all(&outside).with_context(|| format!("cannot create {}", outside.display()))?;
    let check = r#"
import hashlib, pathlib, sys
import fsic_cosim as fc
r = fc.examples.compliance().run(stop=1.0)
assert len(r.time) == 1001 and r.status == "completed", r
assert pathlib.Path(fc.examples.fmu_dir()) == fc.examples.PACKAGED, fc.examples.fmu_dir()
carried = sorted(p.relative_to(fc.examples.PACKAGED) for p in fc.examples.PACKAGED.rglob("*") if p.is_file())
expected = pathlib.Path(sys.argv[1])
for p in carried:
    assert hashlib.sha256((fc.examples.PACKAGED / p).read_bytes()).digest() ==         hashlib.sha256((expected / p).read_bytes()).digest(), p
print(r, "; carried:", ", ".join(map(str, carried)))
"#;
    run(Command::new(&python)
        .current_dir(&outside)
        .args(["-c", check])
        .arg(fmu_dir)
        .env_remove("FSIC_FMU_DIR"))
}

/// mypy's stubtest: the stubs of `fsic_cosim._native` against the built module.
pub fn run_stubtest(python: &Path) -> Result<()> {
    let root = workspace_root();
    // Run from python/ would import the source tree; from the repository root the installed
    // package is the one imported.
    run(Command::new(python)
        .current_dir(&root)
        .args(["-m", "mypy.stubtest", "fsic_cosim._native"])
        .env("MYPY_CACHE_DIR", root.join("target/python/mypy_cache")))
}

/// The parallel-efficiency benchmark (`python -m fsic_cosim.bench`).
pub fn run_bench(python: &Path, extra: &[String]) -> Result<()> {
    let root = workspace_root();
    run(Command::new(python)
        .current_dir(&root)
        .args(["-m", "fsic_cosim.bench", "--system"])
        .arg(root.join("scenarios/compliance.toml"))
        .args(extra))
}

/// `python -m fsic_cosim.studies ARGS` in the repository, on the packaged FMUs in `fmu_dir`.
pub fn run_study(python: &Path, fmu_dir: &Path, extra: &[String]) -> Result<()> {
    run(Command::new(python)
        .current_dir(workspace_root())
        .args(["-m", "fsic_cosim.studies"])
        .args(extra)
        .env("FSIC_FMU_DIR", fmu_dir))
}
