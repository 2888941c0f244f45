//! Physics of the two-inertia model, each check on its own: energy conservation of the lossless
//! belt, the backlash gap, friction breakaway, saturation and droop, encoder quantisation, and
//! the rigid limit against the rigid linear model.

mod common;

use std::f64::consts::PI;

use common::{chirp, pulse, H};
use joint::{Plant, PlantModel, PlantParams, StepOutcome};

fn two_inertia() -> PlantParams {
    PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    }
}

fn run(plant: &mut Plant, steps: u64, input: impl Fn(u64) -> (f64, f64)) {
    for k in 0..steps {
        let (tau, tau_ext) = input(k);
        assert_eq!(plant.step(H, tau, tau_ext).unwrap(), StepOutcome::Completed);
    }
}

fn state(plant: &Plant) -> [f64; 6] {
    let mut s = [0.0; 6];
    plant.save_state(&mut s).unwrap();
    s
}

/// Lossless belt (no friction, damping or backlash), released with the belt stretched:
/// `J_m w_m^2/2 + J_l w_l^2/2 + k delta^2/2` stays constant over 10 s (1500 periods of the
/// belt mode) to 1e-8 relative under the fixed-step RK4 at 5 us, and under the adaptive
/// integrator to 3e-5 at `tol` = 1e-9 (1.1e-5 measured) and to 3e-4 at its default tolerance
/// (9.5e-5 measured): the Dormand-Prince pair damps an undamped mode slightly, by about 6e-8
/// of the energy per period at the default (without friction no stability bound binds and
/// `tol` sets the step). The belt's own damping takes about half the energy per period.
#[test]
fn lossless_belt_conserves_energy() {
    use joint::Integrator;
    for (integrator, tol, bound) in [
        (Integrator::FixedRk4, joint::DEFAULT_TOL, 1e-8),
        (Integrator::Adaptive, 1e-9, 3e-5),
        (Integrator::Adaptive, joint::DEFAULT_TOL, 3e-4),
    ] {
        lossless_case(integrator, tol, bound);
    }
}

fn lossless_case(integrator: joint::Integrator, tol: f64, bound: f64) {
    let p = PlantParams {
        integrator,
        tol,
        b_m: 0.0,
        b_l: 0.0,
        c_belt: 0.0,
        fc_m: 0.0,
        fc_l: 0.0,
        backlash: 0.0,
        delta0: 2e-3,
        h_max: 5e-6,
        ..two_inertia()
    };
    let energy = |s: &[f64; 6]| {
        let delta = s[0] - s[2];
        0.5 * p.j_m * s[1] * s[1] + 0.5 * p.j_l * s[3] * s[3] + 0.5 * p.k_belt * delta * delta
    };
    let mut plant = Plant::new(&p).unwrap();
    let e0 = energy(&state(&plant));
    assert!((e0 - 0.5 * 2000.0 * 4e-6).abs() < 1e-15);
    let (mut drift, mut max_rate) = (0.0f64, 0.0f64);
    for _ in 0..10_000 {
        assert_eq!(plant.step(H, 0.0, 0.0).unwrap(), StepOutcome::Completed);
        let s = state(&plant);
        drift = drift.max(((energy(&s) - e0) / e0).abs());
        max_rate = max_rate.max(s[1].abs());
    }
    println!("{integrator:?} (tol {tol:e}): energy drift over 10 s: {drift:.3e} relative");
    // The belt really oscillates: the energy moves between spring and inertias.
    assert!(max_rate > 0.5, "max |omega_m| = {max_rate}");
    assert!(drift < bound, "{integrator:?}: energy drift {drift:e}");
}

/// Inside the backlash gap the link feels no belt torque: with the motor moving by less than
/// half the gap, the link (at rest, held by nothing but its own inertia) never moves. The same
/// input without backlash does move it, so the check can fail.
#[test]
fn link_feels_nothing_inside_the_backlash_gap() {
    let input = |k: u64| (0.06 * (2.0 * PI * 20.0 * k as f64 * H).sin(), 0.0);
    let p = PlantParams {
        backlash: 1e-2,
        ..two_inertia()
    };
    let mut plant = Plant::new(&p).unwrap();
    let (mut max_delta, mut min_m, mut max_m) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..1000 {
        let (tau, tau_ext) = input(k);
        plant.step(H, tau, tau_ext).unwrap();
        let o = plant.outputs();
        let s = state(&plant);
        max_delta = max_delta.max((s[0] - s[2]).abs());
        min_m = min_m.min(s[0]);
        max_m = max_m.max(s[0]);
        assert_eq!(o.tau_belt, 0.0, "belt torque at step {k}");
        assert_eq!(o.theta_link, 0.0, "link angle at step {k}");
        assert_eq!(o.omega_link, 0.0, "link velocity at step {k}");
    }
    // The motor really moved, but stayed inside the gap of +-5e-3 rad.
    assert!(max_m - min_m > 1e-3, "motor travel {}", max_m - min_m);
    assert!(max_delta < 5e-3, "max |delta| = {max_delta}");

    let mut no_gap = Plant::new(&PlantParams { backlash: 0.0, ..p }).unwrap();
    let mut max_belt = 0.0f64;
    for k in 0..1000 {
        let (tau, tau_ext) = input(k);
        no_gap.step(H, tau, tau_ext).unwrap();
        max_belt = max_belt.max(no_gap.outputs().tau_belt.abs());
    }
    assert!(
        max_belt > 0.01,
        "without backlash the belt carries {max_belt} N m"
    );
}

/// Breakaway: the static friction of the whole joint is `Fs_ratio (Fc_m + Fc_l)` = 0.15 N m.
/// Below it the joint only creeps at about `eps atanh(tau/0.15)` (the `tanh` regularisation),
/// above it it runs away. The motor starts at contact (`delta0 = backlash/2`) so that the test
/// measures friction alone: from the middle of the gap the motor would first cross 0.5 mrad
/// freely and hit the belt, and that impact alone slides the link by about 1.3e-3 rad.
#[test]
fn friction_holds_below_breakaway_and_releases_above() {
    let p = PlantParams {
        delta0: 0.5 * PlantParams::default().backlash,
        ..two_inertia()
    };
    assert!((p.fs_ratio * (p.fc_m + p.fc_l) - 0.15).abs() < 1e-15);
    let travel = |tau: f64| {
        let mut plant = Plant::new(&p).unwrap();
        run(&mut plant, 1000, |_| (tau, 0.0));
        let o = plant.outputs();
        (o.theta_link - (p.theta0 - p.delta0), o.omega_link)
    };
    let (below, creep) = travel(0.1);
    let (above, speed) = travel(0.3);
    println!(
        "after 1 s: 0.1 N m -> {below:.3e} rad ({creep:.3e} rad/s), 0.3 N m -> {above:.3} rad \
         ({speed:.3} rad/s)"
    );
    assert!(below.abs() < 2e-3, "0.1 N m moved the link by {below}");
    assert!(creep.abs() < p.eps, "0.1 N m: link velocity {creep}");
    assert!(above > 0.5, "0.3 N m moved the link by only {above}");
    assert!(speed > 1.0, "0.3 N m: link velocity {speed}");
}

/// The current loop saturates the command at `tau_sat`, and droop lowers the torque by
/// `a (tau/tau_sat)^2` relative once the lag has settled.
#[test]
fn saturation_and_droop_shape_the_motor_torque() {
    let p = two_inertia();
    let settled = |tau: f64| {
        let mut plant = Plant::new(&p).unwrap();
        // 20 ms = 100 current time constants.
        run(&mut plant, 20, |_| (tau, 0.0));
        plant.outputs().tau_motor
    };
    let a = p.droop;
    for tau in [1.0, 20.0, -30.0, 44.0] {
        let got = settled(tau);
        let relative = (tau - got) / tau;
        let expected = a * (tau / p.tau_sat).powi(2);
        assert!(
            (relative - expected).abs() < 1e-12,
            "tau = {tau}: droop {relative} vs {expected}"
        );
    }
    let limit = p.tau_sat * (1.0 - a);
    for tau in [44.7, 100.0, 1e6] {
        assert!((settled(tau) - limit).abs() < 1e-12 * limit, "tau = {tau}");
        assert!(
            (settled(-tau) + limit).abs() < 1e-12 * limit,
            "tau = -{tau}"
        );
    }
}

/// The current lag is first order with time constant `tau_cur`: one 1 ms step from rest gives
/// `tau_i = tau (1 - e^{-H/tau_cur})`, then droop.
#[test]
fn current_loop_lags_by_tau_cur() {
    let p = PlantParams {
        droop: 0.0,
        ..two_inertia()
    };
    let mut plant = Plant::new(&p).unwrap();
    plant.step(2e-4, 1.0, 0.0).unwrap();
    let expected = 1.0 - (-1.0f64).exp();
    assert!((plant.outputs().tau_motor - expected).abs() < 1e-14);
}

/// Quantisation: every reading is a whole number of counts `q = 2 pi/counts`, within `q/2` of
/// the motor angle, and a slow sweep steps through the readings one count at a time.
#[test]
fn encoder_reading_steps_by_one_count() {
    let p = PlantParams {
        counts: 1000,
        ..two_inertia()
    };
    let q = 2.0 * PI / 1000.0;
    let mut plant = Plant::new(&p).unwrap();
    let mut levels = 0;
    let mut last = plant.outputs().theta;
    for _ in 0..1500 {
        plant.step(H, 0.2, 0.0).unwrap();
        let o = plant.outputs();
        let s = state(&plant);
        let counts = o.theta / q;
        assert!(
            (counts - counts.round()).abs() < 1e-9,
            "theta = {} is not on the grid",
            o.theta
        );
        assert!((o.theta - s[0]).abs() <= 0.5 * q * (1.0 + 1e-12));
        if o.theta != last {
            assert!(
                ((o.theta - last) - q).abs() < 1e-12,
                "reading jumped from {last} to {}",
                o.theta
            );
            levels += 1;
            last = o.theta;
        }
    }
    assert!(levels > 20, "only {levels} count changes");

    let mut raw = Plant::new(&PlantParams { counts: 0, ..p }).unwrap();
    run(&mut raw, 100, |_| (0.2, 0.0));
    assert_eq!(raw.outputs().theta, state(&raw)[0]);
}

/// Rigid limit: a stiff, well-damped belt with no friction, backlash or droop and a fast current
/// loop behaves like the rigid model: over 2 s of the accuracy input, `theta_link` of model 1
/// stays within 1e-4 of the largest `|theta|` of model 0.
#[test]
fn stiff_belt_approaches_the_rigid_model() {
    let rigid_params = PlantParams::default();
    let p = PlantParams {
        model: PlantModel::TwoInertia,
        k_belt: 1e6,
        c_belt: 30.0,
        fc_m: 0.0,
        fc_l: 0.0,
        backlash: 0.0,
        droop: 0.0,
        tau_cur: 1e-5,
        h_max: 1e-5,
        ..rigid_params
    };
    let mut rigid = Plant::new(&rigid_params).unwrap();
    let mut belt = Plant::new(&p).unwrap();
    let (mut max_diff, mut max_theta, mut max_friction_diff) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..2000u64 {
        let (tau, tau_ext) = (chirp(k as f64 * H), pulse(k));
        rigid.step(H, tau, tau_ext).unwrap();
        belt.step(H, tau, tau_ext).unwrap();
        let (r, b) = (rigid.outputs(), belt.outputs());
        max_diff = max_diff.max((b.theta_link - r.theta).abs());
        max_theta = max_theta.max(r.theta.abs());
        max_friction_diff = max_friction_diff.max((b.tau_friction - r.tau_friction).abs());
    }
    println!(
        "rigid limit: max |theta_link - theta_rigid| = {max_diff:.3e} rad, max |theta| = \
         {max_theta:.3} rad, max friction difference {max_friction_diff:.3e} N m"
    );
    assert!(max_theta > 0.5);
    assert!(max_diff <= 1e-4 * max_theta, "difference {max_diff:e}");
    // The friction outputs agree too (viscous only on both models here).
    assert!(max_friction_diff < 1e-3);
}

/// The rigid model at rest from a tiny motion: its state goes to 0, never through the
/// subnormal numbers (without the flush it passed through them and settled on them).
#[test]
fn the_rigid_model_leaves_no_subnormal_state() {
    let mut plant = Plant::new(&PlantParams::default()).unwrap();
    plant.load_state(&[1e-100, -1e-100, 0.0]).unwrap();
    for k in 0..200_000 {
        assert_eq!(plant.step(H, 0.0, 0.0).unwrap(), StepOutcome::Completed);
        let mut s = [0.0; 3];
        plant.save_state(&mut s).unwrap();
        assert!(
            s.iter().all(|v| !v.is_subnormal()),
            "a subnormal state after step {k}: {s:?}"
        );
    }
}

/// A motion dying out under friction never leaves subnormal numbers in the state (x86 takes
/// about a hundred times as long for an operation on one): the link released at 1e-100 rad/s
/// decays past 1e-308 within a few milliseconds, and without the flush its velocity went
/// subnormal and stayed at 5e-324 for good, making every later step of a resting joint about
/// 15 times as costly. Checked after every 1 ms step over 2 s under both integrators, with
/// the motor at rest and with the motor side creeping too.
#[test]
fn a_dying_motion_leaves_no_subnormal_state() {
    use joint::Integrator;

    for integrator in [Integrator::Adaptive, Integrator::FixedRk4] {
        for start in [
            [0.0, 0.0, 0.0, 1e-100, 0.0, 0.0],
            [1e-120, -1e-90, 0.0, 1e-100, 1e-130, 0.0],
        ] {
            let mut plant = Plant::new(&PlantParams {
                integrator,
                ..two_inertia()
            })
            .unwrap();
            plant.load_state(&start).unwrap();
            for k in 0..2000 {
                assert_eq!(plant.step(H, 0.0, 0.0).unwrap(), StepOutcome::Completed);
                let s = state(&plant);
                assert!(
                    s.iter().all(|v| !v.is_subnormal()),
                    "{integrator:?} from {start:?}: a subnormal state after step {k}: {s:?}"
                );
            }
            // At rest in the end: the velocities and the current flushed to exactly 0, the
            // angles where the dying motion left them (the flush only removes what no
            // quantity could resolve).
            let end = state(&plant);
            assert!(
                end[1] == 0.0
                    && end[3] == 0.0
                    && end[4] == 0.0
                    && end[0].abs() < 1e-90
                    && end[2].abs() < 1e-90,
                "{integrator:?} from {start:?}: {end:?}"
            );
        }
    }
}
