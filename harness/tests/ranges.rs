//! Values checked against the model description's `min`/`max` before an FMU is called, and
//! an FMU's failure reported with the reason it logged.

mod support;

use std::path::Path;

use support::ssp::{system_dir, Ssd};
use support::{harness, stderr};

/// The test FMU's model description with `k` limited to `[0, inf)` and `fail_status` to
/// `[0, 4]`.
fn ranged_xml(model_identifier: &str) -> String {
    let xml = support::xml(support::GUID, model_identifier);
    let k = "<ScalarVariable name=\"k\" valueReference=\"0\" causality=\"parameter\" variability=\"fixed\" initial=\"exact\"><Real start=\"1\"/>";
    let status = "<ScalarVariable name=\"fail_status\" valueReference=\"7\" causality=\"parameter\" variability=\"fixed\" initial=\"exact\"><Integer start=\"3\"/>";
    assert!(xml.contains(k) && xml.contains(status));
    xml.replace(
        k,
        &k.replace("<Real start=\"1\"/>", "<Real start=\"1\" min=\"0\"/>"),
    )
    .replace(
        status,
        &status.replace(
            "<Integer start=\"3\"/>",
            "<Integer start=\"3\" min=\"0\" max=\"4\"/>",
        ),
    )
}

/// Packs the test FMU with [`ranged_xml`] as `dir/<name>.fmu`.
fn ranged_fmu(dir: &Path, name: &str, model_identifier: &str) {
    let so = support::compile(dir, &format!("{name}_bin"), &[]);
    support::pack(
        &dir.join(format!("{name}.fmu")),
        &ranged_xml(model_identifier),
        Some(&so),
        model_identifier,
        &[],
    );
}

const SYSTEM: &str =
    "[experiment]\nstop = 1.0\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n";

fn refused(dir: &Path, args: &[&str], parts: &[&str]) {
    let o = harness(args, dir, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for part in parts {
        assert!(err.contains(part), "{args:?}: {err:?} lacks {part:?}");
    }
    // Refused before any instance: the FMU never logged a refusal of its own.
    assert!(!err.contains("log:"), "{args:?}: {err}");
}

#[test]
fn a_start_value_or_an_override_outside_its_range_is_refused_before_the_fmu_is_called() {
    let dir = tempfile::tempdir().unwrap();
    ranged_fmu(dir.path(), "a", "fake");
    let with = |parameters: &str| format!("{SYSTEM}[fmu.parameters]\n{parameters}\n");
    std::fs::write(dir.path().join("k.toml"), with("k = -0.5")).unwrap();
    std::fs::write(dir.path().join("ok.toml"), with("k = 0.0\nfail_status = 4")).unwrap();
    refused(
        dir.path(),
        &["run", "k.toml", "--output", "r.csv"],
        &["a.k: -0.5 is outside its range [0.0, inf)"],
    );
    refused(
        dir.path(),
        &[
            "run",
            "ok.toml",
            "--set",
            "a.fail_status=7",
            "--output",
            "r.csv",
        ],
        &["a.fail_status", "7 is outside its range [0, 4]"],
    );
    refused(
        dir.path(),
        &["simulate", "a.fmu", "--start-values", "fail_status=-1"],
        &["fail_status", "-1 is outside its range [0, 4]"],
    );
    // The ends of a range are in it.
    let o = harness(&["run", "ok.toml", "--output", "r.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn an_ssp_parameter_outside_its_range_is_refused_at_its_element() {
    let root = tempfile::tempdir().unwrap();
    ranged_fmu(root.path(), "a", "fake");
    ranged_fmu(root.path(), "b", "fake_b");
    let ssd = Ssd::new().with(
        "<v:Parameter name=\"k\"><v:Real value=\"0.5\"/></v:Parameter>",
        "<v:Parameter name=\"k\"><v:Real value=\"-2\"/></v:Parameter>",
    );
    let line = ssd.line_of("<v:Parameter name=\"k\"><v:Real value=\"-2\"/>");
    system_dir(root.path(), "pair", &ssd);
    refused(
        root.path(),
        &["run", "pair", "--output", "r.csv"],
        &[
            &format!("SystemStructure.ssd line {line}: <v:Parameter>"),
            "parameter \"k\"",
            "-2.0 is outside its range [0.0, inf)",
        ],
    );
}

#[test]
fn an_fmu_failure_carries_the_last_error_the_fmu_logged() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "a");
    std::fs::write(
        dir.path().join("s.toml"),
        format!("{SYSTEM}[fmu.parameters]\nfail_at = 0.45\n"),
    )
    .unwrap();
    let o = harness(&["run", "s.toml", "--output", "r.csv"], dir.path(), &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(4), "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        line.contains("fmi2DoStep returned fmi2Error at t = 0.4")
            && line.contains("the FMU logged: step from t = 0.4 failed"),
        "{line}"
    );
}
