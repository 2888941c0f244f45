//! The closed loop of the two maths crates called in process (no FMI at all, see
//! `direct_loop`) is bit-identical to the co-simulated loop of the packaged
//! `.fmu` files run by the harness: `theta` and `tau` at every step over 10 s, for the rigid
//! (`model = 0`) and the two-inertia plant (`model = 1`), under Gauss-Seidel and Jacobi.
//!
//! The excitation: `theta0 = 0.05` rad on the plant, a `theta_ref` step of 0.1 rad at 1 s, and
//! a 0.5 N m `tau_ext` sine at 0.4 Hz. The FMUs are looked up in `$FSIC_FMU_DIR` (set by
//! `cargo xtask test`), else in `<workspace>/target/fmu`.

use std::path::PathBuf;

use cosim::signal::Signal;
use direct_loop::{Algorithm, Excitation, Sample};
use fsic::ControllerParams;
use joint::{PlantModel, PlantParams};

/// The loop's step, the controller's `Ts`.
const H: f64 = closed_loop::STEP;
const STEPS: u64 = 10_000;
const THETA0: f64 = 0.05;
const EXCITATION: Excitation = Excitation {
    ref_step: 0.1,
    ref_step_time: 1.0,
    push_amplitude: 0.5,
    push_frequency: 0.4,
};

fn fmu(id: &str) -> PathBuf {
    let dir = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"));
    let p = dir.join(format!("{id}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo xtask package` first (or `cargo xtask test`)",
        p.display()
    );
    p
}

/// The same loop as a scenario of the harness (`closed_loop::Loop`, which records `theta` and
/// `tau`), run on the packaged FMUs; `theta` and `tau` of every recorded row after t0.
fn cosimulated(model: PlantModel, algorithm: Algorithm) -> Vec<Sample> {
    let dir = tempfile::tempdir().unwrap();
    let scenario = closed_loop::Loop {
        model,
        algorithm: match algorithm {
            Algorithm::GaussSeidel => cosim::system::Algorithm::GaussSeidel,
            Algorithm::Jacobi => cosim::system::Algorithm::Jacobi,
        },
        stop: STEPS as f64 * H,
        theta_ref: Signal::Step {
            time: EXCITATION.ref_step_time,
            before: 0.0,
            after: EXCITATION.ref_step,
        },
        tau_ext: closed_loop::sine(EXCITATION.push_amplitude, EXCITATION.push_frequency),
        plant_params: vec![("theta0".into(), THETA0.into())],
        ..closed_loop::Loop::new(fmu("fsic_controller"), fmu("joint_plant"))
    }
    .to_toml();
    let path = dir.path().join("loop.toml");
    std::fs::write(&path, scenario).unwrap();
    let output = dir.path().join("loop.csv");
    // What `harness run` does with the file, through the engine's run API.
    let cache = cosim::runtime::FmuCache::new();
    let (system, _) = cosim::runtime::load_system_file(&path, &Default::default(), &cache).unwrap();
    cosim::runtime::Simulation::new(system, &cache)
        .and_then(|s| s.run_to_csv(&cosim::runtime::RunOptions::default(), &output))
        .unwrap_or_else(|e| panic!("co-simulation: {e}"));
    let mut reader = csv::Reader::from_path(&output).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (theta, tau) = (col("plant.theta"), col("controller.tau"));
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(
        rows.len() as u64,
        STEPS + 1,
        "one row at t0, then one per step"
    );
    rows[1..]
        .iter()
        .map(|r| Sample {
            theta: r[theta].parse().unwrap(),
            tau: r[tau].parse().unwrap(),
        })
        .collect()
}

fn in_process(model: PlantModel, algorithm: Algorithm) -> Vec<Sample> {
    let plant = PlantParams {
        model,
        theta0: THETA0,
        ..PlantParams::DEFAULT
    };
    let mut out = Vec::new();
    direct_loop::run_into(
        &ControllerParams::DEFAULT,
        &plant,
        algorithm,
        &EXCITATION,
        0.0,
        H,
        STEPS,
        &mut out,
    )
    .unwrap();
    out
}

fn check(model: PlantModel, algorithm: Algorithm) {
    let direct = in_process(model, algorithm);
    let cosim = cosimulated(model, algorithm);
    assert_eq!(direct.len(), cosim.len());
    for (k, (d, c)) in direct.iter().zip(&cosim).enumerate() {
        assert_eq!(
            (d.theta.to_bits(), d.tau.to_bits()),
            (c.theta.to_bits(), c.tau.to_bits()),
            "{model:?}, {algorithm:?}, step {k} (t = {} s): in process {d:?}, co-simulated {c:?}",
            (k + 1) as f64 * H
        );
    }
    // The loop was excited: the push and the step moved the joint and the command.
    let swing = direct
        .iter()
        .map(|s| (s.theta - THETA0).abs())
        .fold(0.0, f64::max);
    let tau = direct.iter().map(|s| s.tau.abs()).fold(0.0, f64::max);
    assert!(
        swing > 0.01 && tau > 0.1,
        "{model:?}: swing {swing}, tau {tau}"
    );
}

#[test]
fn rigid_plant_gauss_seidel() {
    check(PlantModel::RigidLinear, Algorithm::GaussSeidel);
}

#[test]
fn rigid_plant_jacobi() {
    check(PlantModel::RigidLinear, Algorithm::Jacobi);
}

#[test]
fn two_inertia_plant_gauss_seidel() {
    check(PlantModel::TwoInertia, Algorithm::GaussSeidel);
}

#[test]
fn two_inertia_plant_jacobi() {
    check(PlantModel::TwoInertia, Algorithm::Jacobi);
}
