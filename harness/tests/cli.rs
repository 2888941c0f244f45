//! The `harness` binary end to end with the C test FMU: results, determinism, the failure
//! policy as seen by the FMU (its call trace), and each error path with its message and exit
//! code.

mod support;

use std::path::Path;

use support::{harness, read_csv, stderr, trace};

const TWO: &str = r#"
[experiment]
stop = 1.0
step = 0.1

[[fmu]]
name = "a"
path = "a.fmu"
[fmu.parameters]
k = 2.0

[[fmu]]
name = "b"
path = "b.fmu"
[fmu.parameters]
mode = "on"

[[connection]]
from = "a.x"
to = "b.u"

[[stimulus]]
input = "a.u"
kind = "constant"
value = 1.0
"#;

fn setup(scenario: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "a");
    support::fake_fmu(dir.path(), "b");
    std::fs::write(dir.path().join("s.toml"), scenario).unwrap();
    dir
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn run_writes_fmpy_style_csv_and_repeats_byte_for_byte() {
    let dir = setup(TWO);
    for out in ["r1.csv", "r2.csv"] {
        let o = harness(&["run", "s.toml", "--output", out], dir.path(), &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("wrote {out}: 11 rows up to t = 1")),
            "{}",
            stderr(&o)
        );
    }
    let r1 = std::fs::read(dir.path().join("r1.csv")).unwrap();
    let r2 = std::fs::read(dir.path().join("r2.csv")).unwrap();
    assert_eq!(r1, r2, "two runs give byte-identical files");
    let text = String::from_utf8(r1).unwrap();
    assert!(
        text.starts_with(
            "\"time\",\"a.x\",\"a.y\",\"a.n\",\"b.x\",\"b.y\",\"b.n\"\n0.0,0.0,2.0,0,0.0,0.0,0\n"
        ),
        "{text}"
    );

    let (header, rows) = read_csv(&dir.path().join("r1.csv"));
    assert_eq!(rows.len(), 11);
    let (ax, by, t) = (column(&header, "a.x"), column(&header, "b.y"), 0);
    // Gauss-Seidel in file order: b sees a's output at t_{k+1}.
    for (k, row) in rows.iter().enumerate().skip(1) {
        assert_eq!(row[by], row[ax], "row {k}");
    }
    // t_k = k H from the integer counter.
    assert_eq!(rows[3][t], 3.0 * 0.1);
    assert_eq!(rows[10][t], 1.0);
    // a.x integrates k u = 2: x_k = sum of 2 * 0.1.
    let mut x = 0.0;
    for row in rows.iter().skip(1) {
        x += 2.0 * 1.0 * 0.1;
        assert_eq!(row[ax], x);
    }
}

#[test]
fn jacobi_delays_the_coupling_by_one_step() {
    let dir = setup(TWO);
    let o = harness(
        &[
            "run",
            "s.toml",
            "--algorithm",
            "jacobi",
            "--output",
            "j.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("j.csv"));
    let (ax, by) = (column(&header, "a.x"), column(&header, "b.y"));
    for k in 1..rows.len() {
        assert_eq!(rows[k][by], rows[k - 1][ax], "row {k}");
    }
}

#[test]
fn set_overrides_parameters_with_enumeration_names_and_the_grid() {
    let dir = setup(TWO);
    let o = harness(
        &[
            "run",
            "s.toml",
            "--set",
            "b.mode=off",
            "--set",
            "a.k=3",
            "--stop-time",
            "0.5",
            "--step",
            "0.05",
            "--output",
            "o.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("o.csv"));
    assert_eq!(rows.len(), 11);
    assert_eq!(rows[10][0], 0.5);
    assert!(
        rows.iter().all(|r| r[column(&header, "b.x")] == 0.0),
        "mode off"
    );
    assert!((rows[10][column(&header, "a.x")] - 1.5).abs() < 1e-12);
}

#[test]
fn initial_outputs_reach_connected_inputs_before_initialisation_ends() {
    let dir = setup(&TWO.replace("from = \"a.x\"", "from = \"a.y\""));
    let trace_file = dir.path().join("trace.txt");
    let o = harness(
        &["run", "s.toml", "--stop-time", "0.1", "--output", "i.csv"],
        dir.path(),
        &[("HARNESS_FAKE_TRACE", &trace_file)],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = trace(&trace_file);
    // a.y = k u = 2 after a's exit; b.u must hold it before b's exit.
    let b_exit = lines
        .iter()
        .position(|l| l.starts_with("b fmi2ExitInitializationMode"))
        .unwrap();
    assert_eq!(
        lines[b_exit], "b fmi2ExitInitializationMode u=2",
        "{lines:#?}"
    );
    let set = lines.iter().position(|l| l == "b fmi2SetReal 1=2").unwrap();
    assert!(set < b_exit);
    let k_set = lines.iter().position(|l| l == "a fmi2SetReal 0=2").unwrap();
    let a_enter = lines
        .iter()
        .position(|l| l == "a fmi2EnterInitializationMode")
        .unwrap();
    assert!(
        k_set < a_enter,
        "parameters before fmi2EnterInitializationMode"
    );
}

fn after<'a>(lines: &'a [String], marker: &str) -> &'a [String] {
    let i = lines
        .iter()
        .position(|l| l.starts_with(marker))
        .unwrap_or_else(|| panic!("{marker} not in {lines:#?}"));
    &lines[i + 1..]
}

fn calls<'a>(lines: &'a [String], instance: &str) -> Vec<&'a str> {
    lines
        .iter()
        .filter_map(|l| l.strip_prefix(&format!("{instance} ")))
        .filter(|l| !l.starts_with("fmi2GetReal") && !l.starts_with("fmi2SetReal"))
        .collect()
}

#[test]
fn an_error_frees_only_that_instance_and_keeps_the_rows() {
    let scenario = TWO.replace(
        "mode = \"on\"",
        "mode = \"on\"\nfail_at = 0.45\nfail_status = 3",
    );
    let dir = setup(&scenario);
    let trace_file = dir.path().join("trace.txt");
    let o = harness(
        &["run", "s.toml", "--output", "e.csv"],
        dir.path(),
        &[("HARNESS_FAKE_TRACE", &trace_file)],
    );
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let err = stderr(&o);
    let first = err.lines().find(|l| l.starts_with("error: ")).unwrap();
    assert!(
        first.contains("b: fmi2DoStep returned fmi2Error at t = 0.4")
            && first.contains("results written up to t = 0.4"),
        "{err}"
    );
    assert!(
        err.contains("log: [b] fmi2Error logStatusError: step from t = 0.4 failed"),
        "{err}"
    );
    let lines = trace(&trace_file);
    let rest = after(&lines, "b fmi2DoStep 0.40000000000000002");
    assert_eq!(calls(rest, "b"), ["fmi2FreeInstance"]);
    assert_eq!(calls(rest, "a"), ["fmi2Terminate", "fmi2FreeInstance"]);
    let (_, rows) = read_csv(&dir.path().join("e.csv"));
    assert_eq!(rows.len(), 5, "rows at t = 0 .. 0.4 stay written");
}

#[test]
fn fatal_calls_nothing_more_on_that_fmu() {
    // a and b from the same file (one FMU), c from another.
    let scenario = format!(
        "{}\n[[fmu]]\nname = \"c\"\npath = \"c.fmu\"\n",
        TWO.replace("path = \"b.fmu\"", "path = \"a.fmu\"").replace(
            "mode = \"on\"",
            "mode = \"on\"\nfail_at = 0.25\nfail_status = 4"
        )
    );
    let dir = setup(&scenario);
    support::fake_fmu(dir.path(), "c");
    let trace_file = dir.path().join("trace.txt");
    let o = harness(
        &["run", "s.toml", "--output", "f.csv"],
        dir.path(),
        &[("HARNESS_FAKE_TRACE", &trace_file)],
    );
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(stderr(&o).contains("fmi2Fatal"), "{}", stderr(&o));
    let lines = trace(&trace_file);
    let rest = after(&lines, "b fmi2DoStep 0.20000000000000001");
    assert!(calls(rest, "a").is_empty(), "{rest:#?}");
    assert!(calls(rest, "b").is_empty(), "{rest:#?}");
    assert_eq!(calls(rest, "c"), ["fmi2Terminate", "fmi2FreeInstance"]);
}

#[test]
fn discard_with_terminated_ends_cleanly_and_without_fails() {
    let scenario = TWO.replace(
        "mode = \"on\"",
        "mode = \"on\"\nfail_at = 0.45\nfail_status = 2",
    );
    let dir = setup(&scenario);
    let o = harness(&["run", "s.toml", "--output", "d.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: b: fmi2DoStep from t = 0.4 returned fmi2Discard with fmi2Terminated = true; the simulation ended at its last successful time t = 0.45"),
        "{}",
        stderr(&o)
    );
    let (_, rows) = read_csv(&dir.path().join("d.csv"));
    assert_eq!(rows.last().unwrap()[0], 0.4);

    let dir = setup(&scenario.replace(
        "fail_status = 2",
        "fail_status = 2\ndiscard_terminates = false",
    ));
    let o = harness(&["run", "s.toml", "--output", "d.csv"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "fmi2Discard at t = 0.4: the FMU logged: state not finite after t = 0.45; \
             fmi2Terminated is false (results written up to t = 0.4)"
        ),
        "{}",
        stderr(&o)
    );
}

fn run_error(dir: &Path) -> (Option<i32>, String) {
    let o = harness(&["run", "s.toml", "--output", "x.csv"], dir, &[]);
    let err = stderr(&o);
    let first = err
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or("")
        .to_string();
    (o.status.code(), first)
}

#[test]
fn a_malicious_archive_is_refused() {
    let dir = setup(TWO);
    let so = support::compile(dir.path(), "evil_bin", &[]);
    support::pack(
        &dir.path().join("a.fmu"),
        &support::xml(support::GUID, "fake"),
        Some(&so),
        "fake",
        &[("../outside.txt", b"escaped")],
    );
    let (code, first) = run_error(dir.path());
    assert_eq!(code, Some(3));
    assert!(
        first.contains(
            "a.fmu: entry \"../outside.txt\" contains a \"..\" component; refusing to unpack"
        ),
        "{first}"
    );
    assert!(!dir.path().parent().unwrap().join("outside.txt").exists());
}

#[test]
fn a_missing_symbol_is_refused() {
    let dir = setup(TWO);
    let so = support::compile(dir.path(), "few", &["ONLY_A_FEW"]);
    support::pack(
        &dir.path().join("b.fmu"),
        &support::xml(support::GUID, "fake"),
        Some(&so),
        "fake",
        &[],
    );
    let (code, first) = run_error(dir.path());
    assert_eq!(code, Some(3));
    assert!(
        first.contains("binaries/linux64/fake.so does not export 27 required fmi2 functions: fmi2GetTypesPlatform, fmi2SetDebugLogging, fmi2FreeInstance"),
        "{first}"
    );
    // `info` still shows the description, and why the binary cannot be used.
    let o = harness(&["info", "b.fmu"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("Model:        fake"), "{out}");
    assert!(
        out.contains("Binary:       not loadable: b.fmu: binaries/linux64/fake.so does not export"),
        "{out}"
    );
}

#[test]
fn a_wrong_guid_is_refused() {
    let dir = setup(TWO);
    let so = support::compile(dir.path(), "guid_bin", &[]);
    support::pack(
        &dir.path().join("b.fmu"),
        &support::xml("{not-the-binary-guid}", "fake"),
        Some(&so),
        "fake",
        &[],
    );
    let (code, first) = run_error(dir.path());
    assert_eq!(code, Some(3));
    assert!(
        first.contains("b: fmi2Instantiate returned NULL (GUID {not-the-binary-guid}): wrong GUID {not-the-binary-guid}, expected {fake-0000-guid}"),
        "{first}"
    );
}

#[test]
fn an_unknown_variable_is_refused_with_a_suggestion() {
    let dir = setup(&TWO.replace("to = \"b.u\"", "to = \"b.uu\""));
    let (code, first) = run_error(dir.path());
    assert_eq!(code, Some(2));
    assert!(
        first.contains("connection a.x -> b.uu: b has no variable \"uu\"; did you mean \"u\"?"),
        "{first}"
    );
    let dir = setup(TWO);
    let o = harness(&["run", "s.toml", "--set", "b.mod=on"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("did you mean \"mode\"?"),
        "{}",
        stderr(&o)
    );
    let o = harness(&["run", "s.toml", "--set", "b.mode=of"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("\"of\" is not an item of Enumeration Mode; did you mean \"off\"?"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_type_mismatch_in_a_connection_is_refused() {
    let dir = setup(&TWO.replace("from = \"a.x\"", "from = \"a.n\""));
    let (code, first) = run_error(dir.path());
    assert_eq!(code, Some(2));
    assert!(
        first.contains("connection a.n -> b.u: type mismatch, a.n is Integer but b.u is Real"),
        "{first}"
    );
}

#[test]
fn an_algebraic_loop_is_refused_under_gauss_seidel_only() {
    let looped = TWO.replace("from = \"a.x\"", "from = \"a.y\"").replace(
        "[[stimulus]]\ninput = \"a.u\"\nkind = \"constant\"\nvalue = 1.0\n",
        "[[connection]]\nfrom = \"b.y\"\nto = \"a.u\"\n",
    );
    let dir = setup(&looped);
    let (code, first) = run_error(dir.path());
    assert_eq!(code, Some(2));
    assert!(
        first.contains("algebraic loop under Gauss-Seidel: a.y -> b.u, b.y -> a.u"),
        "{first}"
    );
    let o = harness(
        &[
            "run",
            "s.toml",
            "--algorithm",
            "jacobi",
            "--output",
            "j.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn simulate_steps_like_fmpy_and_applies_the_input_file() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = support::fake_fmu(dir.path(), "fake");
    std::fs::write(
        dir.path().join("in.csv"),
        "\"time\",\"u\"\n0.0,0.0\n0.25,1.0\n1.0,1.0\n",
    )
    .unwrap();
    let trace_file = dir.path().join("trace.txt");
    let o = harness(
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--input-file",
            "in.csv",
            "--start-values",
            "k=2",
            "mode=on",
            "--stop-time",
            "1",
            "--step",
            "0.1",
            "--output",
            "sim.csv",
        ],
        dir.path(),
        &[("HARNESS_FAKE_TRACE", &trace_file)],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("sim.csv"));
    // fmpy's recorder order: outputs, Reals first, then Integers.
    assert_eq!(header, ["time", "x", "y", "n"]);
    assert_eq!(rows.len(), 11);
    // Steps are t_{k+1} - t_k with t_k = k * 0.1, as fmpy passes them.
    let steps: Vec<(f64, f64)> = trace(&trace_file)
        .iter()
        .filter_map(|l| l.strip_prefix("fake fmi2DoStep "))
        .map(|l| {
            let (t, h) = l.split_once(' ').unwrap();
            (t.parse().unwrap(), h.parse().unwrap())
        })
        .collect();
    assert_eq!(steps.len(), 10);
    for (k, (t, h)) in steps.iter().enumerate() {
        let tk = k as f64 * 0.1;
        let next = (k + 1) as f64 * 0.1;
        assert_eq!(*t, tk);
        assert_eq!(*h, next - tk, "step {k}");
    }
    assert_ne!(steps[2].1, 0.1, "0.30000000000000004 - 0.2 is not 0.1");
    // x integrates k u(t_k) h with u interpolated as fmpy does.
    let u = |t: f64| -> f64 {
        if t >= 0.25 {
            1.0
        } else {
            let w0 = (0.25 - t) / 0.25;
            w0 * 0.0 + (1.0 - w0) * 1.0
        }
    };
    let mut x = 0.0;
    for (k, (t, h)) in steps.iter().enumerate() {
        x += 2.0 * u(*t) * h;
        assert_eq!(rows[k + 1][1], x, "x at row {}", k + 1);
    }
}

#[test]
fn simulate_records_the_last_successful_time_after_a_terminating_discard() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = support::fake_fmu(dir.path(), "fake");
    let o = harness(
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--start-values",
            "fail_at=0.45",
            "fail_status=2",
            "--output",
            "d.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = read_csv(&dir.path().join("d.csv"));
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    // The default experiment's step 0.1; the failing step starts at 0.4.
    assert_eq!(times.len(), 6);
    assert_eq!(*times.last().unwrap(), 0.45);
    let o = harness(
        &["simulate", fmu.to_str().unwrap(), "--start-values", "x=1"],
        dir.path(),
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("x=1: x cannot be set"),
        "{}",
        stderr(&o)
    );
    let o = harness(
        &["simulate", fmu.to_str().unwrap(), "--start-values", "kk=1"],
        dir.path(),
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("did you mean \"k\"?"), "{}", stderr(&o));
}

#[test]
fn info_lists_model_capabilities_and_variables() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = support::fake_fmu(dir.path(), "fake");
    let o = harness(&["info", fmu.to_str().unwrap()], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("Model:        fake"), "{out}");
    assert!(out.contains("GUID:         {fake-0000-guid}"), "{out}");
    assert!(out.contains("canGetAndSetFMUstate"), "{out}");
    assert!(out.contains("Variables (10):"), "{out}");
    let mode = out
        .lines()
        .find(|l| l.trim_start().starts_with("mode "))
        .unwrap();
    assert!(
        mode.contains("Enumeration Mode") && mode.contains("1 (on)"),
        "{mode}"
    );
    let o = harness(&["info", "missing.fmu"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(3));
    assert!(
        stderr(&o).starts_with("error: missing.fmu: "),
        "{}",
        stderr(&o)
    );
}

/// An FMU that logs with another `componentEnvironment` than the one it was given (here its
/// own component pointer, as an old cppfmu does) gets its message printed as unattributed,
/// naming the FMU whose call was in progress; the pointer is never read as the importer's.
#[test]
fn a_bogus_component_environment_is_reported_as_unattributed() {
    let dir = tempfile::tempdir().unwrap();
    let so = support::compile(dir.path(), "bogus_env_bin", &["LOG_ENV_IS_COMPONENT"]);
    let fmu = dir.path().join("bogus_env.fmu");
    support::pack(
        &fmu,
        &support::xml(support::GUID, "fake"),
        Some(&so),
        "fake",
        &[],
    );
    let o = harness(
        &["simulate", fmu.to_str().unwrap(), "--output", "b.csv"],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("unattributed log message from FMU ")
            && err.contains("bogus_env.fmu (its componentEnvironment 0x")
            && err.contains("FMI function not supported: fmi2GetBooleanStatus"),
        "{err}"
    );
}

#[test]
fn a_stimulus_not_finite_over_the_run_is_refused_naming_it() {
    let huge = TWO.replace(
        "kind = \"constant\"\nvalue = 1.0",
        "kind = \"sine\"\namplitude = 1.0\nfrequency = 1e308",
    );
    let dir = setup(&huge);
    let trace_file = dir.path().join("trace.txt");
    let o = harness(
        &["run", "s.toml", "--output", "x.csv"],
        dir.path(),
        &[("HARNESS_FAKE_TRACE", &trace_file)],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("stimulus #1 on a.u") && err.contains("not finite"),
        "{err}"
    );
    // Refused before anything ran: no FMU call, no result file.
    assert!(trace(&trace_file).is_empty());
    assert!(!dir.path().join("x.csv").exists());
}

#[test]
fn runs_beyond_a_limit_are_refused_before_they_start() {
    let dir = setup(TWO);
    let trace_file = dir.path().join("trace.txt");
    let env = [("HARNESS_FAKE_TRACE", trace_file.as_path())];
    // simulate --step 1e-12 would write until the disk is full.
    let o = harness(
        &[
            "simulate",
            "a.fmu",
            "--step",
            "1e-12",
            "--stop-time",
            "1",
            "--output",
            "sim.csv",
        ],
        dir.path(),
        &env,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("1000000000000 steps")
            && err.contains("limit of 1000000000")
            && err.contains("--max-steps"),
        "{err}"
    );
    assert!(!dir.path().join("sim.csv").exists());
    // The same run is refused by its CSV size once the steps are allowed.
    let o = harness(
        &[
            "simulate",
            "a.fmu",
            "--step",
            "1e-12",
            "--stop-time",
            "1",
            "--max-steps",
            "10000000000000",
            "--output",
            "sim.csv",
        ],
        dir.path(),
        &env,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-output-bytes"), "{}", stderr(&o));
    // run: 10 steps against --max-steps 5, then 11 rows against a 100-byte file.
    let o = harness(
        &["run", "s.toml", "--max-steps", "5", "--output", "x.csv"],
        dir.path(),
        &env,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("10 steps"), "{}", stderr(&o));
    let o = harness(
        &[
            "run",
            "s.toml",
            "--max-output-bytes",
            "100",
            "--output",
            "x.csv",
        ],
        dir.path(),
        &env,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("bytes of CSV output") && err.contains("limit of 100 "),
        "{err}"
    );
    assert!(!dir.path().join("x.csv").exists());
    assert!(
        trace(&trace_file).is_empty(),
        "no FMU was instantiated: {:?}",
        trace(&trace_file)
    );
    // The default limits let the run through.
    let o = harness(&["run", "s.toml", "--output", "x.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn record_every_writes_every_nth_row_and_the_last() {
    let dir = setup(TWO);
    let o = harness(&["run", "s.toml", "--output", "all.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = harness(
        &[
            "run",
            "s.toml",
            "--record-every",
            "3",
            "--output",
            "some.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("wrote some.csv: 5 rows up to t = 1"),
        "{}",
        stderr(&o)
    );
    let (_, all) = read_csv(&dir.path().join("all.csv"));
    let (_, some) = read_csv(&dir.path().join("some.csv"));
    // Rows 0, 3, 6, 9 and the last, 10, each the same as in the full recording.
    let expected: Vec<Vec<f64>> = [0, 3, 6, 9, 10].iter().map(|&i| all[i].clone()).collect();
    assert_eq!(some, expected);
    let o = harness(&["run", "s.toml", "--record-every", "0"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(2));
}

/// Two FMUs whose model descriptions omit `dependencies`, coupled both ways through `x`
/// (which changes only in fmi2DoStep).
const PAIR: &str = r#"
[experiment]
stop = 0.5
step = 0.1

[[fmu]]
name = "a"
path = "a.fmu"
NO_FEEDTHROUGH

[[fmu]]
name = "b"
path = "b.fmu"
NO_FEEDTHROUGH

[[connection]]
from = "a.x"
to = "b.u"

[[connection]]
from = "b.x"
to = "a.u"

[record]
variables = ["a.x", "b.x"]
"#;

#[test]
fn no_feedthrough_lets_gauss_seidel_run_fmus_that_omit_dependencies() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu_without_dependencies(dir.path(), "a");
    support::fake_fmu_without_dependencies(dir.path(), "b");
    // Without the key every output seems to depend on every input: an algebraic loop, and
    // the error names the key.
    std::fs::write(
        dir.path().join("s.toml"),
        PAIR.replace("NO_FEEDTHROUGH", ""),
    )
    .unwrap();
    let (code, first) = run_error(dir.path());
    assert_eq!(code, Some(2));
    assert!(
        first.contains("algebraic loop") && first.contains("no_feedthrough"),
        "{first}"
    );
    std::fs::write(
        dir.path().join("s.toml"),
        PAIR.replace("NO_FEEDTHROUGH", "no_feedthrough = [\"x\"]"),
    )
    .unwrap();
    let o = harness(&["run", "s.toml", "--output", "gs.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("gs.csv"));
    assert_eq!(header, ["time", "a.x", "b.x"]);
    // Gauss-Seidel, a first: a steps with b.x(t_k), then b with the new a.x(t_{k+1});
    // x += k u h with k = 1, both starting at 1.
    let (mut ax, mut bx) = (1.0f64, 1.0f64);
    let mut expected = vec![vec![0.0, ax, bx]];
    for k in 1..=5 {
        ax += 1.0 * bx * 0.1;
        bx += 1.0 * ax * 0.1;
        expected.push(vec![k as f64 * 0.1, ax, bx]);
    }
    assert_eq!(rows, expected);
}

/// An FMI 3.0 FMU that sets terminateSimulation: the rows are kept and the last is at t + h
/// (fmpy's rule; its lastSuccessfulTime, -1 in the fake, is not read); one that returns
/// early, which was not allowed, fails the run with a message that says so, with the status
/// the step had (fmi3OK, fmi3Warning), not the discard whose policy it gets.
#[test]
fn simulate_of_fmi3_ends_at_t_plus_h_after_terminate_and_refuses_an_early_return() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = support::fake_fmu3(dir.path(), "fake3", &[]);
    let run = |behaviour: &str, out: &str| {
        harness(
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--start-values",
                &format!("behaviour={behaviour}"),
                "fail_at=0.25",
                "--output",
                out,
            ],
            dir.path(),
            &[],
        )
    };
    let o = run("2", "t.csv");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("fmi3DoStep from t = 0.2 returned terminateSimulation = true"),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(dir.path().join("t.csv")).unwrap();
    let last = text.lines().last().unwrap();
    assert!(last.starts_with("0.30000000000000004,0 0 0,"), "{text}");
    assert_eq!(
        text.lines().next().unwrap(),
        "\"time\",\"v\",\"y\",\"x\",\"n\",\"positive\""
    );
    for (behaviour, status) in [("3", "fmi3OK"), ("5", "fmi3Warning")] {
        let o = run(behaviour, "e.csv");
        assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
        let err = stderr(&o);
        let first = err.lines().find(|l| l.starts_with("error: ")).unwrap();
        assert_eq!(
            first,
            format!(
                "error: fake3: fmi3DoStep from t = 0.2 returned early (earlyReturn = true) at \
                 lastSuccessfulTime = 0.25 though early return was not allowed; its status was \
                 {status} (results written up to t = 0.2)"
            ),
            "{err}"
        );
    }
}

/// FMUs whose gets return OK but leave the last value unwritten, FMI 2.0 and FMI 3.0: the run
/// fails at the first recorded row with a report that says so, not with a status the FMU did
/// not return.
#[test]
fn simulate_refuses_a_get_that_writes_fewer_values_than_asked() {
    let dir = tempfile::tempdir().unwrap();
    let fmi3 = support::fake_fmu3(dir.path(), "short3", &["SHORT_WRITE"]);
    let so = support::compile(dir.path(), "short2_bin", &["SHORT_WRITE"]);
    let fmi2 = dir.path().join("short2.fmu");
    support::pack(
        &fmi2,
        &support::xml(support::GUID, "fake"),
        Some(&so),
        "fake",
        &[],
    );
    for (fmu, expected) in [
        (
            &fmi3,
            "error: fake3: fmi3Get (record) at t = 0.0: fake3: fmi3GetFloat32 returned fmi3OK but \
             left 1 of the 3 values asked for unwritten (the first at index 2) (no results \
             written)",
        ),
        (
            &fmi2,
            "error: fake: fmi2Get (record) at t = 0.0: fake: fmi2GetReal returned fmi2OK but left \
             1 of the 2 values asked for unwritten (the first at index 1) (no results written)",
        ),
    ] {
        let o = harness(
            &["simulate", fmu.to_str().unwrap(), "--output", "o.csv"],
            dir.path(),
            &[],
        );
        assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
        let err = stderr(&o);
        let first = err.lines().find(|l| l.starts_with("error: ")).unwrap();
        assert_eq!(first, expected, "{err}");
    }
}

/// `harness info` of FMI 3.0 FMUs: version and token, the FMI 3.0 capabilities, every
/// variable with its type and dimensions (sized by structural parameters here), and the
/// outputs' dependencies by name.
#[test]
fn info_shows_fmi3_fmus_with_types_dimensions_and_dependencies() {
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../testdata/reference-fmus-3.0");
    let info = |name: &str| {
        let o = harness(
            &["info", data.join(format!("{name}.fmu")).to_str().unwrap()],
            dir.path(),
            &[],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let text = info("StateSpace");
    for part in [
        "FMI version:  3.0 (binary reports 3.0)",
        "Token:        {D773325B-AB94-4630-BF85-643EB24FCB78}",
        "Binary:       binaries/x86_64-linux/StateSpace.so",
        "fixedInternalStepSize=1.0",
        "structuralParameter",
        "Float64[n,n] = [3,3]",
        "Float64[m] = [3]       1.0 2.0 3.0",
        "  y <- all knowns",
    ] {
        assert!(text.contains(part), "{part:?} not in\n{text}");
    }
    let text = info("Feedthrough");
    for part in [
        "Float32_continuous_input",
        "Enumeration Option",
        "UInt64",
        "Binary_input",
        "666f6f",
        "  Int8_output <- Int8_input",
    ] {
        assert!(text.contains(part), "{part:?} not in\n{text}");
    }
}

/// A system of FMI 3.0 FMUs: the fake runs in `harness run` (its Float64, Int32 and Boolean
/// scalars resolved by name), and one with a token its binary refuses fails with the FMU's
/// own reason among the error's lines.
#[test]
fn run_takes_fmi3_fmus_and_reports_a_refused_token_with_the_fmus_log() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu3(dir.path(), "good", &[]);
    let so = support::compile3(dir.path(), "bad_bin", &[]);
    support::pack3(
        &dir.path().join("bad.fmu"),
        &support::xml3("{other}", "fake3"),
        Some((&so, "x86_64-linux")),
        "fake3",
    );
    let system = |fmu: &str| {
        format!(
            "[experiment]\nstop = 0.3\nstep = 0.1\n\n[[fmu]]\nname = \"f\"\npath = \"{fmu}\"\n\
             [fmu.parameters]\nk = 2.0\n\n[[stimulus]]\ninput = \"f.u\"\nkind = \"constant\"\n\
             value = 1.5\n\n[record]\nvariables = [\"f.y\", \"f.x\", \"f.positive\"]\n"
        )
    };
    std::fs::write(dir.path().join("good.toml"), system("good.fmu")).unwrap();
    std::fs::write(dir.path().join("bad.toml"), system("bad.fmu")).unwrap();
    let o = harness(&["run", "good.toml", "--output", "g.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("g.csv")).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "\"time\",\"f.y\",\"f.x\",\"f.positive\""
    );
    assert_eq!(
        text.lines().last().unwrap(),
        "0.30000000000000004,3.0,0.45000000000000007,1"
    );
    let o = harness(&["run", "bad.toml", "--output", "b.csv"], dir.path(), &[]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("fmi3InstantiateCoSimulation returned NULL"),
        "{e}"
    );
    assert!(
        e.contains("log: [f] fmi3Error logStatusError: wrong instantiationToken"),
        "{e}"
    );
}

/// Connections between an FMI 3.0 and an FMI 2.0 FMU: Float64 meets Real; other types (a
/// Boolean, the Float32 array `v`) are refused naming both ends and their types.
#[test]
fn connections_between_fmi3_and_fmi2_fmus_follow_the_type_rules() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu3(dir.path(), "three", &[]);
    support::fake_fmu(dir.path(), "two");
    let system = |from: &str| {
        format!(
            "[experiment]\nstop = 0.2\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"three.fmu\"\n\n\
             [[fmu]]\nname = \"b\"\npath = \"two.fmu\"\n\n[[connection]]\nfrom = \"a.{from}\"\n\
             to = \"b.u\"\n\n[record]\nvariables = [\"b.y\"]\n"
        )
    };
    let run = |from: &str| {
        let file = format!("{from}.toml");
        std::fs::write(dir.path().join(&file), system(from)).unwrap();
        harness(&["run", &file, "--output", "o.csv"], dir.path(), &[])
    };
    let o = run("y");
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run("positive");
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("type mismatch, a.positive is Boolean but b.u is Real"),
        "{}",
        stderr(&o)
    );
    let o = run("v");
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("type mismatch, a.v is Float32[3] but b.u is Real"),
        "{}",
        stderr(&o)
    );
}

/// An FMI 3.0 FMU that logs with a NULL instanceEnvironment: its lines are printed as
/// unattributed, naming the FMU whose call was in progress, as FMI 2.0's are; the run goes on.
#[test]
fn an_fmi3_log_line_with_a_null_environment_is_reported_as_unattributed() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = support::fake_fmu3(dir.path(), "null_env", &["LOG_NULL_ENV"]);
    let o = harness(
        &["simulate", fmu.to_str().unwrap(), "--output", "n.csv"],
        dir.path(),
        &[],
    );
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("unattributed log message from FMU ")
            && err.contains(
                "null_env.fmu (its instanceEnvironment 0x0 is not one this importer passed)"
            )
            && err.contains("fmi3OK logEvents: step 0"),
        "{err}"
    );
}
