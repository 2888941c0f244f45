//! The compliance runs of FSIC-MATH section 6 in closed loop on the two-inertia plant
//! (`model = 1`), for the four controllers (`q_mode` 0 to 3: PD only, conventional DOB, FSIC,
//! FSPAC) at 0.1, 0.4, 0.7, 1 and 2 Hz: the largest difference of `theta` and `theta_link`
//! between the plant on its default (adaptive) integrator and on the reference integrator
//! (the fixed-step RK4 at 625 ns, 1/16 of its default substep). Printed as a table.
//!
//! Two columns per signal, because the encoder is in the loop: with the default 2^24 x 10
//! counts, a difference of a fraction of a count in the motor angle can move one reading by a
//! count (3.7e-8 rad), the controller answers, and the loops part by more than any integration
//! error. So the table shows, with the encoder, the adaptive plant against the reference and
//! the reference at 1/16 against the reference at 1/8 (how far two converged integrations of
//! the same loop part); and without quantisation (`counts = 0`), where the difference is the
//! integration error alone, the adaptive plant against the reference.
//!
//! The loop is the harness's Gauss-Seidel with the controller first, as in
//! `scenarios/compliance.toml`: `theta_ref = 0`, `tau_ext = 0.5 sin(2 pi f t)` N m, `H = Ts =
//! 1 ms`, 20 s. The controller runs in process (crate `fsic`). The cost of these runs through
//! the FMI is the `fmi_step` bench of crate `joint_plant`.

use std::f64::consts::PI;

use fsic::{Controller, ControllerParams, QMode};
use joint::{Integrator, Plant, PlantModel, PlantParams, DEFAULT_H_MAX};

const H: f64 = 1e-3;
const STEPS: u64 = 20_000;
const AMPLITUDE: f64 = 0.5;

/// `(theta, theta_link)` after every step.
fn run(q_mode: QMode, frequency: f64, plant: &PlantParams) -> Vec<(f64, f64)> {
    let mut ctl = Controller::new(&ControllerParams {
        q_mode,
        ..ControllerParams::default()
    })
    .expect("default controller");
    let mut joint = Plant::new(plant).expect("valid plant");
    let mut out = Vec::with_capacity(STEPS as usize);
    for k in 0..STEPS {
        let t = k as f64 * H;
        let tau_ext = AMPLITUDE * (2.0 * PI * frequency * t).sin();
        let tau = ctl.step(0.0, joint.outputs().theta).tau;
        joint.step(H, tau, tau_ext).expect("step accepted");
        let o = joint.outputs();
        out.push((o.theta, o.theta_link));
    }
    out
}

/// Largest differences of `theta` and of `theta_link` between two runs.
fn gap(a: &[(f64, f64)], b: &[(f64, f64)]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0f64, 0.0f64), |(d, dl), (x, y)| {
        (d.max((x.0 - y.0).abs()), dl.max((x.1 - y.1).abs()))
    })
}

fn main() {
    let adaptive = PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    };
    let reference = PlantParams {
        integrator: Integrator::FixedRk4,
        h_max: DEFAULT_H_MAX / 16.0,
        ..adaptive
    };
    let cases: Vec<(QMode, f64)> = [
        QMode::None,
        QMode::Conventional,
        QMode::ImpedanceShaping,
        QMode::Fspac,
    ]
    .into_iter()
    .flat_map(|q| [0.1, 0.4, 0.7, 1.0, 2.0].map(move |f| (q, f)))
    .collect();
    let ref8 = PlantParams {
        h_max: DEFAULT_H_MAX / 8.0,
        ..reference
    };
    let quantised = |p: &PlantParams| PlantParams { counts: 0, ..*p };
    println!(
        "compliance runs on model 1, {} s, adaptive (tol {:e}) against RK4 at {:.0} ns; \
         largest differences in rad",
        STEPS as f64 * H,
        adaptive.tol,
        reference.h_max * 1e9
    );
    println!(
        "{:<17} {:>6} | {:>10} {:>10} {:>10} {:>10} | {:>10} {:>10} | {:>8}",
        "", "", "encoder:", "", "ref 1/16", "vs 1/8", "counts 0:", "", ""
    );
    println!(
        "{:<17} {:>6} | {:>10} {:>10} {:>10} {:>10} | {:>10} {:>10} | {:>8}",
        "controller",
        "f [Hz]",
        "theta",
        "theta_l",
        "theta",
        "theta_l",
        "theta",
        "theta_l",
        "max|th|"
    );
    // Two threads: the reference runs dominate.
    let rows: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = cases
            .chunks(cases.len().div_ceil(2))
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(q, f)| {
                            let r = run(q, f, &reference);
                            let enc = gap(&run(q, f, &adaptive), &r);
                            let own = gap(&run(q, f, &ref8), &r);
                            let raw = gap(
                                &run(q, f, &quantised(&adaptive)),
                                &run(q, f, &quantised(&reference)),
                            );
                            let travel = r.iter().fold(0.0f64, |m, x| m.max(x.0.abs()));
                            (q, f, enc, own, raw, travel)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("bench thread"))
            .collect()
    });
    let (mut worst_enc, mut worst_own, mut worst_raw) = (0.0f64, 0.0f64, 0.0f64);
    for (q, f, enc, own, raw, travel) in rows {
        println!(
            "{:<17} {f:>6.1} | {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e} | {:>10.2e} {:>10.2e} | \
             {travel:>8.4}",
            format!("{q:?}"),
            enc.0,
            enc.1,
            own.0,
            own.1,
            raw.0,
            raw.1
        );
        worst_enc = worst_enc.max(enc.0).max(enc.1);
        worst_own = worst_own.max(own.0).max(own.1);
        worst_raw = worst_raw.max(raw.0).max(raw.1);
    }
    println!(
        "largest: with the encoder {worst_enc:.2e} (the reference against itself at 1/8: \
         {worst_own:.2e}), without quantisation {worst_raw:.2e} rad"
    );
}
