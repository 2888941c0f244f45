//! The command line's end of the test support: running the built `harness` binary, over the
//! importer's builders of test FMUs (included by path, so the C test FMU exists once).

#![allow(dead_code)]

#[path = "../../../fmi_import/tests/support/mod.rs"]
mod fake;

pub use fake::*;

pub mod ssp;

use std::path::Path;
use std::process::{Command, Output};

/// Runs the harness binary.
pub fn harness(args: &[&str], cwd: &Path, env: &[(&str, &Path)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_harness"));
    cmd.args(args).current_dir(cwd);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("run harness")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
