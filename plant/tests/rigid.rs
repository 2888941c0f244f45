//! The rigid linear model (`model = 0`) is exact for any step: checked against closed forms
//! that are free of cancellation where they are used, against a matrix exponential of the
//! augmented system, and against itself across step sizes.

use joint::{Plant, PlantOutputs, PlantParams, StepOutcome};
use nalgebra::{Matrix3, Vector3};

fn rigid(j: f64, b: f64, theta0: f64, omega0: f64) -> Plant {
    Plant::new(&PlantParams {
        j,
        b,
        theta0,
        omega0,
        ..PlantParams::default()
    })
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

const STEPS: [f64; 9] = [1e-9, 1e-6, 1e-3, 0.0123, 0.1, 1.0, 10.0, 1e3, 1e6];

/// `B = 0`: uniform acceleration, `theta = theta0 + omega0 h + u h^2/(2J)`, to a few ULP.
#[test]
fn undamped_step_is_uniform_acceleration() {
    let (j, theta0, omega0, u) = (0.00892, 0.25, -0.7, 0.4);
    for h in STEPS {
        let mut p = rigid(j, 0.0, theta0, omega0);
        assert_eq!(p.step(h, 0.3, 0.1).unwrap(), StepOutcome::Completed);
        let o = p.outputs();
        let theta = theta0 + omega0 * h + u * h * h / (2.0 * j);
        let omega = omega0 + u * h / j;
        assert!(
            rel(o.theta, theta) < 4.0 * f64::EPSILON,
            "h = {h}: {} vs {theta}",
            o.theta
        );
        assert!(
            rel(o.omega, omega) < 4.0 * f64::EPSILON,
            "h = {h}: {} vs {omega}",
            o.omega
        );
    }
}

/// `B > 0` with `(B/J) h >= 1`, where the textbook closed form
/// `theta = theta0 + (u/B) h + (omega0 - u/B)(1 - e^{-ah})/a` has no cancellation.
#[test]
fn damped_long_steps_match_the_textbook_closed_form() {
    let (j, b, theta0, omega0, u) = (0.00892, 0.0625, 0.1, 2.0, -0.35);
    let a = b / j;
    for h in STEPS.into_iter().filter(|&h| a * h >= 1.0) {
        let mut p = rigid(j, b, theta0, omega0);
        p.step(h, u, 0.0).unwrap();
        let o = p.outputs();
        let decay = (-a * h).exp();
        let omega = u / b + (omega0 - u / b) * decay;
        let theta = theta0 + u / b * h + (omega0 - u / b) * (1.0 - decay) / a;
        assert!(
            rel(o.theta, theta) < 1e-15,
            "h = {h}: {} vs {theta}",
            o.theta
        );
        assert!(
            (o.omega - omega).abs() < 1e-15 * omega.abs().max(omega0.abs()),
            "h = {h}"
        );
    }
}

/// All step sizes against the matrix exponential of `[theta, omega, u]' = [[0, 1, 0],
/// [0, -B/J, 1/J], [0, 0, 0]] [theta, omega, u]` (nalgebra's Pade approximant with scaling and
/// squaring, itself accurate to a few 1e-16 here). From rest the angle is the forced term
/// `(u/J) h^2 phi2(z)` alone, which checks `phi2` where its quotient form would cancel.
#[test]
fn every_step_size_matches_the_matrix_exponential() {
    let (j, b, u) = (0.00892, 0.0625, 0.27);
    for (theta0, omega0) in [(-1.5, 0.8), (0.0, 0.0)] {
        for h in [1e-9, 1e-6, 1e-4, 1e-3, 0.01, 0.1, 0.5, 2.0] {
            let m = Matrix3::new(0.0, 1.0, 0.0, 0.0, -b / j, 1.0 / j, 0.0, 0.0, 0.0) * h;
            let x = m.exp() * Vector3::new(theta0, omega0, u);
            let mut p = rigid(j, b, theta0, omega0);
            p.step(h, u, 0.0).unwrap();
            let o = p.outputs();
            assert!(
                rel(o.theta, x[0]) < 1e-14,
                "h = {h}: theta {} vs {}",
                o.theta,
                x[0]
            );
            assert!(
                rel(o.omega, x[1]) < 1e-14,
                "h = {h}: omega {} vs {}",
                o.omega,
                x[1]
            );
        }
    }
}

/// Torque steps over 2 s of 1 ms communication steps: each constant segment is one closed-form
/// solution, so the stepped result must agree with the per-segment closed form at every step.
#[test]
fn torque_steps_follow_the_piecewise_closed_form() {
    let (j, b) = (0.00892, 0.0625);
    let a = b / j;
    // (start step index, tau, tau_ext)
    let segments = [(0u64, 0.2, 0.0), (500, -0.1, 0.05), (1200, 0.05, -0.3)];
    let input = |k: u64| {
        let s = segments.iter().rev().find(|s| k >= s.0).unwrap();
        (s.1, s.2)
    };
    let mut plant = rigid(j, b, 0.0, 0.0);
    let (mut theta_s, mut omega_s, mut k_s) = (0.0, 0.0, 0u64);
    let mut worst = 0.0f64;
    for k in 0..2000u64 {
        if let Some(s) = segments.iter().find(|s| s.0 == k) {
            // Start of a new segment: restart the closed form from the plant's state.
            let o = plant.outputs();
            (theta_s, omega_s, k_s) = (o.theta, o.omega, s.0);
        }
        let (tau, tau_ext) = input(k);
        plant.step(1e-3, tau, tau_ext).unwrap();
        let u = tau + tau_ext;
        let t = (k + 1 - k_s) as f64 * 1e-3;
        let decay = (-a * t).exp();
        let theta = theta_s + u / b * t + (omega_s - u / b) * (1.0 - decay) / a;
        let o = plant.outputs();
        worst = worst.max((o.theta - theta).abs());
        assert_eq!(o.tau_motor, tau);
    }
    assert!(worst < 1e-13, "largest deviation {worst:e} rad");
}

/// The same interval in one step or in many gives the same state (to rounding): the solution
/// does not depend on the step size.
#[test]
fn one_long_step_equals_many_short_ones() {
    let (j, b) = (0.00892, 0.0625);
    let mut one = rigid(j, b, 0.3, -0.2);
    one.step(0.3, 0.12, 0.0).unwrap();
    let mut many = rigid(j, b, 0.3, -0.2);
    for _ in 0..300 {
        many.step(1e-3, 0.12, 0.0).unwrap();
    }
    let (x, y) = (one.outputs(), many.outputs());
    assert!(rel(x.theta, y.theta) < 1e-13, "{} vs {}", x.theta, y.theta);
    assert!(rel(x.omega, y.omega) < 1e-13, "{} vs {}", x.omega, y.omega);
}

/// In model 0 the link is the joint, there is no belt, the motor torque is the command held over
/// the last step and the friction output is the viscous torque.
#[test]
fn rigid_outputs_follow_their_definitions() {
    let mut p = rigid(0.00892, 0.0625, 0.0, 0.0);
    assert_eq!(
        p.outputs(),
        PlantOutputs {
            theta: 0.0,
            omega: 0.0,
            theta_link: 0.0,
            omega_link: 0.0,
            tau_belt: 0.0,
            tau_motor: 0.0,
            tau_friction: 0.0,
        }
    );
    p.step(0.05, 0.4, -0.1).unwrap();
    let o = p.outputs();
    assert_eq!(o.theta_link, o.theta);
    assert_eq!(o.omega_link, o.omega);
    assert_eq!(o.tau_belt, 0.0);
    assert_eq!(o.tau_motor, 0.4);
    assert!(o.omega > 0.0);
    assert_eq!(o.tau_friction, 0.0625 * o.omega);
    assert_eq!(p.substeps_for(123.0).unwrap(), 1);
    assert_eq!(p.max_substep(), f64::INFINITY);
}
