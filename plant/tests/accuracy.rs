//! Accuracy of the two-inertia integration with the default parameters and `h_max`, against an
//! independent RK4 of the same equations at 1/16 of the plant's substep.
//!
//! Input: `tau = 0.5 sin(2 pi (0.2 t + 0.8 t^2))` N m and a 0.3 N m link torque from 1.0 s to
//! 1.3 s, both held over each 1 ms step, for 3 s. This drives repeated backlash contacts and
//! stick-slip, where fixed-step RK4 is least accurate. The reference itself is converged: at
//! 1/16 and at 1/64 of the default substep it agrees to 8e-10 rad.

mod common;

use common::{chirp, pulse, Reference, H};
use joint::{Plant, PlantModel, PlantParams, StepOutcome};

#[test]
fn default_plant_tracks_fine_reference_within_1e6_rad() {
    let p = PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    };
    let mut plant = Plant::new(&p).unwrap();
    let n = plant.substeps_for(H).unwrap();
    assert_eq!(n, (H / p.h_max).round() as u64);
    let mut reference = Reference::new(&p);
    let fine = u32::try_from(16 * n).unwrap();
    let q = 2.0 * std::f64::consts::PI / f64::from(p.counts);

    let (mut err_link, mut err_theta, mut travel) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..3000u64 {
        let (tau, tau_ext) = (chirp(k as f64 * H), pulse(k));
        assert_eq!(plant.step(H, tau, tau_ext).unwrap(), StepOutcome::Completed);
        reference.step(H, fine, tau, tau_ext);
        let o = plant.outputs();
        err_link = err_link.max((o.theta_link - reference.x[2]).abs());
        err_theta = err_theta.max((o.theta - reference.theta_measured()).abs());
        travel = travel.max(o.theta_link.abs());
    }
    println!(
        "h_max = {:e} s: |theta_link err| <= {err_link:.3e} rad, |theta err| <= {err_theta:.3e} \
         rad (q = {q:.3e}), max |theta_link| = {travel:.3} rad",
        p.h_max
    );
    // The test must exercise real motion, not a joint at rest.
    assert!(travel > 1.0, "max |theta_link| = {travel}");
    assert!(err_link <= 1e-6, "theta_link error {err_link:e} rad");
    assert!(err_theta <= 1e-6 + q, "theta error {err_theta:e} rad");
}
