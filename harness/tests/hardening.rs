//! The binary as a new user meets it: warnings (aliases counted, printed as they arise),
//! negative option values, interruption by SIGINT and SIGTERM, `info` on a model-exchange
//! FMU, the messages of bad input, the last block of stderr on failure, time grids beyond
//! floating point, outputs that would overwrite inputs or a previous result, and inputs set
//! before initialisation.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use support::{harness, read_csv, stderr};

/// The test FMU compiled with `defines` and packed with `xml` as `dir/<name>.fmu`.
fn fmu_with(dir: &Path, name: &str, defines: &[&str], xml: &str) -> PathBuf {
    let so = support::compile(dir, &format!("{name}_bin"), defines);
    let path = dir.join(format!("{name}.fmu"));
    support::pack(&path, xml, Some(&so), "fake", &[]);
    path
}

/// The test FMU's model description with `n` local variables that alias `x` (vr 2).
fn xml_with_aliases(n: usize) -> String {
    let base = support::xml(support::GUID, "fake");
    let aliases: String = (0..n)
        .map(|i| {
            format!(
                "    <ScalarVariable name=\"x_alias_{i}\" valueReference=\"2\" causality=\"local\" variability=\"continuous\" initial=\"calculated\"><Real/></ScalarVariable>\n"
            )
        })
        .collect();
    base.replace(
        "  </ModelVariables>",
        &format!("{aliases}  </ModelVariables>"),
    )
}

const ONE: &str = r#"
[experiment]
stop = 1.0
step = 0.1

[[fmu]]
name = "a"
path = "a.fmu"

[[stimulus]]
input = "a.u"
kind = "constant"
value = 3.0
"#;

fn dir_with(defines: &[&str], xml: &str, scenario: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fmu_with(dir.path(), "a", defines, xml);
    std::fs::write(dir.path().join("s.toml"), scenario).unwrap();
    dir
}

fn plain_xml() -> String {
    support::xml(support::GUID, "fake")
}

#[test]
fn aliases_are_one_line_per_fmu_and_listed_under_verbose() {
    let dir = dir_with(&[], &xml_with_aliases(700), ONE);
    let o = harness(&["run", "s.toml", "--output", "r.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let alias_lines: Vec<&str> = err.lines().filter(|l| l.contains("alias")).collect();
    assert_eq!(alias_lines.len(), 1, "{err}");
    assert!(
        alias_lines[0].starts_with("warning: a.fmu: 700 variables share the value reference")
            && alias_lines[0].contains("--verbose"),
        "{err}"
    );
    assert!(err.lines().count() < 5, "{err}");

    let o = harness(
        &["run", "s.toml", "--output", "r.csv", "--verbose"],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let listed = err.lines().filter(|l| l.contains("(aliases)")).count();
    assert_eq!(listed, 700, "{err}");
    assert!(err.contains("\"x\" and \"x_alias_699\" share valueReference 2"));

    // simulate counts them the same way.
    let o = harness(&["simulate", "a.fmu", "--output", "s.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).lines().filter(|l| l.contains("alias")).count(),
        1
    );
}

#[test]
fn load_warnings_are_printed_before_a_run_that_fails() {
    let scenario = ONE.replace(
        "path = \"a.fmu\"",
        "path = \"a.fmu\"\n[fmu.parameters]\nfail_at = 0.25\nfail_status = 3",
    );
    let dir = dir_with(&[], &xml_with_aliases(3), &scenario);
    let o = harness(&["run", "s.toml", "--output", "r.csv"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let err = stderr(&o);
    let warning = err
        .lines()
        .position(|l| l.starts_with("warning: a.fmu: 3 variables share"))
        .unwrap_or_else(|| panic!("no load warning in {err}"));
    let error = err.lines().position(|l| l.starts_with("error: ")).unwrap();
    assert!(warning < error, "{err}");
}

#[test]
fn a_failed_run_ends_stderr_with_a_block_that_begins_with_error() {
    let scenario = ONE.replace(
        "path = \"a.fmu\"",
        "path = \"a.fmu\"\n[fmu.parameters]\nfail_at = 0.25\nfail_status = 3",
    );
    let dir = dir_with(&[], &plain_xml(), &scenario);
    let o = harness(&["run", "s.toml", "--output", "r.csv"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    // The FMU logged first: the first line is its log line, not the error.
    assert!(lines[0].starts_with("log: "), "{err}");
    // The last block: the last line not indented, and the indented lines after it.
    let start = lines.iter().rposition(|l| !l.starts_with("  ")).unwrap();
    assert!(
        lines[start].starts_with("error: a: fmi2DoStep returned fmi2Error"),
        "{err}"
    );
    assert!(lines[start + 1..].iter().all(|l| l.starts_with("  ")));
    assert!(
        lines.len() > start + 1,
        "the log lines follow, indented: {err}"
    );
}

#[test]
fn negative_option_values_are_values() {
    let dir = dir_with(&[], &plain_xml(), ONE);
    let o = harness(
        &[
            "simulate",
            "a.fmu",
            "--start-time",
            "-1",
            "--stop-time",
            "0",
            "--output",
            "neg.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = read_csv(&dir.path().join("neg.csv"));
    assert_eq!(rows[0][0], -1.0);
    assert_eq!(rows.last().unwrap()[0], 0.0);

    for args in [
        &["run", "s.toml", "--step", "-0.001"][..],
        &["simulate", "a.fmu", "--step", "-0.001"][..],
    ] {
        let o = harness(args, dir.path(), &[]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(
            err.contains("step") && err.contains("-0.001 must be") && err.contains("> 0"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{err}");
    }
    let o = harness(
        &["run", "s.toml", "--stop-time", "-2", "--output", "x.csv"],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("stop = -2.0"), "{err}");
}

/// Runs a long `run` of a slow FMU, sends `signal` once rows are being written, and checks
/// the exit code, the CSV and the temporary directory.
fn interrupt(signal: i32, name: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    fmu_with(dir.path(), "a", &["STEP_SLEEP_US=1000"], &plain_xml());
    std::fs::write(
        dir.path().join("s.toml"),
        ONE.replace("stop = 1.0\nstep = 0.1", "stop = 100.0\nstep = 0.001"),
    )
    .unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let out = dir.path().join("long.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", "s.toml", "--output", "long.csv"])
        .current_dir(dir.path())
        .env("TMPDIR", &tmp)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary file of the results has rows on disk (the buffer has been
    // flushed at least once); the output appears only when the run ends.
    let part_len = || {
        std::fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".part"))
            .map(|e| e.metadata().map(|m| m.len()).unwrap_or(0))
            .max()
            .unwrap_or(0)
    };
    let started = Instant::now();
    while part_len() < 16 * 1024 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no rows written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        std::fs::read_dir(&tmp).unwrap().count() > 0,
        "the FMU is unpacked under TMPDIR while it runs"
    );
    assert!(!out.exists(), "the output appears when the run ends");
    // SAFETY: kill(2) on the child's pid, which has not been waited for yet.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    assert_eq!(rc, 0);
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert!(
        err.contains(&format!("interrupted by {name} at t = ")) && err.contains("complete rows"),
        "{err}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.ends_with('\n'), "the last row is complete");
    let (header, rows) = read_csv(&out);
    assert!(rows.len() > 100 && rows.len() < 100_001, "{}", rows.len());
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let last = rows.last().unwrap()[0];
    assert!(
        err.contains(&format!("{} complete rows up to t = {last}", rows.len())),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().collect();
    assert!(left.is_empty(), "TMPDIR keeps {left:?}");
    let parts: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".part"))
        .collect();
    assert!(parts.is_empty(), "{parts:?}");
}

#[test]
fn sigint_stops_the_run_on_a_complete_row_and_cleans_up() {
    interrupt(libc::SIGINT, "SIGINT", 130);
}

#[test]
fn sigterm_stops_the_run_on_a_complete_row_and_cleans_up() {
    interrupt(libc::SIGTERM, "SIGTERM", 143);
}

#[test]
fn info_says_a_model_exchange_fmu_cannot_be_co_simulated_and_warns_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let xml = xml_with_aliases(2).replace(
        "<CoSimulation modelIdentifier=\"fake\" canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\"/>",
        "<ModelExchange modelIdentifier=\"fake\"/>",
    );
    assert!(xml.contains("<ModelExchange"));
    let path = dir.path().join("me.fmu");
    support::pack(&path, &xml, None, "fake", &[]);
    let o = harness(&["info", "me.fmu"], dir.path(), &[]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        out.contains("Co-simulation: NO, the FMU is model exchange only"),
        "{out}"
    );
    assert!(!out.contains("warning"), "warnings go to stderr: {out}");
    assert!(
        err.contains("warning: me.fmu: not a co-simulation FMU (model exchange only)")
            && err.contains("warning: me.fmu: 2 variables share"),
        "{err}"
    );
    // A co-simulation FMU says nothing of the kind.
    fmu_with(dir.path(), "a", &[], &xml_with_aliases(1));
    let o = harness(&["info", "a.fmu"], dir.path(), &[]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        !out.contains("Co-simulation: NO") && !out.contains("warning"),
        "{out}"
    );
    assert!(stderr(&o).contains("warning: a.fmu: 1 variable shares"));
}

#[test]
fn a_bad_input_file_column_names_the_csv_file_and_the_column() {
    let dir = dir_with(&[], &plain_xml(), ONE);
    std::fs::write(dir.path().join("in.csv"), "time,uu\n0,1\n1,2\n").unwrap();
    let o = harness(
        &["simulate", "a.fmu", "--input-file", "in.csv"],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(
            "error: in.csv: column \"uu\" names no variable of a.fmu; did you mean \"u\"?"
        ),
        "{err}"
    );
    std::fs::write(dir.path().join("in.csv"), "time,u,u\n0,1,1\n1,2,2\n").unwrap();
    let o = harness(
        &["simulate", "a.fmu", "--input-file", "in.csv"],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("in.csv: column \"u\" appears twice"), "{err}");
}

#[test]
fn a_time_grid_beyond_floating_point_resolution_is_refused_at_its_boundary() {
    // Near 1e15 doubles are 0.125 apart: a step must be at least 256 x 0.125 = 32.
    let scenario = |step: &str| {
        format!(
            "[experiment]\nstart = 1e15\nstop = 1000000000000320.0\nstep = {step}\n\n[[fmu]]\nname = \"a\"\npath = \"a.fmu\"\n"
        )
    };
    let dir = dir_with(&[], &plain_xml(), &scenario("32.0"));
    let o = harness(&["run", "s.toml", "--output", "ok.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = read_csv(&dir.path().join("ok.csv"));
    assert_eq!(rows.len(), 11);
    std::fs::write(dir.path().join("s.toml"), scenario("31.999999999999996")).unwrap();
    let o = harness(&["run", "s.toml", "--output", "no.csv"], dir.path(), &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot be represented with step 31.999999999999996"),
        "{err}"
    );
    assert!(!dir.path().join("no.csv").exists());
    // The case of 1001 rows with 9 distinct times.
    let o = harness(
        &[
            "simulate",
            "a.fmu",
            "--start-time",
            "1e15",
            "--stop-time",
            "1000000000000001",
            "--step",
            "1e-3",
        ],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot be represented with step 0.001"),
        "{err}"
    );
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let scenario = format!(
        "{ONE}\n[[stimulus]]\ninput = \"a.k\"\nkind = \"table\"\nfile = \"table.csv\"\ncolumn = \"k\"\ninterpolation = \"hold\"\n"
    )
    .replace(
        "[[stimulus]]\ninput = \"a.u\"\nkind = \"constant\"\nvalue = 3.0\n",
        "[[stimulus]]\ninput = \"a.u\"\nkind = \"table\"\nfile = \"table.csv\"\ncolumn = \"u\"\ninterpolation = \"linear\"\n",
    );
    let scenario = scenario
        .split("\n[[stimulus]]\ninput = \"a.k\"")
        .next()
        .unwrap()
        .to_string();
    let dir = dir_with(&[], &plain_xml(), &scenario);
    std::fs::write(dir.path().join("table.csv"), "time,u\n0,1\n1,2\n").unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    std::fs::write(dir.path().join("in.csv"), "time,u\n0,1\n1,2\n").unwrap();
    let before = |p: &str| std::fs::read(dir.path().join(p)).unwrap();
    let (s, t, f, i) = (
        before("s.toml"),
        before("table.csv"),
        before("a.fmu"),
        before("in.csv"),
    );
    for (args, what) in [
        (
            &["run", "s.toml", "--output", "s.toml"][..],
            "the system file",
        ),
        (
            &["run", "s.toml", "--output", "sub/../s.toml"][..],
            "the system file",
        ),
        (&["run", "s.toml", "--output", "table.csv"][..], "the table"),
        (&["run", "s.toml", "--output", "./a.fmu"][..], "the FMU"),
        (
            &[
                "simulate",
                "a.fmu",
                "--input-file",
                "in.csv",
                "--output",
                "in.csv",
            ][..],
            "the input file",
        ),
        (&["simulate", "a.fmu", "--output", "a.fmu"][..], "the FMU"),
    ] {
        let o = harness(args, dir.path(), &[]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(&format!("is {what} ")) && err.contains("would overwrite it"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(before("s.toml"), s);
    assert_eq!(before("table.csv"), t);
    assert_eq!(before("a.fmu"), f);
    assert_eq!(before("in.csv"), i);
    // Another file runs.
    let o = harness(&["run", "s.toml", "--output", "sub/r.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_run_that_fails_before_its_first_row_leaves_an_existing_result_untouched() {
    let dir = dir_with(&["FAIL_ENTER_INIT"], &plain_xml(), ONE);
    let out = dir.path().join("r.csv");
    std::fs::write(&out, "\"time\",\"a.x\"\n0.0,1.0\n").unwrap();
    for command in [&["run", "s.toml"][..], &["simulate", "a.fmu"][..]] {
        let args: Vec<&str> = command
            .iter()
            .copied()
            .chain(["--output", "r.csv"])
            .collect();
        let o = harness(&args, dir.path(), &[]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(4), "{err}");
        assert!(
            err.contains("fmi2EnterInitializationMode returned fmi2Error")
                && err.contains("no results written"),
            "{err}"
        );
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            "\"time\",\"a.x\"\n0.0,1.0\n"
        );
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("r.csv"))
            .collect();
        assert_eq!(names, ["r.csv"], "no temporary file is left");
    }
    // A run that writes rows replaces the file, with the mode File::create would give.
    let dir = dir_with(&[], &plain_xml(), ONE);
    let out = dir.path().join("r.csv");
    std::fs::write(&out, "old").unwrap();
    let o = harness(&["run", "s.toml", "--output", "r.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&out)
        .unwrap()
        .starts_with("\"time\""));
    use std::os::unix::fs::PermissionsExt;
    let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
    assert_ne!(
        mode & 0o044,
        0,
        "readable by others as a created file: {mode:o}"
    );
}

#[test]
fn run_sets_initial_inputs_before_initialization_mode_and_simulate_does_not() {
    let dir = dir_with(&["INIT_READS_INPUT"], &plain_xml(), ONE);
    let o = harness(&["run", "s.toml", "--output", "r.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("r.csv"));
    let x = header.iter().position(|h| h == "a.x").unwrap();
    assert_eq!(
        rows[0][x], 3.0,
        "x = u as seen in fmi2EnterInitializationMode"
    );

    // simulate stays identical to fmpy 0.3.32, which sets inputs in initialisation mode only.
    std::fs::write(dir.path().join("in.csv"), "time,u\n0,3\n1,3\n").unwrap();
    let o = harness(
        &[
            "simulate",
            "a.fmu",
            "--input-file",
            "in.csv",
            "--output",
            "s.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("s.csv"));
    let x = header.iter().position(|h| h == "x").unwrap();
    assert_eq!(rows[0][x], 0.0);
}

#[test]
fn numbers_in_messages_are_in_their_shortest_form() {
    let dir = dir_with(&[], &plain_xml(), ONE);
    let o = harness(
        &[
            "simulate",
            "a.fmu",
            "--start-time",
            "1e-300",
            "--stop-time",
            "0",
        ],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("stop time 0.0 must be after start time 1e-300"),
        "{err}"
    );
    assert!(!err.contains("0.000000"), "{err}");
    let o = harness(
        &["run", "s.toml", "--step", "1e-300", "--output", "x.csv"],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    // The grid check refuses it, in short numbers (a saturated count would be said as "more
    // than 10^19", as the sink's unit test shows).
    assert!(err.contains("with step 1e-300"), "{err}");
    assert!(
        !err.contains("18446744073709551615") && !err.contains("0.000000"),
        "{err}"
    );
}

/// The input file of an FMI 3.0 FMU is checked as FMI 2.0's is, naming the file, the column
/// and, for a value, the row: a column naming no variable, or one that no column may drive;
/// time going back; an integer that does not fit its type, which numpy's cast would wrap
/// (fmpy sets 300 as 44); an array input, whose cells fmpy reads as space-separated lists.
/// The same range check holds for an FMI 2.0 Integer.
#[test]
fn a_bad_fmi3_input_file_names_the_file_the_column_and_the_row() {
    let feedthrough = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../testdata/reference-fmus-3.0/Feedthrough.fmu");
    let state_space = feedthrough.with_file_name("StateSpace.fmu");
    let dir = tempfile::tempdir().unwrap();
    let refused = |fmu: &Path, csv: &str| {
        std::fs::write(dir.path().join("in.csv"), csv).unwrap();
        let o = harness(
            &["simulate", fmu.to_str().unwrap(), "--input-file", "in.csv"],
            dir.path(),
            &[],
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let err = stderr(&o);
        err.lines()
            .find(|l| l.starts_with("error: "))
            .unwrap_or_else(|| panic!("{err}"))
            .to_string()
    };
    let fmu = feedthrough.display();
    assert_eq!(
        refused(&feedthrough, "time,Int8_inptu\n0,1\n"),
        format!(
            "error: in.csv: column \"Int8_inptu\" names no variable of {fmu}; did you mean \
             \"Int8_input\"?"
        )
    );
    assert_eq!(
        refused(&feedthrough, "time,Int8_output\n0,1\n"),
        format!("error: in.csv: column \"Int8_output\" is not an input (nor a tunable variable) of {fmu}")
    );
    assert_eq!(
        refused(&feedthrough, "time,String_input\n0,1\n"),
        "error: in.csv: column \"String_input\" is a String variable"
    );
    assert_eq!(
        refused(&feedthrough, "time,Int8_input\n0,1\n1,2\n0.5,3\n"),
        "error: in.csv: time decreases at row 4 (1.0 then 0.5)"
    );
    assert_eq!(
        refused(&feedthrough, "time,Int8_input,UInt8_input\n0,1,2\n1,127.9,-1\n2,-128.9,0\n"),
        "error: in.csv: row 3, column \"UInt8_input\": -1.0 does not fit the UInt8 input (from 0 to 255)"
    );
    assert_eq!(
        refused(&feedthrough, "time,Int8_input\n0,1\n1,-128.5\n2,300\n"),
        "error: in.csv: row 4, column \"Int8_input\": 300.0 does not fit the Int8 input (from -128 to 127)"
    );
    assert_eq!(
        refused(&state_space, "time,u\n0,1 2 3\n"),
        "error: in.csv: column \"u\" is an array (Float64[3]); array inputs are not taken"
    );

    let xml = plain_xml().replace(
        "  </ModelVariables>",
        "    <ScalarVariable name=\"count\" valueReference=\"10\" causality=\"input\" variability=\"discrete\"><Integer start=\"0\"/></ScalarVariable>\n  </ModelVariables>",
    );
    let fmi2 = fmu_with(dir.path(), "a", &[], &xml);
    assert_eq!(
        refused(&fmi2, "time,count\n0,2147483647.5\n1,2147483648\n"),
        "error: in.csv: row 3, column \"count\": 2147483648.0 does not fit the Int32 input (from -2147483648 to 2147483647)"
    );
}
