//! The harness on real FMUs: this project's controller and plant (packaged by
//! `cargo xtask package` into `FSIC_FMU_DIR`, default `target/fmu`), compared with fmpy, and a
//! third-party FMU built here with PythonFMU. The Python side runs with `FSIC_PYTHON` (default
//! `.venv/bin/python`, the environment `cargo xtask test` creates, with fmpy and pythonfmu).
//! Nothing here is skipped: a missing FMU or interpreter fails the test with what to run.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use param_table::vocabulary::{PlantModel, QMode};
use support::{harness, read_csv, stderr};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn fmu(name: &str) -> PathBuf {
    let dir = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target/fmu"));
    let path = dir.join(format!("{name}.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: run `cargo xtask package` (or set FSIC_FMU_DIR to the directory of the \
         packaged FMUs)",
        path.display()
    );
    std::fs::canonicalize(path).unwrap()
}

fn python() -> PathBuf {
    let python = std::env::var_os("FSIC_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".venv/bin/python"));
    assert!(
        python.is_file(),
        "{} is missing: run `cargo xtask test` once to create the Python environment (or set \
         FSIC_PYTHON to an interpreter with fmpy 0.3.32 and pythonfmu 0.7.0)",
        python.display()
    );
    python
}

fn run_python(args: &[&str], cwd: &Path) -> String {
    let out = Command::new(python())
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "python {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A shipped scenario with its FMU paths pointed at the FMUs under test.
fn scenario(dir: &Path, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios").join(name)).unwrap();
    let controller = fmu("fsic_controller");
    let plant = fmu("joint_plant");
    let text = text
        .replace(
            "\"../target/fmu/fsic_controller.fmu\"",
            &format!("{:?}", controller.display().to_string()),
        )
        .replace(
            "\"../target/fmu/joint_plant.fmu\"",
            &format!("{:?}", plant.display().to_string()),
        );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Amplitude of the sine of frequency `f` in `y(t)` by least squares on
/// `a sin(w t) + b cos(w t) + c` over the samples with `t >= from`.
fn sine_amplitude(t: &[f64], y: &[f64], f: f64, from: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f;
    let mut n = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (&ti, &yi) in t.iter().zip(y).filter(|(ti, _)| **ti >= from) {
        let basis = [(w * ti).sin(), (w * ti).cos(), 1.0];
        for i in 0..3 {
            r[i] += basis[i] * yi;
            for j in 0..3 {
                n[i][j] += basis[i] * basis[j];
            }
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&n);
    let solve = |col: usize| {
        let mut m = n;
        for i in 0..3 {
            m[i][col] = r[i];
        }
        det(&m) / d
    };
    solve(0).hypot(solve(1))
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let j = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[j]).collect()
}

#[test]
fn the_compliance_scenario_reproduces_the_oracle_and_repeats_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let path = scenario(dir.path(), "compliance.toml");
    let path = path.to_str().unwrap();
    // q_mode: 0 = none (PD only), 1 = conventional DOB, 2 = FSIC (the default).
    for (q_mode, name, oracle) in [
        (2, "fsic", 0.3263),
        (0, "none", 0.2516),
        (1, "conventional", 0.03325),
    ] {
        let out = format!("{name}.csv");
        let set = format!("controller.q_mode={q_mode}");
        let o = harness(
            &["run", path, "--set", &set, "--output", &out],
            dir.path(),
            &[],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let (header, rows) = read_csv(&dir.path().join(&out));
        let t = column(&header, &rows, "time");
        let theta = column(&header, &rows, "plant.theta");
        // |Y/D| at 0.4 Hz (FSIC-MATH section 4), amplitude of theta over 0.5 N m.
        let compliance = sine_amplitude(&t, &theta, 0.4, 10.0) / 0.5;
        assert!(
            (compliance / oracle - 1.0).abs() < 0.02,
            "{name}: |Y/D| = {compliance}, oracle {oracle}"
        );
    }
    let o = harness(&["run", path, "--output", "again.csv"], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("fsic.csv")).unwrap(),
        std::fs::read(dir.path().join("again.csv")).unwrap(),
        "two runs of the same scenario give byte-identical files"
    );
}

#[test]
fn the_tracking_scenario_tracks_with_feedforward() {
    let dir = tempfile::tempdir().unwrap();
    let path = scenario(dir.path(), "tracking.toml");
    let path = path.to_str().unwrap();
    for (feedforward, oracle) in [("true", 0.0007), ("false", 0.0420)] {
        let out = format!("ff_{feedforward}.csv");
        let set = format!("controller.feedforward={feedforward}");
        let o = harness(
            &["run", path, "--set", &set, "--output", &out],
            dir.path(),
            &[],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let (header, rows) = read_csv(&dir.path().join(&out));
        let t = column(&header, &rows, "time");
        let e = column(&header, &rows, "controller.error");
        // |e/r| at 0.4 Hz for a 0.5 rad reference (FSIC-MATH section 6).
        let ratio = sine_amplitude(&t, &e, 0.4, 10.0) / 0.5;
        assert!(
            (ratio / oracle - 1.0).abs() < 0.1,
            "feedforward {feedforward}: |e/r| = {ratio}, oracle {oracle}"
        );
    }
}

/// Runs the loop (`closed_loop::Loop`, with sines on both inputs) in the harness and in Python
/// with fmpy's FMU2Slave; every value agrees to 1e-12 (relative to max(1, |value|)). `q_mode`
/// and `model` are the Integer mode parameters.
fn compare_closed_loop(algorithm: &str, q_mode: i32, model: i32) {
    let dir = tempfile::tempdir().unwrap();
    let controller = fmu("fsic_controller");
    let plant = fmu("joint_plant");
    let steps = 3000;
    let step = closed_loop::STEP;
    let scenario = closed_loop::Loop {
        q_mode: QMode::try_from(q_mode).unwrap(),
        model: PlantModel::try_from(model).unwrap(),
        algorithm: algorithm.parse().unwrap(),
        stop: steps as f64 * step,
        theta_ref: closed_loop::sine(0.5, 0.7),
        tau_ext: closed_loop::sine(0.5, 2.0),
        record: [
            "plant.theta",
            "plant.theta_link",
            "plant.omega",
            "controller.tau",
            "controller.d_hat",
            "controller.u_fb",
            "controller.saturated",
        ]
        .map(String::from)
        .to_vec(),
        ..closed_loop::Loop::new(&controller, &plant)
    }
    .to_toml();
    std::fs::write(dir.path().join("loop.toml"), scenario).unwrap();
    let o = harness(
        &["run", "loop.toml", "--output", "harness.csv"],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/closed_loop.py");
    let q = q_mode.to_string();
    let m = model.to_string();
    run_python(
        &[
            script.to_str().unwrap(),
            controller.to_str().unwrap(),
            plant.to_str().unwrap(),
            algorithm,
            &step.to_string(),
            &steps.to_string(),
            &q,
            &m,
            "0.5",
            "0.7",
            "0.5",
            "2.0",
            "fmpy.csv",
        ],
        dir.path(),
    );
    let (h_header, h_rows) = read_csv(&dir.path().join("harness.csv"));
    let (p_header, p_rows) = read_csv(&dir.path().join("fmpy.csv"));
    assert_eq!(h_header, p_header);
    assert_eq!(h_rows.len(), steps + 1);
    assert_eq!(h_rows.len(), p_rows.len());
    let mut moved = 0.0f64;
    for (k, (a, b)) in h_rows.iter().zip(&p_rows).enumerate() {
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                "{algorithm}/{q_mode}/{model}: row {k}, {}: harness {x}, fmpy {y}",
                h_header[j]
            );
        }
        moved = moved.max(a[1].abs());
    }
    assert!(moved > 1e-3, "the loop moved (max |theta| = {moved})");
}

#[test]
fn the_closed_loop_equals_fmpy_under_gauss_seidel() {
    // FSIC on the two-inertia plant.
    compare_closed_loop("gauss-seidel", 2, 1);
}

#[test]
fn the_closed_loop_equals_fmpy_under_jacobi() {
    // The conventional DOB on the rigid plant.
    compare_closed_loop("jacobi", 1, 0);
}

#[test]
fn simulate_equals_fmpy_simulate_on_the_plant() {
    let dir = tempfile::tempdir().unwrap();
    let plant = fmu("joint_plant");
    // Irregular input times, none repeated, past the stop time.
    let mut input = String::from("\"time\",\"tau\",\"tau_ext\"\n");
    for i in 0..=90 {
        let t = i as f64 * 0.0137;
        let tau = 2.0 * (2.0 * std::f64::consts::PI * 1.3 * t).sin();
        let tau_ext = 0.3 * (2.0 * std::f64::consts::PI * 0.4 * t).cos();
        input.push_str(&format!("{t:?},{tau:?},{tau_ext:?}\n"));
    }
    std::fs::write(dir.path().join("in.csv"), input).unwrap();
    let model = "1".to_string(); // two-inertia
    let o = harness(
        &[
            "simulate",
            plant.to_str().unwrap(),
            "--input-file",
            "in.csv",
            "--step",
            "0.001",
            "--stop-time",
            "1.2",
            "--start-values",
            &format!("model={model}"),
            "--output",
            "harness.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    run_python(
        &[
            "-m",
            "fmpy",
            "simulate",
            plant.to_str().unwrap(),
            "--input-file",
            "in.csv",
            "--output-interval",
            "0.001",
            "--stop-time",
            "1.2",
            "--start-values",
            "model",
            &model,
            "--output-file",
            "fmpy.csv",
        ],
        dir.path(),
    );
    let (h_header, h_rows) = read_csv(&dir.path().join("harness.csv"));
    let (p_header, p_rows) = read_csv(&dir.path().join("fmpy.csv"));
    assert_eq!(h_header, p_header, "the same columns in the same order");
    assert_eq!(h_rows.len(), p_rows.len());
    assert_eq!(h_rows.len(), 1201);
    for (j, name) in h_header.iter().enumerate() {
        let scale = h_rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        for (k, (a, b)) in h_rows.iter().zip(&p_rows).enumerate() {
            assert!(
                (a[j] - b[j]).abs() <= 1e-9 * a[j].abs().max(b[j].abs()).max(1e-6 * scale),
                "row {k}, {name}: harness {}, fmpy {}",
                a[j],
                b[j]
            );
        }
    }
}

const GAIN_PY: &str = r#"
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Gain(Fmi2Slave):
    description = "y = k u; x integrates k u"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k = 2.0
        self.u = 0.0
        self.y = 0.0
        self.x = 0.0
        self.register_variable(Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(Real("x", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.x += self.k * self.u * step_size
        self.y = self.k * self.u
        return True
"#;

/// Builds the PythonFMU test FMU; returns it with the environment its binary needs.
fn pythonfmu_gain(dir: &Path) -> (PathBuf, Vec<(&'static str, PathBuf)>) {
    std::fs::write(dir.join("gain.py"), GAIN_PY).unwrap();
    run_python(
        &["-m", "pythonfmu", "build", "-f", "gain.py", "-d", "."],
        dir,
    );
    let libpython = run_python(
        &[
            "-c",
            "import os, sysconfig; print(os.path.join(sysconfig.get_config_var('LIBDIR'), \
             sysconfig.get_config_var('LDLIBRARY')))",
        ],
        dir,
    );
    let site = run_python(
        &["-c", "import site; print(site.getsitepackages()[0])"],
        dir,
    );
    (
        dir.join("Gain.fmu"),
        vec![
            ("LD_PRELOAD", PathBuf::from(libpython.trim())),
            ("PYTHONPATH", PathBuf::from(site.trim())),
        ],
    )
}

#[test]
fn a_pythonfmu_fmu_runs_under_simulate_and_run() {
    let dir = tempfile::tempdir().unwrap();
    let (gain, env) = pythonfmu_gain(dir.path());
    let env: Vec<(&str, &Path)> = env.iter().map(|(k, v)| (*k, v.as_path())).collect();

    std::fs::write(dir.path().join("in.csv"), "\"time\",\"u\"\n0,1\n1,3\n").unwrap();
    let o = harness(
        &[
            "simulate",
            gain.to_str().unwrap(),
            "--input-file",
            "in.csv",
            "--step",
            "0.25",
            "--stop-time",
            "1",
            "--output",
            "sim.csv",
        ],
        dir.path(),
        &env,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // PythonFMU omits the outputs from InitialUnknowns: tolerated with a warning.
    assert!(stderr(&o).contains("InitialUnknowns"), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("sim.csv"));
    assert_eq!(header, ["time", "y", "x"]);
    // u(t_k) = 1 + 2 t_k; y = 2 u(t_k); x += 2 u(t_k) 0.25, as do_step defines them.
    let expected = [
        [0.0, 0.0, 0.0],
        [0.25, 2.0, 0.5],
        [0.5, 3.0, 1.25],
        [0.75, 4.0, 2.25],
        [1.0, 5.0, 3.5],
    ];
    for (row, want) in rows.iter().zip(expected) {
        assert_eq!(row[..], want[..]);
    }

    let scenario = format!(
        r#"
[experiment]
stop = 1.0
step = 0.5

[[fmu]]
name = "first"
path = {gain:?}

[[fmu]]
name = "second"
path = {gain:?}
[fmu.parameters]
k = 3.0

[[connection]]
from = "first.y"
to = "second.u"

[[stimulus]]
input = "first.u"
kind = "constant"
value = 1.0
"#,
        gain = gain.display().to_string()
    );
    std::fs::write(dir.path().join("two.toml"), scenario).unwrap();
    let o = harness(
        &["run", "two.toml", "--output", "run.csv"],
        dir.path(),
        &env,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.path().join("run.csv"));
    assert_eq!(
        header,
        ["time", "first.y", "first.x", "second.y", "second.x"]
    );
    // first: y = 2, x = 2 t; second (Gauss-Seidel, after first): u = 2, y = 6, x = 6 t.
    assert_eq!(rows[1], [0.5, 2.0, 1.0, 6.0, 3.0]);
    assert_eq!(rows[2], [1.0, 2.0, 2.0, 6.0, 6.0]);

    // Without libpython in the process the binary cannot load, and the error says why.
    let o = harness(&["run", "two.toml"], dir.path(), &[]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("LD_PRELOAD"), "{}", stderr(&o));
    // `info` still shows the model, and says what the binary needs.
    let o = harness(&["info", gain.to_str().unwrap()], dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("Generated by: PythonFMU 0.7.0"), "{out}");
    assert!(
        out.contains("not loadable") && out.contains("LD_PRELOAD"),
        "{out}"
    );
}

/// `harness simulate` and `fmpy simulate` on one FMU, with default options: the two files.
fn simulate_both(fmu: &Path) -> (String, String) {
    simulate_both_with(fmu, &[], &[])
}

/// The same with options of each (`ours` in the harness's spelling, `theirs` in fmpy's).
fn simulate_both_with(fmu: &Path, ours: &[&str], theirs: &[&str]) -> (String, String) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["simulate", fmu.to_str().unwrap(), "--output", "harness.csv"];
    args.extend_from_slice(ours);
    let o = harness(&args, dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut args = vec![
        "-m",
        "fmpy",
        "simulate",
        fmu.to_str().unwrap(),
        "--output-file",
        "fmpy.csv",
    ];
    args.extend_from_slice(theirs);
    run_python(&args, dir.path());
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    (read("harness.csv"), read("fmpy.csv"))
}

/// The four FMI 3.0 Reference FMUs: every value type (Feedthrough, whose columns fmpy groups
/// by type, with its Boolean as False and its Float32s as numpy writes them), arrays
/// (StateSpace, one column of space-separated elements), an alias and the output interval of
/// fixedInternalStepSize (BouncingBall), byte for byte as fmpy writes them.
#[test]
fn simulate_equals_fmpy_simulate_byte_for_byte_on_the_fmi3_reference_fmus() {
    let data = root().join("testdata/reference-fmus-3.0");
    for name in ["BouncingBall", "Dahlquist", "Feedthrough", "StateSpace"] {
        let (ours, theirs) = simulate_both(&data.join(format!("{name}.fmu")));
        assert_eq!(ours, theirs, "{name}");
        assert!(ours.lines().count() > 10, "{name}");
    }
    // Start values of several types, the largest UInt64 included, and an output grid of
    // options.
    let (ours, theirs) = simulate_both_with(
        &data.join("Feedthrough.fmu"),
        &[
            "--start-values",
            "Float64_continuous_input=2.5",
            "Int8_input=-3",
            "Float32_continuous_input=0.1",
            "UInt64_input=18446744073709551615",
        ],
        &[
            "--start-values",
            "Float64_continuous_input",
            "2.5",
            "Int8_input",
            "-3",
            "Float32_continuous_input",
            "0.1",
            "UInt64_input",
            "18446744073709551615",
        ],
    );
    assert_eq!(ours, theirs, "Feedthrough with start values");
    assert!(ours.contains(",-3,") && ours.contains(",18446744073709551615,"));
    let (ours, theirs) = simulate_both_with(
        &data.join("BouncingBall.fmu"),
        &["--stop-time", "1.3", "--step", "0.03"],
        &["--stop-time", "1.3", "--output-interval", "0.03"],
    );
    assert_eq!(ours, theirs, "BouncingBall on a grid of options");
}

/// An input file of Feedthrough's scalar inputs of every numeric type and Boolean, rows
/// from t = 0.25 (before it the first row holds) to 1.5 (after it the last row holds), with
/// repeated times at 0.33 and 0.91 (thrice): fractional integers, which numpy's cast
/// truncates, and Booleans of 0.5 and -2, which are true.
const FEEDTHROUGH_INPUT: &str = r#""time","Float32_continuous_input","Float32_discrete_input","Float64_continuous_input","Float64_discrete_input","Int8_input","UInt8_input","Int16_input","UInt16_input","Int32_input","UInt32_input","Int64_input","UInt64_input","Boolean_input","Enumeration_input"
0.25,-1.5722122374486518,0.26537535177571137,-0.7802690007115247,0.6235202315771669,25.144060821610807,13.105771847962622,-2893,59560,798451156,2015337560,-2098889381569229,7154141955770544,1,1
0.33,0.8091639497111309,2.20827184285978,0.13908726229980806,1.4475111372089415,34.282295073918505,12.806287645399461,1842,2804,-353032625,3350403033,700100566528352,6982538266009656,-2,2
0.33,1.3687558383155807,0.46145798763428836,2.7845625103527336,-2.1951053345710045,-26.89606830857052,7.177326285792662,1054,14220,-445989537,2886395106,6166272954862991,7342236220484276,1,2
0.47,1.0918928198098001,2.573673607200102,2.138403398380534,2.945937869212891,34.254708432503634,32.61992439421395,-327,35505,942819827,2456530607,-5257471317702770,4811375152137274,0.5,1
0.77,-2.619236537128624,2.1236549305360812,2.938836089529488,-2.46889144134163,60.11906425150039,82.09236546918177,-1765,1318,-368873349,1834559884,5951861606550422,2142226061568225,0,1
0.91,-0.7331713861924198,0.5182505844959975,0.30510864619487377,2.531294032065678,-44.18530090835635,47.19031154887221,-2705,20294,-984467814,330586681,-7876697137633619,3555773140095144,-2,2
0.91,0.6628027378040491,-2.062806053918612,-2.7453850516727747,2.206674203566334,-37.233896016781664,191.731885281691,94,24690,-11277841,3736155642,4906869225390276,1847787527060387,0.5,2
0.91,0.8057424599071403,1.2937283026115125,2.618615417231032,-0.37532544235301124,-48.35342538188803,60.5986275500513,-224,750,693068514,1783314825,-8284719978660531,1082310856139026,0.5,2
1.23,-0.88250485006207,2.504031584527059,0.6531835067398957,-1.3264535335585053,-2.0994260576628676,117.87539133515477,2537,1392,-207224566,1078561971,7433178042243423,5765064170204903,1,2
1.5,-1.8885237285791048,1.5486427710572164,2.0630456773469525,-1.4151765122829094,57.46038314276984,20.974345165898512,-2780,37306,468305114,3157544779,2162327619422942,4008885966910425,0.5,1
"#;

/// `harness simulate --input-file` and `fmpy simulate --input-file` on FMI 3.0 FMUs, byte for
/// byte: Feedthrough (every scalar type; its variable step makes the repeated times and the
/// discrete changes communication points; on a grid of 0.013, off the rows, the Float32
/// input is interpolated between values rounded to Float32, as numpy's table holds them;
/// from a start time that is a repeated time, initialised with the values before the event),
/// and our controller, whose theta_ref and theta are continuous inputs, Kp a tunable Float64
/// and feedforward a tunable Boolean, both held, on a fixed step.
#[test]
fn simulate_applies_an_fmi3_input_file_as_fmpy_does_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("feedthrough.csv");
    std::fs::write(&input, FEEDTHROUGH_INPUT).unwrap();
    let input = input.to_str().unwrap();
    let feedthrough = root().join("testdata/reference-fmus-3.0/Feedthrough.fmu");
    let (ours, theirs) = simulate_both_with(
        &feedthrough,
        &["--input-file", input],
        &["--input-file", input],
    );
    assert_eq!(ours, theirs, "Feedthrough");
    // The events are rows of their own.
    assert!(
        ours.contains("\n0.33,") && ours.contains("\n0.77,"),
        "{ours}"
    );
    let (ours, theirs) = simulate_both_with(
        &feedthrough,
        &["--input-file", input, "--step", "0.013"],
        &["--input-file", input, "--output-interval", "0.013"],
    );
    assert_eq!(ours, theirs, "Feedthrough on a grid of 0.013");
    // Starting at a repeated time: in initialisation mode fmpy sets the values before the
    // event (the row at the start shows them), the first step the values after it.
    let (ours, theirs) = simulate_both_with(
        &feedthrough,
        &["--input-file", input, "--start-time", "0.33"],
        &["--input-file", input, "--start-time", "0.33"],
    );
    assert_eq!(ours, theirs, "Feedthrough from t = 0.33");
    assert!(ours.contains("\n0.33,0.8091639,"), "{ours}");

    let controller_input = dir.path().join("controller.csv");
    std::fs::write(
        &controller_input,
        "time,theta_ref,theta,Kp,feedforward\n0,0,0,3,1\n0.1,0.5,0.01,3,1\n0.1,1.0,0.02,5,1\n\
         0.2,1.0,0.3,5,0\n0.35,0.2,0.4,4.5,0\n",
    )
    .unwrap();
    let controller_input = controller_input.to_str().unwrap();
    let (ours, theirs) = simulate_both_with(
        &fmu("fmi3/fsic_controller"),
        &["--input-file", controller_input, "--stop-time", "0.5"],
        &["--input-file", controller_input, "--stop-time", "0.5"],
    );
    assert_eq!(ours, theirs, "fmi3/fsic_controller");
    assert_eq!(ours.lines().count(), 502);
}

/// Our FMI 3.0 FMUs, and the FMI 2.0 controller, whose Boolean `saturated` fmpy writes as
/// False/True.
#[test]
fn simulate_equals_fmpy_simulate_byte_for_byte_on_our_fmi3_fmus_and_booleans_of_fmi2() {
    for name in [
        "fmi3/fsic_controller",
        "fmi3/joint_plant",
        "fsic_controller",
    ] {
        let (ours, theirs) = simulate_both(&fmu(name));
        assert_eq!(ours, theirs, "{name}");
    }
    let (ours, _) = simulate_both(&fmu("fsic_controller"));
    assert!(
        ours.lines().nth(1).unwrap().ends_with(",False"),
        "{ours:.200}"
    );
}

/// The compliance scenario over 2 s with the given controller and plant FMUs, algorithm and
/// plant model: the CSV `harness run` writes.
fn loop_csv(controller: &Path, plant: &Path, algorithm: &str, model: u8) -> String {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/compliance.toml"))
        .unwrap()
        .replace(
            "\"../target/fmu/fsic_controller.fmu\"",
            &format!("{:?}", controller.display().to_string()),
        )
        .replace(
            "\"../target/fmu/joint_plant.fmu\"",
            &format!("{:?}", plant.display().to_string()),
        )
        .replace("stop = 20.0", "stop = 2.0")
        .replace(
            "algorithm = \"gauss-seidel\"",
            &format!("algorithm = \"{algorithm}\""),
        );
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let o = harness(
        &[
            "run",
            "s.toml",
            "--set",
            &format!("plant.model={model}"),
            "--output",
            "out.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::read_to_string(dir.path().join("out.csv")).unwrap()
}

/// Our FMI 3.0 pair, and one FMI 2.0 and one FMI 3.0 FMU either way round, give the FMI 2.0
/// loop's CSV byte for byte, under both algorithms and for both plant models.
#[test]
fn fmi3_and_mixed_closed_loops_equal_the_fmi2_loop_byte_for_byte() {
    let (c2, p2) = (fmu("fsic_controller"), fmu("joint_plant"));
    let (c3, p3) = (fmu("fmi3/fsic_controller"), fmu("fmi3/joint_plant"));
    for algorithm in ["gauss-seidel", "jacobi"] {
        for model in [0, 1] {
            let reference = loop_csv(&c2, &p2, algorithm, model);
            assert_eq!(reference.lines().count(), 2002);
            for (c, p, what) in [(&c3, &p3, "3+3"), (&c3, &p2, "3+2"), (&c2, &p3, "2+3")] {
                assert!(
                    loop_csv(c, p, algorithm, model) == reference,
                    "{what} {algorithm} model {model}"
                );
            }
        }
    }
}

/// An SSP whose components are our FMI 3.0 FMUs, written by `harness export-ssp` from the
/// compliance scenario, runs as the same SSP of the FMI 2.0 FMUs does, byte for byte.
#[test]
fn an_ssp_of_fmi3_components_runs_as_the_ssp_of_their_fmi2_twins() {
    let dir = tempfile::tempdir().unwrap();
    let csv_of = |controller: &Path, plant: &Path, tag: &str| {
        let text = std::fs::read_to_string(root().join("scenarios/compliance.toml"))
            .unwrap()
            .replace(
                "\"../target/fmu/fsic_controller.fmu\"",
                &format!("{:?}", controller.display().to_string()),
            )
            .replace(
                "\"../target/fmu/joint_plant.fmu\"",
                &format!("{:?}", plant.display().to_string()),
            )
            .replace("stop = 20.0", "stop = 1.0");
        let toml = format!("{tag}.toml");
        let ssp = format!("{tag}.ssp");
        let csv = format!("{tag}.csv");
        std::fs::write(dir.path().join(&toml), text).unwrap();
        let o = harness(
            &["export-ssp", &toml, &ssp, "--drop-stimuli"],
            dir.path(),
            &[],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let o = harness(&["run", &ssp, "--output", &csv], dir.path(), &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(dir.path().join(&csv)).unwrap()
    };
    let fmi2 = csv_of(&fmu("fsic_controller"), &fmu("joint_plant"), "two");
    let fmi3 = csv_of(
        &fmu("fmi3/fsic_controller"),
        &fmu("fmi3/joint_plant"),
        "three",
    );
    assert_eq!(fmi2.lines().count(), 1002);
    assert!(fmi3 == fmi2, "the FMI 3.0 SSP's CSV differs");
}
