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

use common::accuracy::{
    corner_factors, corners, errors, fine, reference, scaled, set_factors, set_name, two_inertia,
    Run, RunError, SCALED, STEPS,
};
use common::H;
use fsic::{Controller, ControllerParams, QMode};
use joint::{Integrator, Plant, PlantParams, StepOutcome, DEFAULT_H_MAX};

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
        let Run {
            link: err_link,
            theta: err_theta,
            travel,
            ..
        } = errors(&PlantParams { integrator, ..p }, &reference).unwrap();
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
                            let run = errors(p, &reference(p, fine(16))).unwrap();
                            (run.link, run.travel)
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

/// The study's sets: the 81 points of `J_l`, `k_belt`, `Fc_m` and `backlash` at 0.5x, 1x and
/// 1.5x, then `J_m`, `c_belt`, `eps` and `Fc_l` alone at 0.5x and 1.5x; every one distinct,
/// named apart and a valid plant, the default and the 16 corners among them, each factor on
/// the field of its name.
#[test]
fn study_sets_are_the_grid_and_the_singles() {
    let sets = set_factors();
    assert_eq!(sets.len(), 89);
    for (i, f) in sets.iter().enumerate() {
        let moved: Vec<usize> = (0..8).filter(|&j| f[j] != 1.0).collect();
        if i < 81 {
            assert!(f[..4].iter().all(|x| [0.5, 1.0, 1.5].contains(x)), "{f:?}");
            assert!(moved.iter().all(|&j| j < 4), "{f:?}");
        } else {
            assert!(moved.len() == 1 && moved[0] >= 4, "{f:?}");
            assert!([0.5, 1.5].contains(&f[moved[0]]), "{f:?}");
        }
        Plant::new(&scaled(*f)).unwrap();
    }
    let mut names: Vec<String> = sets.iter().map(|f| set_name(*f)).collect();
    assert!(names.contains(&"default".to_owned()));
    assert!(names.contains(&"J_m 1.5x".to_owned()));
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 89, "names not distinct");
    let corner_sets = corner_factors();
    assert_eq!(corner_sets.len(), 16);
    assert!(corner_sets.iter().all(|c| sets.contains(c)));
    assert_eq!(corners().len(), 16);
    assert_eq!(scaled([1.0; 8]), two_inertia());
    let d = two_inertia();
    let fields: [fn(&PlantParams) -> f64; 8] = [
        |p| p.j_l,
        |p| p.k_belt,
        |p| p.fc_m,
        |p| p.backlash,
        |p| p.j_m,
        |p| p.c_belt,
        |p| p.eps,
        |p| p.fc_l,
    ];
    for (j, field) in fields.iter().enumerate() {
        let mut f = [1.0; 8];
        f[j] = 0.5;
        let p = scaled(f);
        assert_eq!(field(&p), 0.5 * field(&d), "{}", SCALED[j]);
        assert_eq!(
            fields.iter().filter(|g| g(&p) != g(&d)).count(),
            1,
            "{} moved another field",
            SCALED[j]
        );
    }
}

/// `errors` of a plant against its own trajectory are 0, and it counts the steps: the
/// fixed-step RK4 takes exactly 100 a step, none rejected; bad input is refused by name.
#[test]
fn errors_compare_step_by_step_and_count_the_work() {
    let p = PlantParams {
        integrator: Integrator::FixedRk4,
        ..two_inertia()
    };
    let mut plant = Plant::new(&p).unwrap();
    let own: Vec<(f64, f64)> = (0..STEPS)
        .map(|k| {
            plant
                .step(H, common::chirp(k as f64 * H), common::pulse(k))
                .unwrap();
            (plant.outputs().theta_link, plant.outputs().theta)
        })
        .collect();
    let run = errors(&p, &own).unwrap();
    assert_eq!((run.link, run.theta), (0.0, 0.0));
    assert!(run.travel > 1.0, "{run:?}");
    assert_eq!(run.work.accepted, STEPS * 100);
    assert_eq!(run.work.attempted(), STEPS * 100);
    // One step off by 1e-3 rad is seen.
    let mut off = own.clone();
    off[1234].0 += 1e-3;
    assert!((errors(&p, &off).unwrap().link - 1e-3).abs() < 1e-12);
    assert_eq!(
        errors(&p, &own[..10]),
        Err(RunError::ShortReference { got: 10 })
    );
    let bad = PlantParams { j_l: -1.0, ..p };
    match errors(&bad, &own) {
        Err(RunError::Params(e)) => assert_eq!(e.name(), "J_l"),
        other => panic!("{other:?}"),
    }
}

/// The reference at the plant's own substep (10 us) is the same RK4 as the plant's fixed-step
/// one, on equations written apart (the current lag integrated by RK4, not in closed form):
/// the two agree closely, far more closely than either agrees with the converged reference.
#[test]
fn reference_at_the_plants_substep_matches_its_rk4() {
    let p = PlantParams {
        integrator: Integrator::FixedRk4,
        ..two_inertia()
    };
    let run = errors(&p, &reference(&p, fine(1))).unwrap();
    println!(
        "reference at 10 us against the plant's RK4: {:.3e} rad",
        run.link
    );
    assert!(run.link < 1e-10, "{run:?}");
}
