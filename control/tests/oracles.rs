//! The oracle tables of the specification (sections 4 and 6), computed by the analysis module
//! with the paper's parameters.
//!
//! Each oracle is written as it is printed there and checked to half a unit of its last printed
//! digit, which is at least three significant digits wherever the table prints that many.

// The analysis comes with the `std` feature.
#![cfg(feature = "std")]

use fsic::analysis::{
    hinf_norm, inertia_stability_range, ContinuousLoop, Criterion, DiscreteLoop, LoopDelay, Plant,
    Response,
};
use fsic::controller::{ControllerParams, QMode};

const FREQS: [f64; 5] = [0.1, 0.4, 0.7, 1.0, 2.0];

fn params(q_mode: QMode) -> ControllerParams {
    ControllerParams {
        q_mode,
        ..ControllerParams::default()
    }
}

fn nominal(q_mode: QMode) -> ContinuousLoop {
    let p = params(q_mode);
    ContinuousLoop::new(&p, Plant::nominal(&p)).unwrap()
}

/// `got` agrees with the oracle printed as `want` to half a unit of its last printed digit.
fn assert_oracle(what: &str, got: f64, want: &str) {
    let w: f64 = want.parse().unwrap();
    let decimals = want.split('.').nth(1).map_or(0, str::len);
    let tol = 0.5 * 10f64.powi(-(decimals as i32)) * (1.0 + 1e-9);
    assert!(
        (got - w).abs() <= tol,
        "{what}: {got} is not {want} (tolerance {tol})"
    );
}

fn assert_row(what: &str, cl: &ContinuousLoop, r: Response, want: [&str; 5]) {
    for (f, w) in FREQS.iter().zip(want) {
        let got = cl.response(r, *f).unwrap().norm();
        assert_oracle(&format!("{what} at {f} Hz"), got, w);
    }
}

#[test]
fn q_imp_magnitude_and_phase() {
    let cl = nominal(QMode::ImpedanceShaping);
    let want = [
        ("1.009", "-21.3"),
        ("1.102", "-76.0"),
        ("1.185", "-112.6"),
        ("1.216", "-136.9"),
        ("1.133", "179.6"),
    ];
    for (f, (mag, phase)) in FREQS.iter().zip(want) {
        let q = cl.response(Response::Q, *f).unwrap();
        assert_oracle(&format!("|Q_imp| at {f} Hz"), q.norm(), mag);
        assert_oracle(&format!("arg Q_imp at {f} Hz"), q.arg().to_degrees(), phase);
    }
}

#[test]
fn sensitivities() {
    let pd = nominal(QMode::None);
    let conv = nominal(QMode::Conventional);
    let fsic = nominal(QMode::ImpedanceShaping);
    let s_fb = ["0.0128", "0.0420", "0.0594", "0.0734", "0.1199"];
    assert_row("|S_fb|", &pd, Response::SensitivityFb, s_fb);
    // The feedback-only sensitivity does not depend on the Q filter.
    assert_row(
        "|S_fb| (FSIC parameters)",
        &fsic,
        Response::SensitivityFb,
        s_fb,
    );
    assert_row(
        "|S_tdof| without observer",
        &pd,
        Response::SensitivityTdof,
        s_fb,
    );
    assert_row(
        "|S_tdof| conventional",
        &conv,
        Response::SensitivityTdof,
        ["0.0004", "0.0055", "0.0135", "0.0232", "0.0665"],
    );
    assert_row(
        "|S_tdof| FSIC",
        &fsic,
        Response::SensitivityTdof,
        ["0.0048", "0.0544", "0.1082", "0.1515", "0.2559"],
    );
    assert_row(
        "|T_tdof| FSIC",
        &fsic,
        Response::ComplementaryTdof,
        ["1.0046", "1.0307", "1.0247", "1.0043", "0.9324"],
    );
    // S + T = 1.
    for f in FREQS {
        let s = fsic.response(Response::SensitivityTdof, f).unwrap();
        let t = fsic.response(Response::ComplementaryTdof, f).unwrap();
        assert!((s + t - 1.0).norm() < 1e-12);
        let s = pd.response(Response::SensitivityFb, f).unwrap();
        let t = pd.response(Response::ComplementaryFb, f).unwrap();
        assert!((s + t - 1.0).norm() < 1e-12);
    }
}

#[test]
fn compliance_of_the_four_modes() {
    let rows = [
        (
            QMode::None,
            ["0.3257", "0.2516", "0.1831", "0.1392", "0.0744"],
        ),
        (
            QMode::Conventional,
            ["0.01085", "0.03325", "0.04160", "0.04403", "0.04125"],
        ),
        (
            QMode::ImpedanceShaping,
            ["0.1213", "0.3263", "0.3333", "0.2872", "0.1587"],
        ),
        (
            QMode::Fspac,
            ["0.6476", "0.4594", "0.2821", "0.1705", "0.0315"],
        ),
    ];
    for (mode, want) in rows {
        assert_row(
            &format!("|Y/D| {mode:?}"),
            &nominal(mode),
            Response::Compliance,
            want,
        );
    }
}

#[test]
fn hinf_norms_of_t_tdof() {
    for (mode, value, freq) in [
        (QMode::ImpedanceShaping, "1.032", "0.48"),
        (QMode::Conventional, "1.061", "4.19"),
    ] {
        let cl = nominal(mode);
        let peak = hinf_norm(
            |f| cl.response(Response::ComplementaryTdof, f).unwrap().norm(),
            1e-3,
            1e3,
        )
        .unwrap();
        assert_oracle(&format!("||T_tdof|| {mode:?}"), peak.value, value);
        assert_oracle(&format!("peak frequency {mode:?}"), peak.freq_hz, freq);
    }
}

/// One row of the robust-stability table: `(lower, upper)` of `J/J_n`, `None` for no bound.
fn assert_range(mode: QMode, criterion: Criterion, lower: Option<&str>, upper: Option<&str>) {
    let p = params(mode);
    let range = inertia_stability_range(&p, p.bn, criterion).unwrap();
    let what = format!("{mode:?} {criterion:?}");
    match (range.lower, lower) {
        (Some(got), Some(want)) => assert_oracle(&format!("{what} lower"), got, want),
        (None, None) => {}
        (got, want) => panic!("{what} lower: {got:?} vs {want:?}"),
    }
    match (range.upper, upper) {
        (Some(got), Some(want)) => assert_oracle(&format!("{what} upper"), got, want),
        (None, None) => {}
        (got, want) => panic!("{what} upper: {got:?} vs {want:?}"),
    }
}

#[test]
fn stability_continuous() {
    assert_range(QMode::None, Criterion::Continuous, None, None);
    assert_range(
        QMode::Conventional,
        Criterion::Continuous,
        None,
        Some("56.2"),
    );
    assert_range(
        QMode::ImpedanceShaping,
        Criterion::Continuous,
        None,
        Some("34.57"),
    );
}

#[test]
fn stability_sampled_gauss_seidel() {
    let c = Criterion::Discrete(LoopDelay::GaussSeidel);
    assert_range(QMode::None, c, Some("0.0514"), None);
    assert_range(QMode::Conventional, c, Some("0.0607"), Some("54.77"));
    assert_range(QMode::ImpedanceShaping, c, Some("0.0383"), Some("34.46"));
}

#[test]
fn stability_sampled_jacobi() {
    let c = Criterion::Discrete(LoopDelay::Jacobi);
    assert_range(QMode::None, c, Some("0.1294"), None);
    assert_range(QMode::Conventional, c, Some("0.1529"), Some("53.72"));
    assert_range(QMode::ImpedanceShaping, c, Some("0.0972"), Some("34.25"));
}

#[test]
fn stability_small_gain() {
    assert_range(QMode::None, Criterion::SmallGain, Some("0.46"), None);
    assert_range(
        QMode::Conventional,
        Criterion::SmallGain,
        Some("0.50"),
        Some("17.5"),
    );
    assert_range(
        QMode::ImpedanceShaping,
        Criterion::SmallGain,
        Some("0.41"),
        Some("34.57"),
    );
}

#[test]
fn stability_boundaries_are_where_the_verdict_flips() {
    // Just inside and just outside the FSIC Gauss-Seidel upper bound.
    let p = params(QMode::ImpedanceShaping);
    let range =
        inertia_stability_range(&p, p.bn, Criterion::Discrete(LoopDelay::GaussSeidel)).unwrap();
    let upper = range.upper.unwrap();
    let at = |ratio: f64| {
        DiscreteLoop::new(
            &p,
            Plant::new(ratio * p.jn, p.bn).unwrap(),
            LoopDelay::GaussSeidel,
        )
        .unwrap()
        .stability()
    };
    assert!(at(upper * 0.999).stable && at(upper * 0.999).margin < 1.0);
    assert!(!at(upper * 1.001).stable && at(upper * 1.001).margin > 1.0);
}

#[test]
fn tracking_error_of_fsic() {
    let rows = [
        (true, 1.0, ["0.0001", "0.0007", "0.0017", "0.0029"]),
        (false, 1.0, ["0.0128", "0.0420", "0.0594", "0.0734"]),
        (true, 2.0, ["0.0004", "0.0193", "0.0625", "0.1117"]),
        (false, 2.0, ["0.0124", "0.0352", "0.0836", "0.1529"]),
    ];
    for (feedforward, ratio, want) in rows {
        let p = ControllerParams {
            feedforward,
            ..ControllerParams::default()
        };
        let cl = ContinuousLoop::new(&p, Plant::new(ratio * p.jn, p.bn).unwrap()).unwrap();
        for (f, w) in [0.1, 0.4, 0.7, 1.0].iter().zip(want) {
            let got = cl.response(Response::TrackingError, *f).unwrap().norm();
            assert_oracle(
                &format!("|e/r| ff {feedforward} J {ratio} J_n at {f} Hz"),
                got,
                w,
            );
        }
    }
}

#[test]
fn sampled_compliance_is_close_to_continuous() {
    // The 1 kHz loop stays within 2 % of the continuous compliance from 0.1 to 2 Hz; FSPAC at
    // 2 Hz is the largest deviation, 1.3 % below (held to 0.987 +- 0.001 below).
    for mode in [
        QMode::None,
        QMode::Conventional,
        QMode::ImpedanceShaping,
        QMode::Fspac,
    ] {
        let p = params(mode);
        let cl = ContinuousLoop::new(&p, Plant::nominal(&p)).unwrap();
        let dl = DiscreteLoop::new(&p, Plant::nominal(&p), LoopDelay::GaussSeidel).unwrap();
        for f in FREQS {
            let c = cl.response(Response::Compliance, f).unwrap().norm();
            let d = dl.response(Response::Compliance, f).unwrap().norm();
            assert!((d / c - 1.0).abs() < 0.02, "{mode:?} {f} Hz: {d} vs {c}");
        }
    }
    let p = params(QMode::Fspac);
    let cl = ContinuousLoop::new(&p, Plant::nominal(&p)).unwrap();
    let dl = DiscreteLoop::new(&p, Plant::nominal(&p), LoopDelay::GaussSeidel).unwrap();
    let ratio = dl.response(Response::Compliance, 2.0).unwrap().norm()
        / cl.response(Response::Compliance, 2.0).unwrap().norm();
    assert!((ratio - 0.987).abs() < 0.001, "{ratio}");
}
