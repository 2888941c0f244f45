//! Hostile and sloppy model descriptions through the loader and the command line: nothing
//! may abort the process or leave an unpacked directory behind, and what the reader
//! tolerates is reported as a warning.

mod support;

use std::path::Path;
use std::process::Output;

use fmi_import::{ArchiveError, Fmu, LoadError};

/// A model description whose root holds `depth - 1` nested `<a>` elements on line 2.
fn nested(depth: usize) -> String {
    let mut xml =
        String::from("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n");
    for _ in 1..depth {
        xml.push_str("<a>");
    }
    for _ in 1..depth {
        xml.push_str("</a>");
    }
    xml.push_str("\n</fmiModelDescription>\n");
    xml
}

/// Runs the harness with its own temporary directory, so that what it leaves there can be
/// checked.
fn harness_in(args: &[&str], cwd: &Path, tmp: &Path) -> Output {
    support::harness(args, cwd, &[("TMPDIR", tmp)])
}

fn assert_refused_cleanly(o: &Output, tmp: &Path, parts: &[&str]) {
    let err = support::stderr(o);
    // A signal (SIGABRT from a stack overflow) leaves no exit code.
    assert!(o.status.code().is_some(), "killed by a signal: {err}");
    assert!(!o.status.success(), "{err}");
    for part in parts {
        assert!(err.contains(part), "{err:?} lacks {part:?}");
    }
    let left: Vec<_> = std::fs::read_dir(tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left behind in TMPDIR: {left:?}");
}

#[test]
fn deeply_nested_model_description_is_refused_by_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let fmu = dir.path().join("deep.fmu");
    // 140 000 levels, 313 KB of XML: this aborted info, simulate and run.
    let xml = nested(140_000);
    support::pack(&fmu, &xml, None, "m", &[]);

    let err = Fmu::describe(&fmu).unwrap_err();
    assert!(matches!(err, LoadError::ModelDescription { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("line 2") && text.contains("nest more than 64 deep"),
        "{text}"
    );

    let parts = ["deep.fmu", "line 2", "nest more than 64 deep"];
    let o = harness_in(&["info", "deep.fmu"], dir.path(), &tmp);
    assert_refused_cleanly(&o, &tmp, &parts);
    let o = harness_in(
        &["simulate", "deep.fmu", "--output", "d.csv"],
        dir.path(),
        &tmp,
    );
    assert_refused_cleanly(&o, &tmp, &parts);
    std::fs::write(
        dir.path().join("s.toml"),
        "[experiment]\nstop = 1.0\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"deep.fmu\"\n",
    )
    .unwrap();
    let o = harness_in(&["run", "s.toml", "--output", "r.csv"], dir.path(), &tmp);
    assert_refused_cleanly(&o, &tmp, &parts);
}

#[test]
fn misspelt_attribute_is_a_load_warning_printed_by_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "typo_bin", &[]);
    let xml = support::xml(support::GUID, "fake").replace(
        "canHandleVariableCommunicationStepSize=",
        "canHandleVariableCommunicationStepSise=",
    );
    let fmu = dir.path().join("typo.fmu");
    support::pack(&fmu, &xml, Some(&so), "fake", &[]);

    let (md, warnings) = Fmu::describe(&fmu).unwrap();
    assert!(
        !md.co_simulation
            .unwrap()
            .can_handle_variable_communication_step_size
    );
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    for part in [
        "typo.fmu",
        "modelDescription.xml line 3",
        "<CoSimulation>",
        "canHandleVariableCommunicationStepSise",
        "did you mean canHandleVariableCommunicationStepSize?",
    ] {
        assert!(warnings[0].contains(part), "{warnings:?} lacks {part:?}");
    }
    let loaded = Fmu::load(&fmu).unwrap();
    assert_eq!(loaded.warnings(), &warnings[..]);

    let o = support::harness(
        &[
            "simulate",
            "typo.fmu",
            "--stop-time",
            "0.2",
            "--output",
            "t.csv",
        ],
        dir.path(),
        &[],
    );
    let err = support::stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("warning: ")
                && l.contains("canHandleVariableCommunicationStepSise")),
        "{err}"
    );
}

#[test]
fn archive_with_a_repeated_entry_name_is_refused_by_the_loader() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("dup.fmu");
    let xml = support::xml(support::GUID, "fake");
    // Written as two names of the same length, then the second is patched into the first.
    support::pack(
        &fmu,
        &xml,
        None,
        "fake",
        &[("resources/aaa", b"1"), ("resources/bbb", b"2")],
    );
    let bytes = std::fs::read(&fmu).unwrap();
    let mut patched = bytes.clone();
    let mut at = 0;
    while let Some(i) = patched[at..]
        .windows(13)
        .position(|w| w == b"resources/bbb")
    {
        patched[at + i..at + i + 13].copy_from_slice(b"resources/aaa");
        at += i + 13;
    }
    assert_ne!(patched, bytes);
    std::fs::write(&fmu, &patched).unwrap();
    let err = Fmu::describe(&fmu).unwrap_err();
    assert!(
        matches!(&err, LoadError::Archive(ArchiveError::Duplicate { entry, .. }) if entry == "resources/aaa"),
        "{err}"
    );
}
