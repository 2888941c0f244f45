//! The command line's end of the test support: running the built `harness` binary, over the
//! importer's builders of test FMUs (included by path, so the C test FMU exists once).

#![allow(dead_code)]

#[path = "../../../fmi_import/tests/support/mod.rs"]
mod fake;

pub use fake::*;

pub mod ssp;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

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

/// The address space of one capped run, KiB: far more than a run of the test FMU or of the
/// packaged pair needs, far less than an unbounded reader reaches.
pub const MEMORY_KIB: u64 = 1 << 20;

/// How long one capped run may take.
pub const DEADLINE: Duration = Duration::from_secs(20);

/// Runs the harness in `cwd` with TMPDIR = `tmp`, its address space capped at [`MEMORY_KIB`]
/// (`ulimit -v`, so that a reader that grows without bound ends in a failed allocation, not
/// in the machine's memory) and a [`DEADLINE`] (so that one that blocks fails the test).
pub fn harness_capped(args: &[&str], cwd: &Path, tmp: &Path) -> Output {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(cwd)
        .env("TMPDIR", tmp)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run harness");
    // The pipes are drained as the run goes, so that a long message cannot block it.
    let drain = |pipe: Option<Box<dyn std::io::Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_end(&mut bytes);
            }
            bytes
        })
    };
    let out = drain(child.stdout.take().map(|p| Box::new(p) as _));
    let err = drain(child.stderr.take().map(|p| Box::new(p) as _));
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for harness") {
            break status;
        }
        if started.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "harness {args:?} still runs after {DEADLINE:?} (blocked?): {}",
                String::from_utf8_lossy(&err.join().unwrap())
            );
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}
