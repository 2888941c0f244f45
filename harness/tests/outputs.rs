//! The results file and what is already on disk: the output may not be any file the system
//! reads (system file, SSD, SSV, table, FMU; by canonical path and by inode), and a run
//! replaces an earlier result only when it ends, so that a reader never sees a partial file
//! and a killed run leaves the earlier result whole.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use support::ssp::{system_dir, zip_dir, Ssd};
use support::{harness, read_csv, stderr};

/// Runs `harness run <input> --output <output>` in `root`; expects exit code 2 with a refusal
/// that names the output as `what`.
fn refused_as(root: &Path, input: &str, output: &str, what: &str) {
    let o = harness(&["run", input, "--output", output], root, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{input} -> {output}: {err}");
    assert!(
        err.contains(&format!("is the {what} ")) && err.contains("would overwrite it"),
        "{input} -> {output}: {err}"
    );
}

/// Every file under `dir`, with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let bytes = std::fs::read(&p).unwrap();
                out.push((p, bytes));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn no_file_an_ssp_system_reads_may_be_the_output() {
    let root = tempfile::tempdir().unwrap();
    let dir = system_dir(root.path(), "pair", &Ssd::new());
    let archive = root.path().join("pair.ssp");
    zip_dir(&dir, &archive);
    // A hard link has a path of its own and the inode of the file.
    std::fs::hard_link(dir.join("params.ssv"), root.path().join("linked.csv")).unwrap();
    let before = snapshot(root.path());
    for (input, output, what) in [
        ("pair", "pair/SystemStructure.ssd", "SSD"),
        (
            "pair/SystemStructure.ssd",
            "pair/./SystemStructure.ssd",
            "SSD",
        ),
        ("pair", "pair/params.ssv", "SSV"),
        ("pair/SystemStructure.ssd", "pair/params.ssv", "SSV"),
        ("pair", "linked.csv", "SSV"),
        ("pair", "pair/resources/a.fmu", "FMU"),
        ("pair.ssp", "pair.ssp", "system file"),
    ] {
        refused_as(root.path(), input, output, what);
    }
    assert_eq!(snapshot(root.path()), before, "a refused run wrote nothing");
    // Another file runs.
    let o = harness(&["run", "pair", "--output", "r.csv"], root.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_hard_link_to_a_table_or_the_system_file_is_refused_as_the_file() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "a");
    std::fs::write(dir.path().join("table.csv"), "time,u\n0,1\n1,2\n").unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        "[experiment]\nstop = 1.0\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n\n[[stimulus]]\ninput = \"a.u\"\nkind = \"table\"\nfile = \"table.csv\"\n",
    )
    .unwrap();
    std::fs::hard_link(dir.path().join("table.csv"), dir.path().join("t.csv")).unwrap();
    std::fs::hard_link(dir.path().join("s.toml"), dir.path().join("s.csv")).unwrap();
    std::fs::hard_link(dir.path().join("a.fmu"), dir.path().join("a.csv")).unwrap();
    let before = snapshot(dir.path());
    refused_as(dir.path(), "s.toml", "t.csv", "table");
    refused_as(dir.path(), "s.toml", "s.csv", "system file");
    refused_as(dir.path(), "s.toml", "a.csv", "FMU");
    assert_eq!(snapshot(dir.path()), before);
}

/// A directory with a slow test FMU (1 ms per step) and `s.toml` running it for 100 s.
fn slow_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "slow_bin", &["STEP_SLEEP_US=1000"]);
    support::pack(
        &dir.path().join("a.fmu"),
        &support::xml(support::GUID, "fake"),
        Some(&so),
        "fake",
        &[],
    );
    std::fs::write(
        dir.path().join("s.toml"),
        "[experiment]\nstop = 100.0\nstep = 0.001\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("short.toml"),
        "[experiment]\nstop = 0.5\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n",
    )
    .unwrap();
    dir
}

fn spawn(dir: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The temporary files of the output `name` in `dir`.
fn parts(dir: &Path, name: &str) -> Vec<PathBuf> {
    let prefix = format!(".{name}.");
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.starts_with(&prefix) && n.ends_with(".part")
        })
        .collect();
    out.sort();
    out
}

/// Waits until `dir` holds a temporary file of the output `name` with at least `bytes` bytes.
fn wait_for_part(dir: &Path, name: &str, bytes: u64) -> PathBuf {
    let started = Instant::now();
    loop {
        if let Some(p) = parts(dir, name)
            .into_iter()
            .find(|p| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0) >= bytes)
        {
            return p;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no temporary file of {name} with {bytes} bytes"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

const OLD: &str = "\"time\",\"a.x\"\n0.0,1.0\n0.1,2.0\n";

#[test]
fn a_killed_run_leaves_the_earlier_result_whole_and_the_next_run_removes_its_part() {
    let dir = slow_dir();
    let out = dir.path().join("r.csv");
    std::fs::write(&out, OLD).unwrap();
    let mut child = spawn(
        dir.path(),
        &[
            "run",
            "s.toml",
            "--output",
            "r.csv",
            "--record-every",
            "1000000",
        ],
    );
    // The header is in the temporary file; the output is still the old one.
    let part = wait_for_part(dir.path(), "r.csv", 1);
    for _ in 0..50 {
        assert_eq!(std::fs::read_to_string(&out).unwrap(), OLD);
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), OLD, "SIGKILL");
    assert_eq!(
        parts(dir.path(), "r.csv"),
        [part],
        "the killed run's part stays"
    );
    // The next run over the same output removes it, and replaces the result when it ends.
    let o = harness(&["run", "short.toml", "--output", "r.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        parts(dir.path(), "r.csv").is_empty(),
        "the stale part is removed"
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "a.x", "a.y", "a.n"]);
    assert_eq!(rows.len(), 6);
}

#[test]
fn a_reader_sees_the_earlier_result_until_the_run_ends_and_then_the_whole_new_one() {
    let dir = slow_dir();
    let out = dir.path().join("r.csv");
    std::fs::write(&out, OLD).unwrap();
    let mut child = spawn(dir.path(), &["run", "s.toml", "--output", "r.csv"]);
    wait_for_part(dir.path(), "r.csv", 64 * 1024);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), OLD);
    // A second run over the same output, while the first writes: it leaves the first's part
    // alone, and its own result replaces the file when it ends.
    let o = harness(&["run", "short.toml", "--output", "r.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read_csv(&out).1.len(), 6);
    assert_eq!(
        parts(dir.path(), "r.csv").len(),
        1,
        "the running one's part stays"
    );
    // SIGINT ends the first on a complete row, which then replaces the file.
    // SAFETY: kill(2) on the child's pid, which has not been waited for yet.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(rc, 0);
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.ends_with('\n'));
    let (_, rows) = read_csv(&out);
    assert!(rows.len() > 100, "{}", rows.len());
    assert!(parts(dir.path(), "r.csv").is_empty());
}

#[test]
fn a_run_that_fails_part_way_keeps_the_rows_before_its_failure() {
    let dir = slow_dir();
    std::fs::write(
        dir.path().join("fail.toml"),
        "[experiment]\nstop = 1.0\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n[fmu.parameters]\nfail_at = 0.45\n",
    )
    .unwrap();
    let out = dir.path().join("r.csv");
    std::fs::write(&out, OLD).unwrap();
    let o = harness(&["run", "fail.toml", "--output", "r.csv"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.len(), 5, "t = 0 to 0.4");
    assert!(parts(dir.path(), "r.csv").is_empty());
}
