//! Cost of one 1 ms plant step, and the accuracy that buys, printed as tables.
//!
//! Plain `std::time` (no bench framework): each configuration runs the chirp input of the
//! accuracy test for 3 s of simulated time several times and reports the fastest run, which is
//! the least disturbed by other load on the machine. The second table repeats the `h_max`
//! sweep behind the default: the largest `theta_link` error against the same plant at 1/64 of
//! the default substep.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use fmi2::types::{Status, FMI2_CO_SIMULATION};
use joint_plant::fmi2_exports::*;
use joint_plant::fmu::vr;
use joint_plant::{JointPlantFmu, Plant, PlantModel, PlantParams, DEFAULT_H_MAX};

const H: f64 = 1e-3;
const STEPS: u64 = 3000;
const RUNS: usize = 5;

fn input(k: u64) -> (f64, f64) {
    let t = k as f64 * H;
    let tau = 0.5 * (2.0 * PI * (0.2 * t + 0.8 * t * t)).sin();
    let tau_ext = if (1000..1300).contains(&k) { 0.3 } else { 0.0 };
    (tau, tau_ext)
}

/// `theta_link` after every step.
fn trajectory(p: &PlantParams) -> Vec<f64> {
    let mut plant = Plant::new(p).expect("bench parameters are valid");
    (0..STEPS)
        .map(|k| {
            let (tau, tau_ext) = input(k);
            plant.step(H, tau, tau_ext).expect("step accepted");
            plant.outputs().theta_link
        })
        .collect()
}

/// Fastest wall time of one step over `RUNS` runs [ns].
fn ns_per_step(p: &PlantParams) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let mut plant = Plant::new(p).expect("bench parameters are valid");
        let start = Instant::now();
        for k in 0..STEPS {
            let (tau, tau_ext) = input(k);
            black_box(
                plant
                    .step(black_box(H), tau, tau_ext)
                    .expect("step accepted"),
            );
            black_box(plant.outputs());
        }
        best = best.min(start.elapsed().as_nanos() as f64 / STEPS as f64);
    }
    best
}

/// Callbacks whose logger (the harness's C shim, with no environment) drops every message:
/// fmi2Instantiate requires a logger.
fn quiet_callbacks() -> fmi2::types::CallbackFunctions {
    fmi2::types::CallbackFunctions {
        logger: Some(harness::loader::ffi::harness_fmi2_logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// Fastest wall time of one communication step through the exported C functions, in process:
/// fmi2SetReal of both inputs, fmi2DoStep, fmi2GetReal of every output [ns].
fn ns_per_fmi2_step(model: i32) -> f64 {
    let guid = std::ffi::CString::new(fmi2::describe::<JointPlantFmu>(None).unwrap().guid).unwrap();
    let inputs = [vr::TAU, vr::TAU_EXT];
    let outputs = [
        vr::THETA,
        vr::OMEGA,
        vr::THETA_LINK,
        vr::OMEGA_LINK,
        vr::TAU_BELT,
        vr::TAU_MOTOR,
        vr::TAU_FRICTION,
    ];
    let mut out = [0.0; 7];
    let mut best = f64::INFINITY;
    // SAFETY: valid strings and callbacks, arrays of the lengths passed; the instance is
    // freed before the pointer goes out of scope.
    unsafe {
        for _ in 0..RUNS {
            let c = fmi2Instantiate(
                c"bench".as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &quiet_callbacks(),
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(
                fmi2SetInteger(c, [vr::MODEL].as_ptr(), 1, [model].as_ptr()),
                Status::Ok
            );
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            let start = Instant::now();
            for k in 0..STEPS {
                let (tau, tau_ext) = input(k);
                fmi2SetReal(c, inputs.as_ptr(), 2, [tau, tau_ext].as_ptr());
                black_box(fmi2DoStep(c, k as f64 * H, black_box(H), 1));
                fmi2GetReal(c, outputs.as_ptr(), 7, out.as_mut_ptr());
                black_box(out);
            }
            best = best.min(start.elapsed().as_nanos() as f64 / STEPS as f64);
            fmi2FreeInstance(c);
        }
    }
    best
}

fn main() {
    let rigid = PlantParams::default();
    let two = PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    };
    println!("one 1 ms step, chirp input, fastest of {RUNS} runs of {STEPS} steps");
    println!(
        "{:<34} {:>9} {:>12} {:>12}",
        "configuration", "substeps", "ns/step", "ns/substep"
    );
    let configs = [
        ("model 0 (rigid, exact)", rigid),
        ("model 1 defaults (h_max 10 us)", two),
        ("model 1, h_max 20 us", PlantParams { h_max: 2e-5, ..two }),
        ("model 1, h_max 5 us", PlantParams { h_max: 5e-6, ..two }),
    ];
    for (name, p) in configs {
        let n = Plant::new(&p)
            .expect("bench parameters are valid")
            .substeps_for(H)
            .expect("step accepted");
        let ns = ns_per_step(&p);
        println!("{name:<34} {n:>9} {ns:>12.0} {:>12.1}", ns / n as f64);
    }
    for (name, model, n) in [
        ("fmi2DoStep + get/set, model 0", 0, 1u64),
        (
            "fmi2DoStep + get/set, model 1",
            1,
            (H / DEFAULT_H_MAX).round() as u64,
        ),
    ] {
        let ns = ns_per_fmi2_step(model);
        println!("{name:<34} {n:>9} {ns:>12.0} {:>12.1}", ns / n as f64);
    }

    println!();
    println!("h_max sweep: largest |theta_link error| over 3 s against h_max = 10 us / 64");
    println!("{:>10} {:>14} {:>8}", "h_max [us]", "error [rad]", "1e-6?");
    let reference = trajectory(&PlantParams {
        h_max: DEFAULT_H_MAX / 64.0,
        ..two
    });
    for h_max in [5e-6, 1e-5, 1.25e-5, 2e-5, 2.5e-5, 3.125e-5, 4e-5, 5e-5] {
        let err = trajectory(&PlantParams { h_max, ..two })
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let verdict = if err <= 1e-6 { "pass" } else { "fail" };
        println!("{:>10.3} {err:>14.3e} {verdict:>8}", h_max * 1e6);
    }
}
