//! The proof that the C library is the FMU's control law: a C program (`tests/c/closed_loop.c`)
//! links the static library and runs the closed loop against the plant FMU's binary (dlopen,
//! Gauss-Seidel, controller first), and its `theta` and every output of the controller (`tau`,
//! `d_hat`, `omega_hat`, `error`, `u_fb`, `u_ff`, `saturated`) equal those of `harness run` on
//! the packaged FMU pair bit for bit at every step over 10 s, for both plant models, every
//! `q_mode`, and both builds of the library (with `std`, and the firmware build: `no_std`,
//! `panic = "abort"`). The excitation is that of `tests/tests/closed_loop.rs`: `theta0 =
//! 0.05` rad on the plant, a `theta_ref` step of 0.1 rad at 1 s, a 0.5 N m `tau_ext` sine at
//! 0.4 Hz. The program also prints the library's build id, which must be the controller FMU's.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use cosim::signal::Signal;
use fsic::QMode;
use param_table::vocabulary::PlantModel;
use support::{Build, BUILDS};

const STEPS: usize = 10_000;
/// The loop's step, the controller's `Ts`.
const H: f64 = closed_loop::STEP;
/// The recorded columns, in the order the C program prints them.
const COLUMNS: [&str; 8] = [
    "plant.theta",
    "controller.tau",
    "controller.d_hat",
    "controller.omega_hat",
    "controller.error",
    "controller.u_fb",
    "controller.u_ff",
    "controller.saturated",
];

/// One recorded step: the eight columns, Booleans as 0 or 1.
type Row = [f64; 8];

/// The plant FMU unpacked once: its binary, resources URI, GUID and the value references the
/// C program needs.
struct Plant {
    _dir: tempfile::TempDir,
    so: PathBuf,
    uri: String,
    guid: String,
    vrs: String,
}

fn plant() -> &'static Plant {
    static PLANT: OnceLock<Plant> = OnceLock::new();
    PLANT.get_or_init(|| {
        let fmu = support::fmu("joint_plant");
        let dir = tempfile::tempdir().unwrap();
        zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap())
            .unwrap()
            .extract(dir.path())
            .unwrap();
        let md = support::model_description(&fmu);
        let vr = |name: &str| {
            md.model_variables
                .iter()
                .find(|v| v.name == name)
                .unwrap_or_else(|| panic!("the plant has no {name}"))
                .value_reference
                .to_string()
        };
        let id = &md.co_simulation.as_ref().unwrap().model_identifier;
        Plant {
            so: dir.path().join(format!("binaries/linux64/{id}.so")),
            uri: format!("file://{}", dir.path().join("resources").display()),
            guid: md.guid.clone(),
            vrs: ["tau", "tau_ext", "theta", "model", "theta0"]
                .map(vr)
                .join(" "),
            _dir: dir,
        }
    })
}

/// The C program linked with `build`, compiled once.
fn program(build: Build) -> &'static Path {
    static PROGRAMS: [OnceLock<(tempfile::TempDir, PathBuf)>; 2] =
        [OnceLock::new(), OnceLock::new()];
    let (_, exe) = PROGRAMS[build as usize].get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let exe = dir.path().join("closed_loop");
        support::compile(&[support::c_source("closed_loop.c")], build, &exe);
        (dir, exe)
    });
    exe
}

fn parse_row(fields: &[&str], what: &str) -> Row {
    assert_eq!(fields.len(), 8, "{what}: {fields:?}");
    fields
        .iter()
        .map(|f| match *f {
            "true" => 1.0,
            "false" => 0.0,
            f => f.parse().unwrap_or_else(|_| panic!("{what}: {f:?}")),
        })
        .collect::<Vec<f64>>()
        .try_into()
        .unwrap()
}

/// The C loop of `build`: its build id line and one row per step.
fn c_loop(build: Build, model: i32, q_mode: QMode) -> (String, Vec<Row>) {
    let p = plant();
    let out = support::run(
        Command::new(program(build))
            .arg(&p.so)
            .arg(&p.uri)
            .arg(&p.guid)
            .args([
                model.to_string(),
                q_mode.code().to_string(),
                STEPS.to_string(),
            ])
            .env("FSIC_PLANT_VRS", &p.vrs),
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let id = lines.next().unwrap().strip_prefix("build_id ").unwrap();
    let rows = lines
        .map(|l| parse_row(&l.split(' ').collect::<Vec<_>>(), "C loop"))
        .collect();
    (id.to_string(), rows)
}

/// `harness run` on the packaged FMU pair: the same loop as a scenario (`closed_loop::Loop`,
/// Gauss-Seidel, controller first).
fn harness(model: i32, q_mode: QMode) -> Vec<Row> {
    let dir = tempfile::tempdir().unwrap();
    let scenario = closed_loop::Loop {
        q_mode,
        model: PlantModel::try_from(model).unwrap(),
        stop: STEPS as f64 * H,
        theta_ref: Signal::Step {
            time: 1.0,
            before: 0.0,
            after: 0.1,
        },
        tau_ext: closed_loop::sine(0.5, 0.4),
        plant_params: vec![("theta0".into(), 0.05.into())],
        record: COLUMNS.map(String::from).to_vec(),
        ..closed_loop::Loop::new(support::fmu("fsic_controller"), support::fmu("joint_plant"))
    }
    .to_toml();
    let path = dir.path().join("loop.toml");
    std::fs::write(&path, scenario).unwrap();
    let csv = dir.path().join("loop.csv");
    support::run(
        Command::new(support::harness_exe())
            .arg("run")
            .arg(&path)
            .arg("--output")
            .arg(&csv),
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.trim_matches('"'))
        .collect();
    let at: Vec<usize> = COLUMNS
        .iter()
        .map(|c| header.iter().position(|h| h == c).unwrap())
        .collect();
    let rows: Vec<Row> = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            parse_row(&at.iter().map(|&i| cells[i]).collect::<Vec<_>>(), "harness")
        })
        .collect();
    assert_eq!(rows.len(), STEPS + 1, "one row at t0, then one per step");
    rows[1..].to_vec()
}

/// The controller FMU's build id, from its `generationTool`.
fn fmu_build_id() -> String {
    let md = support::model_description(&support::fmu("fsic_controller"));
    let tool = md.generation_tool.unwrap();
    build_id::generation_tool::build_id_of(&tool)
        .unwrap_or_else(|| panic!("generationTool {tool:?} names no build id"))
        .to_string()
}

fn check(model: i32) {
    let fmu_id = fmu_build_id();
    assert_eq!(fmu_id, fsic::BUILD_ID, "the FMUs are not of these sources");
    for q_mode in QMode::ALL {
        let cosim = harness(model, q_mode);
        for build in BUILDS {
            let (id, c) = c_loop(build, model, q_mode);
            assert_eq!(id, fmu_id, "{build:?}: the library's build id");
            assert_eq!(c.len(), STEPS);
            for (k, (c, f)) in c.iter().zip(&cosim).enumerate() {
                for (j, column) in COLUMNS.iter().enumerate() {
                    assert_eq!(
                        c[j].to_bits(),
                        f[j].to_bits(),
                        "model {model}, {q_mode:?}, {build:?}: {column} at step {k} (t = {} s): \
                         C {}, harness {}",
                        (k + 1) as f64 * H,
                        c[j],
                        f[j]
                    );
                }
            }
        }
        // The loop was excited: the push and the step moved the joint and the command.
        let swing = cosim
            .iter()
            .map(|r| (r[0] - 0.05).abs())
            .fold(0.0, f64::max);
        let tau = cosim.iter().map(|r| r[1].abs()).fold(0.0, f64::max);
        assert!(
            swing > 1e-3 && tau > 0.1,
            "model {model}, {q_mode:?}: swing {swing}, tau {tau}"
        );
    }
}

#[test]
fn rigid_plant_every_q_mode() {
    check(0);
}

#[test]
fn two_inertia_plant_every_q_mode() {
    check(1);
}
