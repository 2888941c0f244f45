//! What a metric refuses rather than answers: a spec out of its domain (a stability window
//! that is not positive and finite, a negative settling time), an input with nothing to
//! compare against (an all-zero excitation), and a frequency the recorded rows cannot
//! resolve (at or above half their sampling rate).

use std::f64::consts::PI;

use measure::{Compliance, MetricError, Rows, Stability, Thresholds};

/// `stop / h` rows `h` apart of `y = 0.3 sin(2 pi f t)` and `u = u(t)`.
fn rows(stop: f64, h: f64, f: f64, u: &dyn Fn(f64) -> f64) -> Rows {
    let n = (stop / h).round() as usize;
    let time: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
    Rows {
        columns: vec![
            (
                "y".into(),
                time.iter()
                    .map(|&t| 0.3 * (2.0 * PI * f * t).sin())
                    .collect(),
            ),
            ("u".into(), time.iter().map(|&t| u(t)).collect()),
        ],
        time,
        ended: None,
    }
}

fn spec_message(e: MetricError) -> String {
    match e {
        MetricError::Spec { .. } => e.to_string(),
        other => panic!("not a spec error: {other:?}"),
    }
}

fn compliance(f: f64, settle: f64) -> Compliance {
    Compliance {
        output: "y".into(),
        input: "u".into(),
        f,
        settle,
    }
}

#[test]
fn a_stability_window_must_be_positive_and_finite() {
    let r = rows(10.0, 1e-3, 1.0, &|_| 0.0);
    for window in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
        let s = Stability {
            variable: "y".into(),
            offset: 0.01,
            window,
            thresholds: Thresholds::default(),
            saturation: None,
        };
        assert!(s.check().is_err(), "{window}");
        let message = spec_message(s.evaluate(&r).unwrap_err());
        assert!(
            message.starts_with("stability: window ")
                && message.contains("must be positive and finite"),
            "{message}"
        );
    }
}

#[test]
fn compliance_refuses_a_negative_settling_time() {
    let r = rows(10.0, 1e-3, 1.0, &|t| (2.0 * PI * (t - 1e-3)).sin());
    for settle in [-0.5, f64::NAN] {
        let c = compliance(1.0, settle);
        assert!(c.check().is_err());
        let message = spec_message(c.evaluate(&r).unwrap_err());
        assert!(message.contains("settle"), "{message}");
    }
    assert!(compliance(1.0, 0.0).evaluate(&r).is_ok());
}

#[test]
fn compliance_on_an_input_without_excitation_is_an_error() {
    let r = rows(10.0, 1e-3, 1.0, &|_| 0.0);
    let message = spec_message(compliance(1.0, 2.0).evaluate(&r).unwrap_err());
    assert!(
        message.contains("the input u has no component at 1 Hz"),
        "{message}"
    );
}

#[test]
fn a_frequency_at_or_above_half_the_row_rate_is_an_error() {
    // Rows 10 ms apart (a run recorded every 10th step of 1 ms): 50 Hz is half their rate.
    let h = 0.01;
    let r = rows(10.0, h, 1.0, &|t| (2.0 * PI * 49.0 * (t - h)).sin());
    for f in [50.0, 70.0] {
        let message = spec_message(compliance(f, 2.0).evaluate(&r).unwrap_err());
        assert!(
            message.contains("at or above half the sampling rate of the recorded rows (50 Hz"),
            "{message}"
        );
    }
    assert!(compliance(49.0, 2.0).evaluate(&r).is_ok());
}
