//! Input that never ends, or is not a file: devices, FIFOs, directories and zip bombs given
//! where the binary reads a system file, an SSD, an SSV, a table or an FMU. Each must be
//! refused promptly, naming the path (or the archive and its entry), without exhausting
//! memory, without blocking, and without leaving anything in TMPDIR.
//!
//! Every run here has its address space capped (`ulimit -v`), so that a reader that grows
//! without bound fails the test with an abort instead of taking the machine's memory, and a
//! deadline, so that one that blocks in `open()` fails it instead of hanging.

mod support;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use support::ssp::{system_dir, zip_dir, Ssd};
use support::{harness_capped, stderr};

/// A refusal with exit code 2 or 3 whose message holds every part, and an empty TMPDIR.
fn assert_refused(o: &Output, tmp: &Path, parts: &[&str]) {
    let err = stderr(o);
    assert!(
        o.status.code().is_some(),
        "killed by a signal (an abort of an allocation?): {err}"
    );
    assert!(
        matches!(o.status.code(), Some(2 | 3)),
        "exit code {:?}: {err}",
        o.status.code()
    );
    for part in parts {
        assert!(err.contains(part), "{err:?} lacks {part:?}");
    }
    let left: Vec<_> = std::fs::read_dir(tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(status.success());
}

/// A directory with the test FMU as `a.fmu`, a TMPDIR of its own, and `s.toml` running it
/// with `extra` appended.
fn scenario_dir(extra: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "a");
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        format!(
            "[experiment]\nstop = 1.0\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n{extra}"
        ),
    )
    .unwrap();
    (dir, tmp)
}

fn table_on(file: &str) -> String {
    format!(
        "\n[[stimulus]]\ninput = \"a.u\"\nkind = \"table\"\nfile = \"{file}\"\ncolumn = \"u\"\n"
    )
}

#[test]
fn a_capped_run_of_the_test_fmu_succeeds() {
    // The cap leaves a normal run its room: the refusals below are not the cap's doing.
    let (dir, tmp) = scenario_dir("");
    let o = harness_capped(&["run", "s.toml", "--output", "r.csv"], dir.path(), &tmp);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_table_stimulus_that_never_ends_is_refused_without_exhausting_memory() {
    let (dir, tmp) = scenario_dir(&table_on("/dev/zero"));
    let o = harness_capped(&["run", "s.toml", "--output", "r.csv"], dir.path(), &tmp);
    assert_refused(&o, &tmp, &["/dev/zero", "character device"]);
    assert!(!dir.path().join("r.csv").exists());
}

#[test]
fn system_files_ssds_ssvs_tables_and_fmus_that_are_not_regular_files_are_refused() {
    // `harness run /dev/zero`, and a TOML system file that is a FIFO.
    let (dir, tmp) = scenario_dir("");
    let o = harness_capped(&["run", "/dev/zero", "--output", "r.csv"], dir.path(), &tmp);
    assert_refused(&o, &tmp, &["/dev/zero", "character device"]);
    mkfifo(&dir.path().join("fifo.toml"));
    let o = harness_capped(&["run", "fifo.toml", "--output", "r.csv"], dir.path(), &tmp);
    assert_refused(&o, &tmp, &["fifo.toml", "FIFO"]);

    // A table that is a FIFO.
    let (dir, tmp) = scenario_dir(&table_on("table.fifo"));
    mkfifo(&dir.path().join("table.fifo"));
    let o = harness_capped(&["run", "s.toml", "--output", "r.csv"], dir.path(), &tmp);
    assert_refused(&o, &tmp, &["table.fifo", "FIFO"]);

    // An FMU that is a FIFO, or a directory.
    let (dir, tmp) = scenario_dir("");
    std::fs::remove_file(dir.path().join("a.fmu")).unwrap();
    mkfifo(&dir.path().join("a.fmu"));
    for command in [
        &["run", "s.toml"][..],
        &["info", "a.fmu"],
        &["simulate", "a.fmu"],
    ] {
        let o = harness_capped(command, dir.path(), &tmp);
        assert_refused(&o, &tmp, &["a.fmu", "FIFO"]);
    }
    std::fs::remove_file(dir.path().join("a.fmu")).unwrap();
    std::fs::create_dir(dir.path().join("a.fmu")).unwrap();
    let o = harness_capped(&["run", "s.toml"], dir.path(), &tmp);
    assert_refused(&o, &tmp, &["a.fmu", "is a directory"]);
    assert!(!stderr(&o).contains("os error"), "{}", stderr(&o));

    // An SSD that is a FIFO, an .ssv on /dev/zero, an .ssv that is a FIFO.
    let root = tempfile::tempdir().unwrap();
    let tmp = root.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let ssd = system_dir(root.path(), "fifo_ssd", &Ssd::new());
    let ssd_file = ssd.join("SystemStructure.ssd");
    std::fs::remove_file(&ssd_file).unwrap();
    mkfifo(&ssd_file);
    let o = harness_capped(&["run", "fifo_ssd", "--output", "r.csv"], root.path(), &tmp);
    assert_refused(&o, &tmp, &["SystemStructure.ssd", "FIFO"]);
    let o = harness_capped(
        &["run", "fifo_ssd/SystemStructure.ssd", "--output", "r.csv"],
        root.path(),
        &tmp,
    );
    assert_refused(&o, &tmp, &["SystemStructure.ssd", "FIFO"]);
    let zero = system_dir(
        root.path(),
        "zero_ssv",
        &Ssd::new().with("source=\"params.ssv\"", "source=\"/dev/zero\""),
    );
    let o = harness_capped(&["run", "zero_ssv", "--output", "r.csv"], root.path(), &tmp);
    assert_refused(&o, &tmp, &["/dev/zero", "character device"]);
    let fifo = system_dir(root.path(), "fifo_ssv", &Ssd::new());
    std::fs::remove_file(fifo.join("params.ssv")).unwrap();
    mkfifo(&fifo.join("params.ssv"));
    let o = harness_capped(&["run", "fifo_ssv", "--output", "r.csv"], root.path(), &tmp);
    assert_refused(&o, &tmp, &["params.ssv", "FIFO"]);
    let _ = zero;
}

/// An archive of the hand-written system in which `entry` is replaced by `data`, deflated.
fn archive_with(root: &Path, name: &str, entry: &str, data: &[u8]) -> PathBuf {
    let dir = system_dir(root, name, &Ssd::new());
    std::fs::write(dir.join(entry), data).unwrap();
    let path = root.join(format!("{name}.ssp"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let deflated = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for name in [
        "SystemStructure.ssd",
        "params.ssv",
        "resources/a.fmu",
        "resources/b.fmu",
    ] {
        zip.start_file(name, deflated).unwrap();
        zip.write_all(&std::fs::read(dir.join(name)).unwrap())
            .unwrap();
    }
    zip.finish().unwrap();
    path
}

#[test]
fn zip_bombs_in_an_ssp_archive_are_refused_by_the_archive_limits() {
    let root = tempfile::tempdir().unwrap();
    let tmp = root.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    // 64 MiB of zeros deflate to some 64 KiB: 1000:1 and more.
    let zeros = vec![0u8; 64 << 20];
    for entry in ["resources/a.fmu", "SystemStructure.ssd", "params.ssv"] {
        let name = entry.replace(['/', '.'], "_");
        let archive = archive_with(root.path(), &name, entry, &zeros);
        let o = harness_capped(
            &["run", archive.to_str().unwrap(), "--output", "r.csv"],
            root.path(),
            &tmp,
        );
        assert_refused(
            &o,
            &tmp,
            &[&format!("{name}.ssp"), &format!("entry \"{entry}\""), ":1"],
        );
        assert!(
            !stderr(&o).contains("not a readable zip archive"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn an_archive_with_two_system_structure_entries_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let tmp = root.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let dir = system_dir(root.path(), "pair", &Ssd::new());
    // A second SSD under a name of the same length, patched into the first.
    std::fs::write(dir.join("SystemStructure.ssX"), Ssd::new().text).unwrap();
    let archive = root.path().join("two.ssp");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&archive).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    for name in [
        "SystemStructure.ssd",
        "params.ssv",
        "resources/a.fmu",
        "resources/b.fmu",
        "SystemStructure.ssX",
    ] {
        zip.start_file(name, options).unwrap();
        zip.write_all(&std::fs::read(dir.join(name)).unwrap())
            .unwrap();
    }
    zip.finish().unwrap();
    let bytes = std::fs::read(&archive).unwrap();
    let mut patched = bytes.clone();
    for i in 0..patched.len().saturating_sub(19) {
        if &patched[i..i + 19] == b"SystemStructure.ssX" {
            patched[i + 18] = b'd';
        }
    }
    assert_ne!(patched, bytes);
    std::fs::write(&archive, &patched).unwrap();
    let o = harness_capped(&["run", "two.ssp", "--output", "r.csv"], root.path(), &tmp);
    assert_refused(
        &o,
        &tmp,
        &["two.ssp", "entry \"SystemStructure.ssd\" appears twice"],
    );
    // The archive without the patch runs.
    let plain = root.path().join("plain.ssp");
    zip_dir(&dir, &plain);
    let o = harness_capped(
        &["run", "plain.ssp", "--output", "r.csv"],
        root.path(),
        &tmp,
    );
    assert!(o.status.success(), "{}", stderr(&o));
}
