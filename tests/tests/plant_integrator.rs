//! The two-inertia plant's default (adaptive) integrator in closed loop: the compliance run of
//! FSIC at 0.4 Hz (`scenarios/compliance.toml` with `model = 1`: `theta_ref = 0`, `tau_ext =
//! 0.5 sin(2 pi 0.4 t)` N m, Gauss-Seidel with the controller first, `H = Ts = 1 ms`), 10 s,
//! in process (crates `fsic` and `joint`, no FMU), stays within 1e-6 rad of the same loop on
//! the reference integrator (the fixed-step RK4 at 625 ns) on `theta` and `theta_link`.
//!
//! With the encoder in the loop, a difference of a fraction of a count in the motor angle can
//! move a reading by one count (3.7e-8 rad) and the loops part by that much; without
//! quantisation (`counts = 0`) the difference is the integration error alone, and must be far
//! smaller (1e-8 rad). The other controllers and frequencies are the `closed_loop` bench of
//! crate `joint`.

use std::f64::consts::PI;

use fsic::{Controller, ControllerParams, QMode};
use joint::{Integrator, Plant, PlantModel, PlantParams, StepOutcome, DEFAULT_H_MAX};

const H: f64 = 1e-3;
const STEPS: u64 = 10_000;

/// `(theta, theta_link)` after every step.
fn compliance_run(plant: &PlantParams) -> Vec<(f64, f64)> {
    let mut ctl = Controller::new(&ControllerParams {
        q_mode: QMode::ImpedanceShaping,
        ..ControllerParams::default()
    })
    .unwrap();
    let mut joint = Plant::new(plant).unwrap();
    (0..STEPS)
        .map(|k| {
            let t = k as f64 * H;
            let tau = ctl.step(0.0, joint.outputs().theta).tau;
            let tau_ext = 0.5 * (2.0 * PI * 0.4 * t).sin();
            assert_eq!(joint.step(H, tau, tau_ext).unwrap(), StepOutcome::Completed);
            let o = joint.outputs();
            (o.theta, o.theta_link)
        })
        .collect()
}

#[test]
fn fsic_compliance_loop_matches_the_reference_integrator() {
    let adaptive = PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    };
    assert_eq!(adaptive.integrator, Integrator::Adaptive);
    let reference = PlantParams {
        integrator: Integrator::FixedRk4,
        h_max: DEFAULT_H_MAX / 16.0,
        ..adaptive
    };
    for (counts, bound) in [(adaptive.counts, 1e-6), (0, 1e-8)] {
        let a = compliance_run(&PlantParams { counts, ..adaptive });
        let r = compliance_run(&PlantParams {
            counts,
            ..reference
        });
        let (mut d, mut dl, mut travel) = (0.0f64, 0.0f64, 0.0f64);
        for (x, y) in a.iter().zip(&r) {
            d = d.max((x.0 - y.0).abs());
            dl = dl.max((x.1 - y.1).abs());
            travel = travel.max(y.1.abs());
        }
        println!(
            "counts {counts}: |theta - ref| <= {d:.3e}, |theta_link - ref| <= {dl:.3e} rad, \
             max |theta_link| {travel:.4} rad"
        );
        assert!(travel > 0.05, "the push must move the joint: {travel}");
        assert!(d <= bound && dl <= bound, "counts {counts}: {d:e}, {dl:e}");
    }
}
