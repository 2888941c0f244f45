//! Messages that point at the right thing, and names the reader refuses: an FMU inside an
//! archive is named by the archive, its entry and its component (not by the temporary file it
//! was unpacked to); a connection's causality is checked before its units; control characters
//! in an SSD's names and a second `osp:FixedStepAlgorithm` are refused at their element.

mod support;

use std::path::Path;

use support::ssp::{system_dir, zip_dir, Ssd};
use support::{harness, stderr};

/// Runs `harness run <input>` in `root` (TMPDIR `root/unpacked`), expecting `code`; returns
/// stderr.
fn refused(root: &Path, input: &Path, code: i32) -> String {
    let tmp = root.join("unpacked");
    std::fs::create_dir_all(&tmp).unwrap();
    let o = harness(
        &["run", input.to_str().unwrap(), "--output", "r.csv"],
        root,
        &[("TMPDIR", &tmp)],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert!(!root.join("r.csv").exists(), "{err}");
    err
}

#[test]
fn an_fmu_inside_an_archive_is_named_by_the_archive_its_entry_and_its_component() {
    let root = tempfile::tempdir().unwrap();
    let dir = system_dir(root.path(), "pair", &Ssd::new());
    // a.fmu: a model-exchange FMU, which cannot be loaded for a run.
    let xml = support::xml(support::GUID, "fake").replace(
        "<CoSimulation modelIdentifier=\"fake\"",
        "<ModelExchange modelIdentifier=\"fake\"",
    );
    support::pack(&dir.join("resources/a.fmu"), &xml, None, "fake", &[]);
    let archive = root.path().join("pair.ssp");
    zip_dir(&dir, &archive);
    let err = refused(root.path(), &archive, 3);
    let name = format!("{}!/resources/a.fmu (component a)", archive.display());
    assert!(
        err.starts_with(&format!("error: {name}: not a co-simulation FMU")),
        "{err}"
    );
    assert!(
        !err.contains("unpacked/") && !err.contains("0_a.fmu"),
        "{err}"
    );

    // A warning of a loaded FMU names it the same way.
    let dir = system_dir(root.path(), "aliased", &Ssd::new());
    let xml = support::xml(support::GUID, "fake").replace(
        "  </ModelVariables>",
        "    <ScalarVariable name=\"x_alias\" valueReference=\"2\" causality=\"local\" variability=\"continuous\" initial=\"calculated\"><Real/></ScalarVariable>\n  </ModelVariables>",
    );
    let so = support::compile(root.path(), "aliased_bin", &[]);
    support::pack(&dir.join("resources/a.fmu"), &xml, Some(&so), "fake", &[]);
    let archive = root.path().join("aliased.ssp");
    zip_dir(&dir, &archive);
    let o = harness(
        &["run", archive.to_str().unwrap(), "--output", "ok.csv"],
        root.path(),
        &[],
    );
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(&format!(
            "warning: {}!/resources/a.fmu (component a): 1 variable shares",
            archive.display()
        )),
        "{err}"
    );
}

#[test]
fn a_connection_is_checked_for_causality_before_its_units() {
    let root = tempfile::tempdir().unwrap();
    // Every connector of a has the unit m, of b the unit s; the system's own two connections
    // suppress the conversion, the extra one does not.
    let with_units = |ssd: Ssd| {
        ssd.with(
            "<s:Connector name=\"u\" kind=\"input\"><c:Real/></s:Connector>\n          <s:Connector name=\"x\" kind=\"output\"><c:Real/></s:Connector><!--extra connector-->",
            "<s:Connector name=\"u\" kind=\"input\"><c:Real unit=\"m\"/></s:Connector>\n          <s:Connector name=\"x\" kind=\"output\"><c:Real unit=\"m\"/></s:Connector>\n          <s:Connector name=\"k\" kind=\"parameter\"><c:Real unit=\"m\"/></s:Connector>",
        )
        .with(
            "<s:Connector name=\"u\" kind=\"input\"><c:Real/></s:Connector>\n          <s:Connector name=\"x\" kind=\"output\"><c:Real/></s:Connector>",
            "<s:Connector name=\"u\" kind=\"input\"><c:Real unit=\"s\"/></s:Connector>\n          <s:Connector name=\"x\" kind=\"output\"><c:Real unit=\"s\"/></s:Connector>",
        )
        .with(
            "endElement=\"b\" endConnector=\"u\">",
            "endElement=\"b\" endConnector=\"u\" suppressUnitConversion=\"true\">",
        )
        .with(
            "endElement=\"a\" endConnector=\"u\"/>",
            "endElement=\"a\" endConnector=\"u\" suppressUnitConversion=\"true\"/>",
        )
    };
    let connection = |from: &str, to: &str| {
        format!(
            "\n      <s:Connection startElement=\"a\" startConnector=\"{from}\" endElement=\"b\" endConnector=\"{to}\"/>"
        )
    };
    for (name, from, to, message) in [
        (
            "out_out",
            "x",
            "x",
            "b.x is an output of the FMU; a connection ends at an input",
        ),
        (
            "in_in",
            "u",
            "u",
            "a.u is an input of the FMU; a connection starts at an output",
        ),
        (
            "param_in",
            "k",
            "u",
            "a.k is a parameter of the FMU; a connection starts at an output",
        ),
    ] {
        let extra = connection(from, to);
        let ssd = with_units(Ssd::new()).with("<!--extra connection-->", &extra);
        let line = ssd.line_of(extra.trim());
        let dir = system_dir(root.path(), name, &ssd);
        let err = refused(root.path(), &dir, 2);
        let at = format!(
            "{} line {line}: <s:Connection>: ",
            dir.join("SystemStructure.ssd").display()
        );
        assert!(err.contains(&at), "{name}: {at:?} not in {err}");
        assert!(err.contains(message), "{name}: {err}");
        assert!(!err.contains("unit conversions"), "{name}: {err}");
    }
    // An output to an input of other units is still refused for its units.
    let ssd = with_units(Ssd::new()).with("<!--extra connection-->", &connection("x", "u"));
    let dir = system_dir(root.path(), "units", &ssd);
    let err = refused(root.path(), &dir, 2);
    assert!(
        err.contains("converts from unit \"m\" to unit \"s\"; unit conversions are not supported"),
        "{err}"
    );
}

#[test]
fn control_characters_in_an_ssds_names_are_refused_before_any_fmu_is_called() {
    let root = tempfile::tempdir().unwrap();
    for (case, name) in [("nul", "a\0"), ("esc", "a\u{1b}[7m")] {
        let ssd = Ssd::new()
            .with(
                "<s:Component name=\"a\"",
                &format!("<s:Component name=\"{name}\""),
            )
            .with("startElement=\"a\"", &format!("startElement=\"{name}\""))
            .with("endElement=\"a\"", &format!("endElement=\"{name}\""));
        let line = ssd.line_of("<s:Component name=");
        let dir = system_dir(root.path(), case, &ssd);
        let err = refused(root.path(), &dir, 2);
        assert!(
            err.contains(&format!("line {line}: <s:Component>: name=")),
            "{case}: {err}"
        );
        assert!(err.contains("control character"), "{case}: {err}");
        assert!(!err.contains("fmi2Instantiate"), "{case}: {err}");
        assert!(
            !err.contains('\0') && !err.contains('\u{1b}'),
            "{case}: a control character reached stderr: {err:?}"
        );
    }
}

#[test]
fn a_second_fixed_step_algorithm_is_refused_at_its_element() {
    let root = tempfile::tempdir().unwrap();
    let ssd = Ssd::new().with(
        "<o:FixedStepAlgorithm baseStepSize=\"0.01\"/>",
        "<o:FixedStepAlgorithm baseStepSize=\"0.01\"/>\n        <o:FixedStepAlgorithm baseStepSize=\"0.5\"/>",
    );
    let line = ssd.line_of("baseStepSize=\"0.5\"");
    let dir = system_dir(root.path(), "two_steps", &ssd);
    let err = refused(root.path(), &dir, 2);
    assert!(
        err.contains(&format!(
            "line {line}: <o:FixedStepAlgorithm>: a second <o:FixedStepAlgorithm> in <o:Algorithm>"
        )),
        "{err}"
    );
}

#[test]
fn an_fmu_of_a_system_file_that_cannot_be_loaded_is_named_with_the_file_and_its_instance() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "a");
    std::fs::create_dir(dir.path().join("d.fmu")).unwrap();
    for (path, reason) in [
        (
            "/dev/zero",
            "/dev/zero is a character device, not a regular file",
        ),
        ("d.fmu", "d.fmu is a directory, not a regular file"),
        ("missing.fmu", "missing.fmu"),
    ] {
        std::fs::write(
            dir.path().join("s.toml"),
            format!(
                "[experiment]\nstop = 1.0\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n\n[[fmu]]\nname = \"b\"\npath = \"{path}\"\n"
            ),
        )
        .unwrap();
        let err = refused(dir.path(), Path::new("s.toml"), 3);
        let line = err.lines().find(|l| l.starts_with("error: ")).unwrap();
        assert!(
            line.starts_with("error: s.toml: fmu b: ") && line.contains(reason),
            "{line}"
        );
        assert!(!line.contains("os error 22"), "{line}");
    }
}
