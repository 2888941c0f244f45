//! The controller closing the loop around the linear plant in process, no FMI: the steady-state
//! compliance `|theta/tau_ext|` measured the way the co-simulation experiment measures it.
//!
//! The plant `P = 1/(J_n s^2 + B_n s)` is discretised exactly (ZOH) at `Ts = 1 ms`; the external
//! torque `0.5 sin(2 pi f t_k)` and the command are held over each step; the controller ticks
//! first (Gauss-Seidel). After 5 s of settling (the slowest closed-loop pole, the PD pole near
//! -2.9 rad/s, has decayed by e^-14 by then) `theta_k` is fitted by least squares with
//! `a sin + b cos + c` over a whole number of periods.

// The analysis comes with the `std` feature.
#![cfg(feature = "std")]

use fsic::analysis::{DiscreteLoop, LoopDelay, Plant, Response};
use fsic::controller::{Controller, ControllerParams, QMode};
use fsic::lti::{DiscreteFilter, Discretisation, TransferFunction};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

const AMPLITUDE: f64 = 0.5;
const SETTLE_S: f64 = 5.0;
const FREQS: [f64; 5] = [0.1, 0.4, 0.7, 1.0, 2.0];

/// Amplitude of the least-squares fit `a sin(w t) + b cos(w t) + c` to `y` at `t`.
fn sine_amplitude(t: &[f64], y: &[f64], w: f64) -> f64 {
    let mut m = Matrix3::<f64>::zeros();
    let mut v = Vector3::<f64>::zeros();
    for (&tk, &yk) in t.iter().zip(y) {
        let row = Vector3::new((w * tk).sin(), (w * tk).cos(), 1.0);
        m += row * row.transpose();
        v += row * yk;
    }
    let x = m.lu().solve(&v).unwrap();
    x[0].hypot(x[1])
}

/// Samples per fit window: the fewest whole periods that give a whole number of samples and at
/// least 2000 of them.
fn fit_samples(f: f64, ts: f64) -> usize {
    (1..100)
        .map(|m| m as f64 / (f * ts))
        .find(|n| (n - n.round()).abs() < 1e-6 && *n >= 2000.0 - 1e-6)
        .unwrap()
        .round() as usize
}

fn measured_compliance(p: &ControllerParams, f: f64) -> f64 {
    let mut ctl = Controller::new(p).unwrap();
    let tf = TransferFunction::new(&[1.0], &[0.0, p.bn, p.jn]).unwrap();
    let mut plant = DiscreteFilter::from_tf(&tf, Discretisation::Zoh, p.ts).unwrap();
    let settle = (SETTLE_S / p.ts).round() as usize;
    let n = fit_samples(f, p.ts);
    let w = 2.0 * PI * f;
    let (mut t, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..settle + n {
        let tk = k as f64 * p.ts;
        let theta = plant.output(0.0);
        let out = ctl.step(0.0, theta);
        assert!(!out.saturated);
        plant.advance(out.tau + AMPLITUDE * (w * tk).sin());
        if k >= settle {
            t.push(tk);
            y.push(theta);
        }
    }
    sine_amplitude(&t, &y, w) / AMPLITUDE
}

#[test]
fn sine_fit_recovers_a_known_sine() {
    let w = 2.0 * PI * 0.7;
    let t: Vec<f64> = (0..10000).map(|k| k as f64 * 1e-3).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&tk| 0.3 * (w * tk + 0.4).sin() + 0.1)
        .collect();
    assert!((sine_amplitude(&t, &y, w) - 0.3).abs() < 1e-12);
    assert_eq!(fit_samples(0.7, 1e-3), 10000);
    assert_eq!(fit_samples(2.0, 1e-3), 2000);
}

/// Measures the five compliance values of `mode` and holds them to the continuous oracle
/// (specification section 4) and to the analysis of the same sampled loop.
fn check_mode(mode: QMode, oracle: [f64; 5]) {
    let p = ControllerParams {
        q_mode: mode,
        ..ControllerParams::default()
    };
    let sampled = DiscreteLoop::new(&p, Plant::nominal(&p), LoopDelay::GaussSeidel).unwrap();
    for (f, want) in FREQS.iter().zip(oracle) {
        let got = measured_compliance(&p, *f);
        let analysed = sampled.response(Response::Compliance, *f).unwrap().norm();
        println!(
            "{mode:?} {f} Hz: measured {got:.5} ({:+.3} % of the oracle {want}), sampled analysis \
             {analysed:.5} ({:+.1e} relative)",
            100.0 * (got / want - 1.0),
            got / analysed - 1.0
        );
        // Within 2 % of the continuous-time oracle: the 1 kHz sampling alone moves the
        // compliance by up to 1.3 % (FSPAC at 2 Hz).
        assert!(
            (got / want - 1.0).abs() < 0.02,
            "{mode:?} {f} Hz: {got} vs oracle {want}"
        );
        // Within 1e-5 (relative) of the analysis of the same sampled loop: the loop is exactly the
        // analysed one, so what is left is the settling residue of the fit (about 1e-7).
        assert!(
            (got / analysed - 1.0).abs() < 1e-5,
            "{mode:?} {f} Hz: {got} vs sampled analysis {analysed}"
        );
    }
}

#[test]
fn compliance_pd_only() {
    check_mode(QMode::None, [0.3257, 0.2516, 0.1831, 0.1392, 0.0744]);
}

#[test]
fn compliance_conventional_dob() {
    check_mode(
        QMode::Conventional,
        [0.01085, 0.03325, 0.04160, 0.04403, 0.04125],
    );
}

#[test]
fn compliance_fsic() {
    check_mode(
        QMode::ImpedanceShaping,
        [0.1213, 0.3263, 0.3333, 0.2872, 0.1587],
    );
}

#[test]
fn compliance_fspac() {
    // FSPAC at 2 Hz sits 1.3 % below the continuous value.
    check_mode(QMode::Fspac, [0.6476, 0.4594, 0.2821, 0.1705, 0.0315]);
}
