//! SSP input and `export-ssp`, end to end through the binary, with C test FMUs and the
//! hand-written system of the test support (`support::ssp`).

mod support;

use std::path::{Path, PathBuf};

use support::ssp::{
    fmus, system_dir, zip_dir, Ssd, A_BINDINGS, B_BINDINGS, EXPERIMENT, SSV, TRANSFORM,
};
use support::{harness, read_csv, stderr};

const STEP: f64 = 0.01;

/// Runs `harness run <input> <args>` into `out.csv`; returns (header, rows) and stderr.
fn run(
    root: &Path,
    input: &Path,
    args: &[&str],
    out: &str,
) -> (Vec<String>, Vec<Vec<f64>>, String) {
    let csv = root.join(out);
    let mut all = vec![
        "run",
        input.to_str().unwrap(),
        "--output",
        csv.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let o = harness(&all, root, &[]);
    let err = stderr(&o);
    assert!(o.status.success(), "harness run failed: {err}");
    let (header, rows) = read_csv(&csv);
    (header, rows, err)
}

/// Runs and expects exit code 2; returns stderr.
fn refused(root: &Path, input: &Path, args: &[&str]) -> String {
    let mut all = vec!["run", input.to_str().unwrap()];
    all.extend_from_slice(args);
    let o = harness(&all, root, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "expected exit code 2: {err}");
    err
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[i]).collect()
}

/// The system under Jacobi, computed here: (a.x, b.x) at every step.
fn expected(factor: f64, offset: f64, ka: f64, kb: f64, steps: usize) -> Vec<(f64, f64)> {
    let (mut xa, mut xb) = (0.0f64, 0.0f64);
    let mut out = vec![(xa, xb)];
    for _ in 0..steps {
        let ua = xb;
        let ub = factor * xa + offset;
        xa += ka * ua * STEP;
        xb += kb * ub * STEP;
        out.push((xa, xb));
    }
    out
}

#[test]
fn a_hand_written_ssd_runs_from_a_directory_an_ssd_and_an_archive() {
    let root = tempfile::tempdir().unwrap();
    let dir = system_dir(root.path(), "pair", &Ssd::new());
    let archive = root.path().join("pair.ssp");
    zip_dir(&dir, &archive);
    let (header, rows, err) = run(root.path(), &dir, &[], "dir.csv");
    assert!(!err.contains("warning"), "{err}");
    assert_eq!(rows.len(), 101);
    assert_eq!(rows[100][0], 1.0);
    let want = expected(2.0, 0.5, 0.5, -1.0, 100);
    let xa = column(&header, &rows, "a.x");
    let xb = column(&header, &rows, "b.x");
    for (k, (a, b)) in want.iter().enumerate() {
        assert!(
            (xa[k] - a).abs() <= 1e-15 && (xb[k] - b).abs() <= 1e-15,
            "step {k}: harness ({}, {}), expected ({a}, {b})",
            xa[k],
            xb[k]
        );
    }
    assert!(xa.iter().any(|v| v.abs() > 0.05), "{xa:?}");
    let (_, from_ssd, _) = run(
        root.path(),
        &dir.join("SystemStructure.ssd"),
        &[],
        "ssd.csv",
    );
    let (_, from_archive, _) = run(root.path(), &archive, &[], "ssp.csv");
    assert_eq!(from_ssd, rows);
    assert_eq!(from_archive, rows);
    // Without the transformation the result differs.
    let plain = system_dir(root.path(), "plain", &Ssd::new().with(TRANSFORM, ""));
    let (h2, rows2, _) = run(root.path(), &plain, &[], "plain.csv");
    let xb2 = column(&h2, &rows2, "b.x");
    let d = xb
        .iter()
        .zip(&xb2)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(d > 1e-2, "with and without the transformation: {d}");
    let want = expected(1.0, 0.0, 0.5, -1.0, 100);
    assert!((xb2[100] - want[100].1).abs() <= 1e-15);
}

#[test]
fn step_stop_algorithm_and_set_precedence() {
    let root = tempfile::tempdir().unwrap();
    let dir = system_dir(root.path(), "pair", &Ssd::new());
    // --step overrides the annotation, --stop-time the stopTime.
    let (_, rows, _) = run(
        root.path(),
        &dir,
        &["--step", "0.02", "--stop-time", "0.5"],
        "step.csv",
    );
    assert_eq!(rows.len(), 26);
    assert!((rows[25][0] - 0.5).abs() < 1e-12);
    // --set wins over the bindings: b.k from the .ssv is -1.
    let (h, rows, _) = run(root.path(), &dir, &["--set", "b.k=-2"], "set.csv");
    let xb = column(&h, &rows, "b.x");
    // b.x after one step: -2 * (2 * 0 + 0.5) * 0.01.
    assert_eq!(xb[1], -2.0 * 0.5 * STEP);
    // Jacobi by default; Gauss-Seidel when asked gives another result.
    let (h, jacobi, _) = run(root.path(), &dir, &[], "j.csv");
    let (_, gs, _) = run(
        root.path(),
        &dir,
        &["--algorithm", "gauss-seidel"],
        "gs.csv",
    );
    let (_, explicit, _) = run(root.path(), &dir, &["--algorithm", "jacobi"], "jj.csv");
    assert_eq!(jacobi, explicit);
    assert_ne!(column(&h, &jacobi, "a.x"), column(&h, &gs, "a.x"));
    // No step anywhere: refused, saying what to pass.
    let no_step = Ssd::new().with(r#"baseStepSize="0.01""#, r#"baseStepSize="nope""#);
    let d = system_dir(root.path(), "bad_step", &no_step);
    let e = refused(root.path(), &d, &[]);
    assert!(e.contains("baseStepSize"), "{e}");
    let no_annotation = {
        let mut s = Ssd::new();
        let start = s
            .text
            .find("    <s:Annotations>\n      <c:Annotation type=\"com.")
            .unwrap();
        let end = s.text[start..].find("</s:Annotations>").unwrap() + start + 17;
        s.text.replace_range(start..end, "");
        s
    };
    let d = system_dir(root.path(), "no_step", &no_annotation);
    let e = refused(root.path(), &d, &[]);
    assert!(e.contains("pass --step"), "{e}");
    let (_, rows, _) = run(root.path(), &d, &["--step", "0.1"], "s.csv");
    assert_eq!(rows.len(), 11);
    // No stop time: refused, saying what to pass.
    let d = system_dir(
        root.path(),
        "no_stop",
        &Ssd::new().with(EXPERIMENT, r#"startTime="0""#),
    );
    let e = refused(root.path(), &d, &[]);
    assert!(e.contains("pass --stop-time"), "{e}");
    let (_, rows, _) = run(root.path(), &d, &["--stop-time", "0.1"], "t.csv");
    assert_eq!(rows.len(), 11);
}

#[test]
fn parameter_sets_apply_in_order_and_by_name() {
    let root = tempfile::tempdir().unwrap();
    // a has the set "base" (k = 0.5), then "fast" (k = 3): both apply, the later wins, with
    // a warning; --parameter-set chooses.
    let fast = r#"
          <s:ParameterBinding>
            <s:ParameterValues>
              <v:ParameterSet version="1.0" name="fast">
                <v:Parameters><v:Parameter name="k"><v:Real value="3"/></v:Parameter></v:Parameters>
              </v:ParameterSet>
            </s:ParameterValues>
          </s:ParameterBinding>"#;
    let ssd = Ssd::new().with(A_BINDINGS, &format!("{A_BINDINGS}{fast}"));
    let dir = system_dir(root.path(), "sets", &ssd);
    let a_x_2 = |rows: &[Vec<f64>], h: &[String]| column(h, rows, "a.x")[2];
    // a.x after two steps: k * b.x(t1) * h, b.x(t1) = -0.5 * 0.01.
    let after_two = |k: f64| k * (-0.5 * STEP) * STEP;
    let (h, rows, err) = run(root.path(), &dir, &[], "all.csv");
    assert!(
        err.contains("component a has parameter sets of different names [\"base\", \"fast\"]")
            && err.contains("--parameter-set"),
        "{err}"
    );
    assert_eq!(a_x_2(&rows, &h), after_two(3.0));
    let (h, rows, err) = run(root.path(), &dir, &["--parameter-set", "base"], "base.csv");
    assert!(!err.contains("warning"), "{err}");
    assert_eq!(a_x_2(&rows, &h), after_two(0.5));
    // b's only set is "base": under "fast" b keeps its FMU default k = 1.
    let (h, rows, _) = run(root.path(), &dir, &["--parameter-set", "fast"], "fast.csv");
    assert_eq!(a_x_2(&rows, &h), 3.0 * (1.0 * 0.5 * STEP) * STEP);
    let e = refused(root.path(), &dir, &["--parameter-set", "slow"]);
    assert!(
        e.contains("no parameter set is named \"slow\"") && e.contains("\"fast\""),
        "{e}"
    );
    // --parameter-set on a TOML file is a usage error.
    let toml = root.path().join("x.toml");
    std::fs::write(&toml, "").unwrap();
    let e = refused(root.path(), &toml, &["--parameter-set", "base"]);
    assert!(e.contains("SSP input"), "{e}");
}

#[test]
fn verbose_lists_what_the_reader_ignored() {
    let root = tempfile::tempdir().unwrap();
    let dir = system_dir(root.path(), "pair", &Ssd::new());
    let (_, _, quiet) = run(root.path(), &dir, &[], "q.csv");
    assert!(!quiet.contains("ignored"), "{quiet}");
    let (_, _, err) = run(root.path(), &dir, &["--verbose"], "v.csv");
    assert!(
        err.contains("ignored: annotation of type \"org.example.editor\""),
        "{err}"
    );
    assert!(
        err.contains("<s:ElementGeometry>: ignored: geometry"),
        "{err}"
    );
}

#[test]
fn bad_ssds_are_refused_with_the_file_the_element_and_the_line() {
    let root = tempfile::tempdir().unwrap();
    let ssd_file = |dir: &Path| dir.join("SystemStructure.ssd").display().to_string();
    let check = |name: &str, ssd: Ssd, needle: &str, element: &str, message: &str| {
        let line = ssd.line_of(needle);
        let dir = system_dir(root.path(), name, &ssd);
        let e = refused(root.path(), &dir, &[]);
        let at = format!("{} line {line}: <{element}>", ssd_file(&dir));
        assert!(e.contains(&at), "{name}: {at:?} not in {e}");
        assert!(e.contains(message), "{name}: {message:?} not in {e}");
    };
    // A connection to a connector the component does not declare.
    let extra = r#"
      <s:Connection startElement="a" startConnector="x" endElement="b" endConnector="nope"/>"#;
    check(
        "undeclared",
        Ssd::new().with("<!--extra connection-->", extra),
        "endConnector=\"nope\"",
        "s:Connection",
        "the connector b.nope, which the component does not declare",
    );
    // A missing FMU.
    check(
        "missing",
        Ssd::new().with("resources/a.fmu", "resources/missing.fmu"),
        "resources/missing.fmu",
        "s:Component",
        "source \"resources/missing.fmu\"",
    );
    // A connector that names no variable of the FMU.
    check(
        "no_variable",
        Ssd::new().with(
            "<!--extra connector-->",
            "\n          <s:Connector name=\"z\" kind=\"output\"><c:Real/></s:Connector>",
        ),
        "name=\"z\"",
        "s:Connector",
        "has no variable \"z\"",
    );
    // A parameter that names no variable, inline.
    check(
        "inline_parameter",
        Ssd::new().with("<v:Parameter name=\"k\">", "<v:Parameter name=\"kk\">"),
        "name=\"kk\"",
        "v:Parameter",
        "parameter \"kk\" of set \"base\": the FMU",
    );
    // Unsupported elements.
    check(
        "nested",
        Ssd::new().with(
            "    </s:Elements>",
            "      <s:System name=\"inner\"/>\n    </s:Elements>",
        ),
        "name=\"inner\"",
        "s:System",
        "nested systems are not supported",
    );
    check(
        "mapping",
        Ssd::new().with(
            B_BINDINGS,
            r#"
          <s:ParameterBinding source="params.ssv"><s:ParameterMapping/></s:ParameterBinding>"#,
        ),
        "<s:ParameterMapping",
        "s:ParameterMapping",
        "parameter mappings are not supported",
    );
    check(
        "transformation",
        Ssd::new().with(
            TRANSFORM,
            "\n        <c:MapTransformation><c:MapEntry/></c:MapTransformation>",
        ),
        "<c:MapTransformation",
        "c:MapTransformation",
        "only ssc:LinearTransformation",
    );
    // A parameter in the .ssv that names no variable: located in the .ssv.
    let dir = system_dir(root.path(), "ssv_parameter", &Ssd::new());
    std::fs::write(
        dir.join("params.ssv"),
        SSV.replace("name=\"k\"", "name=\"q\""),
    )
    .unwrap();
    let e = refused(root.path(), &dir, &[]);
    let at = format!("{} line 4: <v:Parameter>", dir.join("params.ssv").display());
    assert!(e.contains(&at), "{at:?} not in {e}");
    assert!(e.contains("has no variable of that name"), "{e}");
    // In an archive, the file is archive!/entry.
    let archive = root.path().join("undeclared.ssp");
    zip_dir(&root.path().join("undeclared"), &archive);
    let e = refused(root.path(), &archive, &[]);
    assert!(
        e.contains(&format!("{}!/SystemStructure.ssd line", archive.display())),
        "{e}"
    );
}

/// A TOML scenario over the two FMUs, the same loop with the transformation, plus a third
/// instance (of `a`'s FMU) whose input a stimulus drives.
fn scenario(root: &Path) -> PathBuf {
    let [a, b] = fmus(root);
    let path = root.join("pair.toml");
    std::fs::write(
        &path,
        format!(
            r#"[experiment]
stop = 1.0
step = 0.01
algorithm = "gauss-seidel"

[[fmu]]
name = "a"
path = "{}"
[fmu.parameters]
k = 0.5

[[fmu]]
name = "b"
path = "{}"
[fmu.parameters]
k = -1.0

[[connection]]
from = "a.x"
to = "b.u"
factor = 2.0
offset = 0.5

[[fmu]]
name = "c"
path = "{}"

[[connection]]
from = "b.x"
to = "a.u"

[[stimulus]]
input = "c.u"
kind = "constant"
value = 1.0

[record]
variables = ["a.x", "b.x"]
"#,
            a.display(),
            b.display(),
            a.display()
        ),
    )
    .unwrap();
    path
}

#[test]
fn export_ssp_refuses_stimuli_by_name_and_round_trips_without_them() {
    let root = tempfile::tempdir().unwrap();
    let toml = scenario(root.path());
    let out = root.path().join("pair.ssp");
    let o = harness(
        &["export-ssp", toml.to_str().unwrap(), out.to_str().unwrap()],
        root.path(),
        &[],
    );
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("stimulus #1 on c.u") && e.contains("--drop-stimuli"),
        "{e}"
    );
    assert!(!out.exists());
    // The same scenario without the stimulus.
    let text = std::fs::read_to_string(&toml).unwrap();
    let without = text.replace(
        "[[stimulus]]\ninput = \"c.u\"\nkind = \"constant\"\nvalue = 1.0\n\n",
        "",
    );
    assert_ne!(without, text);
    let plain = root.path().join("plain.toml");
    std::fs::write(&plain, &without).unwrap();
    let o = harness(
        &["export-ssp", plain.to_str().unwrap(), out.to_str().unwrap()],
        root.path(),
        &[],
    );
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("Gauss-Seidel") && e.contains("record list"),
        "{e}"
    );
    // The archive reads back with the transformation, the sets named after the file, the
    // step and the stop time; it runs (Jacobi) as the scenario does under Jacobi.
    let loaded = ssp::open(&out).unwrap();
    let t = loaded.ssd.system.connections[0].transformation.unwrap();
    assert_eq!((t.factor, t.offset), (2.0, 0.5));
    assert_eq!(loaded.ssd.set_names(), ["plain"]);
    // Two instances of one FMU share one resource.
    let sources: Vec<&str> = loaded
        .ssd
        .system
        .components
        .iter()
        .map(|c| c.source.as_str())
        .collect();
    assert_eq!(
        sources,
        ["resources/a.fmu", "resources/b.fmu", "resources/a.fmu"]
    );
    let de = loaded.ssd.default_experiment.unwrap();
    assert_eq!((de.stop_time, de.base_step_size), (Some(1.0), Some(0.01)));
    let (h1, from_ssp, _) = run(root.path(), &out, &[], "exported.csv");
    let (h2, from_toml, _) = run(root.path(), &plain, &["--algorithm", "jacobi"], "toml.csv");
    for name in ["a.x", "b.x"] {
        assert_eq!(column(&h1, &from_ssp, name), column(&h2, &from_toml, name));
    }
    let (h3, gs, _) = run(
        root.path(),
        &out,
        &["--algorithm", "gauss-seidel"],
        "exported_gs.csv",
    );
    let (h4, toml_gs, _) = run(root.path(), &plain, &[], "toml_gs.csv");
    assert_eq!(column(&h3, &gs, "b.x"), column(&h4, &toml_gs, "b.x"));
    // --drop-stimuli exports the system with the stimulus dropped, with a warning naming it.
    let dropped = root.path().join("dropped.ssp");
    let o = harness(
        &[
            "export-ssp",
            toml.to_str().unwrap(),
            dropped.to_str().unwrap(),
            "--drop-stimuli",
        ],
        root.path(),
        &[],
    );
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("dropped stimulus #1 on c.u"), "{e}");
    let (h5, rows, _) = run(root.path(), &dropped, &[], "dropped.csv");
    assert_eq!(column(&h5, &rows, "b.x"), column(&h1, &from_ssp, "b.x"));
}
