//! Cost of one 1 ms communication step of the plant through its exported C functions, in
//! process: fmi2SetReal of both inputs, fmi2DoStep, fmi2GetReal of every output, printed as a
//! table. The cost of the dynamics alone is the `step` bench of crate `joint`.
//!
//! Plain `std::time` (no bench framework): the chirp input of the accuracy test for 3 s of
//! simulated time, several runs, the fastest reported (the least disturbed by other load).

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use fmi2::types::{Status, FMI2_CO_SIMULATION};
use joint::DEFAULT_H_MAX;
use joint_plant::fmi2_exports::*;
use joint_plant::fmu::vr;
use joint_plant::JointPlantFmu;

const H: f64 = 1e-3;
const STEPS: u64 = 3000;
const RUNS: usize = 5;

fn input(k: u64) -> (f64, f64) {
    let t = k as f64 * H;
    let tau = 0.5 * (2.0 * PI * (0.2 * t + 0.8 * t * t)).sin();
    let tau_ext = if (1000..1300).contains(&k) { 0.3 } else { 0.0 };
    (tau, tau_ext)
}

/// The value reference of a parameter, by its FMI name.
fn pvr(name: &str) -> u32 {
    fmi2::variable::value_reference(&joint_plant::fmu::VARIABLES, name).expect("declared")
}

/// Fastest wall time of one communication step through the exported C functions, in process:
/// fmi2SetReal of both inputs, fmi2DoStep, fmi2GetReal of every output [ns].
fn ns_per_fmi2_step(model: i32) -> f64 {
    let guid = std::ffi::CString::new(fmi2::describe::<JointPlantFmu>(None).unwrap().guid).unwrap();
    let inputs = [vr::TAU.get(), vr::TAU_EXT.get()];
    let outputs = [
        vr::THETA.get(),
        vr::OMEGA.get(),
        vr::THETA_LINK.get(),
        vr::OMEGA_LINK.get(),
        vr::TAU_BELT.get(),
        vr::TAU_MOTOR.get(),
        vr::TAU_FRICTION.get(),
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
                &harness::loader::ffi::silent_callbacks(),
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(
                fmi2SetInteger(c, [pvr("model")].as_ptr(), 1, [model].as_ptr()),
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
    println!("one 1 ms step through the C functions, chirp input, fastest of {RUNS} runs of {STEPS} steps");
    println!(
        "{:<34} {:>9} {:>12} {:>12}",
        "configuration", "substeps", "ns/step", "ns/substep"
    );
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
}
