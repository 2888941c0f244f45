//! Cost of one 1 ms plant step, and the accuracy that buys, printed as tables.
//!
//! Plain `std::time` (no bench framework): each configuration runs the chirp input of the
//! accuracy test for 3 s of simulated time several times and reports the fastest run, which is
//! the least disturbed by other load on the machine. The second table repeats the `h_max`
//! sweep behind the default of the fixed-step RK4 (`integrator = 0`): the largest
//! `theta_link` error against the same plant at 1/64 of the default substep. The error and
//! cost of the adaptive integrator over its tolerance is the `integrators` bench.
//!
//! The third table costs the plant in closed loop (the controller of crate `fsic` in process,
//! Gauss-Seidel with the controller first, `H = Ts = 1 ms`, only the plant's step timed): the
//! FSIC 0.4 Hz compliance run (`tau_ext = 0.5 sin(2 pi 0.4 t)` N m, 20 s) and the stability
//! runs of the Monte Carlo study (the joint released from 0.05 rad and brought to rest, where
//! friction holds it, 60 s) under the conventional DOB and FSIC.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use fsic::{Controller, ControllerParams, QMode};
use joint::{Integrator, Plant, PlantModel, PlantParams, DEFAULT_H_MAX};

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

/// A closed-loop workload: its name, the controller, the start angle, the steps, the push.
type Workload = (&'static str, QMode, f64, u64, fn(f64) -> f64);

/// Fastest wall time of one plant step over `RUNS` closed-loop runs of `steps` steps [ns]:
/// the controller `q_mode` against the plant `p` released from `theta0`, with the push
/// `tau_ext(t)`.
fn closed_loop_ns(p: &PlantParams, q_mode: QMode, steps: u64, tau_ext: fn(f64) -> f64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let mut ctl = Controller::new(&ControllerParams {
            q_mode,
            ..ControllerParams::default()
        })
        .expect("default controller");
        let mut plant = Plant::new(p).expect("bench parameters are valid");
        let mut spent = std::time::Duration::ZERO;
        for k in 0..steps {
            let tau = ctl.step(0.0, plant.outputs().theta).tau;
            let push = tau_ext(k as f64 * H);
            let start = Instant::now();
            black_box(plant.step(black_box(H), tau, push).expect("step accepted"));
            spent += start.elapsed();
        }
        best = best.min(spent.as_nanos() as f64 / steps as f64);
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
    let rk4 = PlantParams {
        integrator: Integrator::FixedRk4,
        ..two
    };
    let configs = [
        ("model 0 (rigid, exact)", rigid),
        ("model 1 defaults (adaptive)", two),
        ("model 1, RK4 h_max 10 us", rk4),
        (
            "model 1, RK4 h_max 20 us",
            PlantParams { h_max: 2e-5, ..rk4 },
        ),
        (
            "model 1, RK4 h_max 5 us",
            PlantParams { h_max: 5e-6, ..rk4 },
        ),
    ];
    for (name, p) in configs {
        let n = Plant::new(&p)
            .expect("bench parameters are valid")
            .substeps_for(H)
            .expect("step accepted");
        let ns = ns_per_step(&p);
        println!("{name:<34} {n:>9} {ns:>12.0} {:>12.1}", ns / n as f64);
    }
    println!();
    println!("RK4 h_max sweep: largest |theta_link error| over 3 s against h_max = 10 us / 64");
    println!("{:>10} {:>14} {:>8}", "h_max [us]", "error [rad]", "1e-6?");
    let reference = trajectory(&PlantParams {
        h_max: DEFAULT_H_MAX / 64.0,
        ..rk4
    });
    for h_max in [5e-6, 1e-5, 1.25e-5, 2e-5, 2.5e-5, 3.125e-5, 4e-5, 5e-5] {
        let err = trajectory(&PlantParams { h_max, ..rk4 })
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let verdict = if err <= 1e-6 { "pass" } else { "fail" };
        println!("{:>10.3} {err:>14.3e} {verdict:>8}", h_max * 1e6);
    }
    println!();
    println!("closed loop, the plant's step only, fastest of {RUNS} runs [ns/step]");
    println!(
        "{:<34} {:>14} {:>14} {:>14}",
        "workload", "adaptive", "RK4 10 us", "ratio"
    );
    let workloads: [Workload; 3] = [
        (
            "FSIC 0.4 Hz compliance, 20 s",
            QMode::ImpedanceShaping,
            0.0,
            20_000,
            |t| 0.5 * (2.0 * PI * 0.4 * t).sin(),
        ),
        (
            "conventional DOB at rest, 60 s",
            QMode::Conventional,
            0.05,
            60_000,
            |_| 0.0,
        ),
        (
            "FSIC at rest, 60 s",
            QMode::ImpedanceShaping,
            0.05,
            60_000,
            |_| 0.0,
        ),
    ];
    for (name, q_mode, theta0, steps, push) in workloads {
        let adaptive = closed_loop_ns(&PlantParams { theta0, ..two }, q_mode, steps, push);
        let fixed = closed_loop_ns(&PlantParams { theta0, ..rk4 }, q_mode, steps, push);
        println!(
            "{name:<34} {adaptive:>14.0} {fixed:>14.0} {:>14.2}",
            fixed / adaptive
        );
    }
}
