//! The results file and what is already on disk: the output may not be any file the system
//! reads (system file, SSD, SSV, table, FMU; by canonical path and by inode).

mod support;

use std::path::{Path, PathBuf};

use support::ssp::{system_dir, zip_dir, Ssd};
use support::{harness, stderr};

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
