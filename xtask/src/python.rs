//! The Python side of `cargo xtask test`: a virtual environment `.venv/` in the repository
//! with the pinned versions of `tests/python/requirements.txt`, then pytest on `tests/python`.
//!
//! The environment is (re)built when it is missing or when the requirements file changed since
//! it was built (its content is stored in `.venv/requirements.installed`), so the pins in the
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
    let wanted = fs::read_to_string(&requirements)
        .with_context(|| format!("cannot read {}", requirements.display()))?;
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
        .arg(&requirements))?;
    fs::write(&stamp, wanted).with_context(|| format!("cannot write {}", stamp.display()))?;
    Ok(python)
}

/// Run the Python tests against the packaged FMUs in `fmu_dir`, with `harness` the release
/// binary of the Rust master (the engine tests compare libcosim and ecos with it).
pub fn run_pytest(python: &Path, fmu_dir: &Path, harness: &Path, extra: &[String]) -> Result<()> {
    let root = workspace_root();
    let mut cmd = Command::new(python);
    cmd.current_dir(&root)
        .args([
            "-m",
            "pytest",
            "tests/python",
            "-q",
            "-p",
            "no:cacheprovider",
        ])
        .args(extra)
        .env("FSIC_FMU_DIR", fmu_dir)
        .env("FSIC_PYTHON", python)
        .env("FSIC_HARNESS", harness);
    run(&mut cmd)
}
