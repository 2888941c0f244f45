//! A small driver for counting the work of the two-inertia plant's step with
//! `valgrind --tool=callgrind` (instruction counts do not depend on the load of the machine,
//! unlike the timings of the benches).
//!
//! `cargo run --release -p joint --example step_work -- <workload> [tol]`, with `workload`
//! `chirp` (the accuracy chirp of `tests/accuracy.rs`, 3 s of 1 ms steps) or `loop` (FSIC's
//! 0.4 Hz compliance loop with the controller in process, 20 s, as in the `closed_loop` bench)
//! and `tol` the adaptive integrator's tolerance (default `DEFAULT_TOL`). It prints the final
//! `theta_link`, so that two variants can be told apart, and the number of steps. The cost of
//! `Plant::step` alone is its inclusive count in `callgrind_annotate --inclusive=yes`; see
//! `docs/integrator.md`.

use std::f64::consts::PI;
use std::hint::black_box;

use fsic::{Controller, ControllerParams, QMode};
use joint::{Plant, PlantModel, PlantParams, DEFAULT_TOL};

const H: f64 = 1e-3;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let workload = args.first().map_or("chirp", String::as_str);
    let tol = args.get(1).map_or(DEFAULT_TOL, |s| {
        s.parse()
            .unwrap_or_else(|_| panic!("tol: not a number: {s:?}"))
    });
    let p = PlantParams {
        model: PlantModel::TwoInertia,
        tol,
        ..PlantParams::default()
    };
    let mut plant = Plant::new(&p).expect("valid plant parameters");
    let steps: u64 = match workload {
        "chirp" => {
            for k in 0..3000u64 {
                let t = k as f64 * H;
                let tau = 0.5 * (2.0 * PI * (0.2 * t + 0.8 * t * t)).sin();
                let tau_ext = if (1000..1300).contains(&k) { 0.3 } else { 0.0 };
                black_box(plant.step(black_box(H), tau, tau_ext).expect("step"));
            }
            3000
        }
        "loop" => {
            let mut ctl = Controller::new(&ControllerParams {
                q_mode: QMode::ImpedanceShaping,
                ..ControllerParams::default()
            })
            .expect("default controller");
            for k in 0..20_000u64 {
                let t = k as f64 * H;
                let tau = ctl.step(0.0, plant.outputs().theta).tau;
                let tau_ext = 0.5 * (2.0 * PI * 0.4 * t).sin();
                black_box(plant.step(black_box(H), tau, tau_ext).expect("step"));
            }
            20_000
        }
        other => panic!("workload: expected chirp or loop, got {other:?}"),
    };
    println!(
        "{workload}: {steps} steps, theta_link {:.17e}",
        plant.outputs().theta_link
    );
}
