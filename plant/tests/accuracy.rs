//! Accuracy of the two-inertia integration against an independent RK4 of the same equations
//! at 1/16 of the fixed-step RK4's default substep (625 ns), with the reference's own
//! convergence shown first.
//!
//! Input: `tau = 0.5 sin(2 pi (0.2 t + 0.8 t^2))` N m and a 0.3 N m link torque from 1.0 s to
//! 1.3 s, both held over each 1 ms step, for 3 s. This drives repeated backlash contacts and
//! stick-slip, where a fixed-step RK4 is least accurate. The adaptive integrator (the default)
//! must stay within 1e-6 rad of the reference on `theta_link` with the default parameters and
//! at the 16 corners of `J_l`, `k_belt`, `Fc_m` and `backlash` at 0.5x and 1.5x their defaults,
//! with no step refused or diverged; the fixed-step RK4 at its default `h_max` too.
//!
//! A joint held by friction is where the adaptive integrator changes method (RODAS4 instead of
//! the explicit pair), so the closed-loop runs of the Monte Carlo study's stability test, the
//! joint released 0.05 rad from its reference and brought to rest, are checked too.

mod common;

use common::{chirp, pulse, Reference, H};
use fsic::{Controller, ControllerParams, QMode};
use joint::{Integrator, Plant, PlantModel, PlantParams, StepOutcome, DEFAULT_H_MAX};

const STEPS: u64 = 3000;

/// Reference substeps per 1 ms step at `1/div` of the default `h_max`.
fn fine(div: u32) -> u32 {
    div * (H / DEFAULT_H_MAX).round() as u32
}

fn two_inertia() -> PlantParams {
    PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    }
}

/// The reference's `(theta_link, theta)` after every step.
fn reference(p: &PlantParams, substeps: u32) -> Vec<(f64, f64)> {
    let mut r = Reference::new(p);
    (0..STEPS)
        .map(|k| {
            r.step(H, substeps, chirp(k as f64 * H), pulse(k));
            (r.x[2], r.theta_measured())
        })
        .collect()
}

/// Largest `theta_link` and `theta` errors of the plant against `reference`, and the largest
/// `|theta_link|`.
fn errors(p: &PlantParams, reference: &[(f64, f64)]) -> (f64, f64, f64) {
    let mut plant = Plant::new(p).unwrap();
    let (mut err_link, mut err_theta, mut travel) = (0.0f64, 0.0f64, 0.0f64);
    for (k, &(link, theta)) in (0..STEPS).zip(reference) {
        let outcome = plant.step(H, chirp(k as f64 * H), pulse(k)).unwrap();
        assert_eq!(outcome, StepOutcome::Completed, "{p:?} at step {k}");
        let o = plant.outputs();
        err_link = err_link.max((o.theta_link - link).abs());
        err_theta = err_theta.max((o.theta - theta).abs());
        travel = travel.max(o.theta_link.abs());
    }
    (err_link, err_theta, travel)
}

/// RK4 at 1/8, 1/16 and 1/32 of 10 us agree to far below 1e-6 rad: the reference at 1/16 is
/// converged.
#[test]
fn reference_is_converged() {
    let p = two_inertia();
    let [r8, r16, r32] = [8, 16, 32].map(|div| reference(&p, fine(div)));
    let gap = |a: &[(f64, f64)], b: &[(f64, f64)]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x.0 - y.0).abs())
            .fold(0.0, f64::max)
    };
    let (g8, g32) = (gap(&r8, &r16), gap(&r16, &r32));
    println!("reference: |1/8 - 1/16| <= {g8:.3e} rad, |1/16 - 1/32| <= {g32:.3e} rad");
    assert!(g8 < 1e-8 && g32 < 1e-9, "{g8:e} {g32:e}");
}

#[test]
fn default_plant_tracks_fine_reference_within_1e6_rad() {
    let p = two_inertia();
    let reference = reference(&p, fine(16));
    let q = 2.0 * std::f64::consts::PI / f64::from(p.counts);
    for integrator in [Integrator::Adaptive, Integrator::FixedRk4] {
        let (err_link, err_theta, travel) = errors(&PlantParams { integrator, ..p }, &reference);
        println!(
            "{integrator:?}: |theta_link err| <= {err_link:.3e} rad, |theta err| <= \
             {err_theta:.3e} rad (q = {q:.3e}), max |theta_link| = {travel:.3} rad"
        );
        // The test must exercise real motion, not a joint at rest.
        assert!(travel > 1.0, "max |theta_link| = {travel}");
        assert!(
            err_link <= 1e-6,
            "{integrator:?}: theta_link error {err_link:e} rad"
        );
        assert!(
            err_theta <= 1e-6 + q,
            "{integrator:?}: theta error {err_theta:e} rad"
        );
    }
}

/// The 16 corners of `J_l`, `k_belt`, `Fc_m` and `backlash` at 0.5x and 1.5x their defaults.
pub fn corners() -> Vec<PlantParams> {
    let d = two_inertia();
    (0..16u32)
        .map(|bits| {
            let f = |bit: u32| if bits & (1 << bit) == 0 { 0.5 } else { 1.5 };
            PlantParams {
                j_l: d.j_l * f(0),
                k_belt: d.k_belt * f(1),
                fc_m: d.fc_m * f(2),
                backlash: d.backlash * f(3),
                ..d
            }
        })
        .collect()
}

#[test]
fn adaptive_plant_is_within_1e6_rad_at_the_16_corners() {
    let corners = corners();
    // Two threads: the references dominate the cost of this test.
    let results: Vec<(f64, f64)> = std::thread::scope(|s| {
        let handles: Vec<_> = corners
            .chunks(8)
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|p| {
                            let (err, _, travel) = errors(p, &reference(p, fine(16)));
                            (err, travel)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    let mut worst = 0.0f64;
    for (p, (err, travel)) in corners.iter().zip(&results) {
        println!(
            "J_l {:.5} k_belt {:>6.0} Fc_m {:.3} backlash {:.1e}: |theta_link err| <= \
             {err:.3e} rad over {travel:.3} rad",
            p.j_l, p.k_belt, p.fc_m, p.backlash
        );
        assert!(*travel > 0.5, "{p:?}: the joint must move");
        worst = worst.max(*err);
    }
    println!("worst corner: {worst:.3e} rad");
    assert!(worst <= 1e-6, "worst corner error {worst:e} rad");
}

/// `(theta, theta_link)` after every step of a stability run: `theta_ref = 0`, the joint
/// released from `theta0 = 0.05` rad, `tau_ext = 0`, Gauss-Seidel with the controller first,
/// 5 s (the joint is at rest, held by friction, from about 1 s on).
fn stability_run(q_mode: QMode, plant: &PlantParams) -> Vec<(f64, f64)> {
    let mut ctl = Controller::new(&ControllerParams {
        q_mode,
        ..ControllerParams::default()
    })
    .unwrap();
    let mut joint = Plant::new(&PlantParams {
        theta0: 0.05,
        ..*plant
    })
    .unwrap();
    (0..5000)
        .map(|k| {
            let tau = ctl.step(0.0, joint.outputs().theta).tau;
            let outcome = joint.step(H, tau, 0.0).unwrap();
            assert_eq!(outcome, StepOutcome::Completed, "{q_mode:?} at step {k}");
            let o = joint.outputs();
            (o.theta, o.theta_link)
        })
        .collect()
}

/// The stability runs of the conventional DOB and of FSIC on the default plant stay within
/// 1e-6 rad of the same runs on the RK4 reference, on `theta` and `theta_link`, with the
/// encoder (where a fraction of a count can move a reading by one count, 3.7e-8 rad), and
/// within 1e-8 without quantisation, where the difference is the integration error alone.
#[test]
fn held_joint_tracks_the_reference() {
    let adaptive = two_inertia();
    let reference = PlantParams {
        integrator: Integrator::FixedRk4,
        h_max: DEFAULT_H_MAX / 16.0,
        ..adaptive
    };
    let cases: Vec<(QMode, i32, f64)> = [QMode::Conventional, QMode::ImpedanceShaping]
        .into_iter()
        .flat_map(|q| [(q, adaptive.counts, 1e-6), (q, 0, 1e-8)])
        .collect();
    // Two threads: the references dominate the cost of this test.
    std::thread::scope(|s| {
        for chunk in cases.chunks(2) {
            s.spawn(move || {
                for &(q, counts, bound) in chunk {
                    let r = stability_run(
                        q,
                        &PlantParams {
                            counts,
                            ..reference
                        },
                    );
                    let a = stability_run(q, &PlantParams { counts, ..adaptive });
                    let gap = a.iter().zip(&r).fold(0.0f64, |m, (x, y)| {
                        m.max((x.0 - y.0).abs()).max((x.1 - y.1).abs())
                    });
                    let start = r[0].0.abs();
                    println!("{q:?}, counts {counts}: within {gap:.3e} rad of the reference");
                    // The run must really start away from rest.
                    assert!(start > 0.04, "{q:?}: theta after one step {start}");
                    assert!(gap <= bound, "{q:?}, counts {counts}: {gap:e} rad");
                }
            });
        }
    });
}
