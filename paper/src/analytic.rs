//! The analytic side of every table and figure, from `fsic::analysis`.
//!
//! Two models answer each question: the continuous loop of the paper (`s` domain, the numbers of
//! FSIC-MATH section 4) and the sampled loop exactly as the FMUs run it at `Ts` under the given
//! master algorithm. The sampled one is what a co-simulation must reproduce: it maps the
//! sequence `d_k = tau_ext(t_k)` (or `r_k`) to `theta_k`, which is what the harness records
//! at `t_k`. The two differ by the sampling (a ZOH half-sample delay and the discretised
//! filters), which at these frequencies is a fraction of a percent.

use std::f64::consts::PI;

use fsic::analysis::{
    hinf_norm, holds, inertia_stability_range, ContinuousLoop, Criterion, DiscreteLoop, LoopDelay,
    Peak, Plant, Response, StabilityRange,
};
use fsic::controller::ControllerParams;
use fsic::QMode;
use nalgebra::Complex;

use crate::cases::ControllerCase;
use crate::error::PaperError;

type C64 = Complex<f64>;

/// Magnitude and phase (degrees, in `(-180, 180]`) of a complex response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polar {
    /// `|H|`.
    pub mag: f64,
    /// `arg H`, degrees.
    pub phase_deg: f64,
}

impl From<C64> for Polar {
    fn from(h: C64) -> Polar {
        Polar {
            mag: h.norm(),
            phase_deg: h.arg().to_degrees(),
        }
    }
}

/// A response of the continuous and of the sampled (Gauss-Seidel) loop at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Continuous time.
    pub continuous: Polar,
    /// Sampled loop at `Ts`, Gauss-Seidel.
    pub discrete: Polar,
}

fn context(what: String) -> impl FnOnce(fsic::analysis::AnalysisError) -> PaperError {
    move |e| PaperError::analysis(what, e)
}

/// A response of controller `p` around the plant `J = j_ratio J_n`, `B = B_n`, at `f_hz`.
pub fn response_pair(
    p: &ControllerParams,
    j_ratio: f64,
    r: Response,
    f_hz: f64,
) -> Result<Pair, PaperError> {
    let what = || format!("{r:?} at {f_hz} Hz, J/J_n = {j_ratio}");
    let plant = Plant::new(j_ratio * p.jn, p.bn).map_err(context(what()))?;
    let cl = ContinuousLoop::new(p, plant).map_err(context(what()))?;
    let dl = DiscreteLoop::new(p, plant, LoopDelay::GaussSeidel).map_err(context(what()))?;
    Ok(Pair {
        continuous: cl.response(r, f_hz).map_err(context(what()))?.into(),
        discrete: dl.response(r, f_hz).map_err(context(what()))?.into(),
    })
}

/// Compliance `theta/tau_ext` of a controller on the nominal plant, rad/(N m).
pub fn compliance(c: QMode, f_hz: f64) -> Result<Pair, PaperError> {
    response_pair(&c.params(true), 1.0, Response::Compliance, f_hz)
}

/// Tracking of FSIC: `Y/R` and `E/R = 1 - Y/R`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingAnalytic {
    /// `Y/R`.
    pub tracking: Pair,
    /// `E/R`.
    pub error: Pair,
}

/// FSIC tracking with or without feedforward on the plant `J = j_ratio J_n`.
pub fn tracking(
    feedforward: bool,
    j_ratio: f64,
    f_hz: f64,
) -> Result<TrackingAnalytic, PaperError> {
    let p = QMode::ImpedanceShaping.params(feedforward);
    Ok(TrackingAnalytic {
        tracking: response_pair(&p, j_ratio, Response::Tracking, f_hz)?,
        error: response_pair(&p, j_ratio, Response::TrackingError, f_hz)?,
    })
}

/// The `J/J_n` stability ranges of a controller (`B = B_n`) by every criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityRanges {
    /// Continuous loop.
    pub continuous: StabilityRange,
    /// Sampled loop, Gauss-Seidel.
    pub gauss_seidel: StabilityRange,
    /// Sampled loop, Jacobi.
    pub jacobi: StabilityRange,
    /// Small-gain sufficient condition.
    pub small_gain: StabilityRange,
}

impl StabilityRanges {
    /// The sampled-loop range of a master algorithm.
    pub fn discrete(&self, delay: LoopDelay) -> StabilityRange {
        match delay {
            LoopDelay::GaussSeidel => self.gauss_seidel,
            LoopDelay::Jacobi => self.jacobi,
        }
    }
}

/// The stability ranges of `c` with plant friction `b`.
pub fn stability_ranges(c: QMode, b: f64) -> Result<StabilityRanges, PaperError> {
    let p = c.params(true);
    let range = |criterion: Criterion| {
        inertia_stability_range(&p, b, criterion).map_err(context(format!(
            "{} stability range ({criterion:?})",
            c.label()
        )))
    };
    Ok(StabilityRanges {
        continuous: range(Criterion::Continuous)?,
        gauss_seidel: range(Criterion::Discrete(LoopDelay::GaussSeidel))?,
        jacobi: range(Criterion::Discrete(LoopDelay::Jacobi))?,
        small_gain: range(Criterion::SmallGain)?,
    })
}

/// Whether the sampled loop of `c` is stable for `J = j_ratio J_n`, `B = b_ratio B_n`.
pub fn discrete_stable(
    c: QMode,
    j_ratio: f64,
    b_ratio: f64,
    delay: LoopDelay,
) -> Result<bool, PaperError> {
    let p = c.params(true);
    holds(&p, j_ratio, b_ratio * p.bn, Criterion::Discrete(delay)).map_err(context(format!(
        "{} stability at J/J_n = {j_ratio}, B/B_n = {b_ratio}",
        c.label()
    )))
}

/// The closed-loop mode of largest modulus of the sampled loop of `c` around `J = j_ratio J_n`:
/// `(|z|, f)` with `f = |arg z|/(2 pi Ts)` its frequency in Hz (the Nyquist frequency, 500 Hz
/// at 1 kHz, for a real negative `z`).
pub fn critical_mode(c: QMode, j_ratio: f64, delay: LoopDelay) -> Result<(f64, f64), PaperError> {
    let p = c.params(true);
    let plant =
        Plant::new(j_ratio * p.jn, p.bn).map_err(context(format!("plant at J/J_n = {j_ratio}")))?;
    let dl = DiscreteLoop::new(&p, plant, delay)
        .map_err(context(format!("{} sampled loop", c.label())))?;
    let a = dl.state_space().a;
    let z = a
        .complex_eigenvalues()
        .iter()
        .copied()
        .max_by(|x, y| x.norm().total_cmp(&y.norm()))
        .unwrap_or(C64::new(0.0, 0.0));
    Ok((z.norm(), z.arg().abs() / (2.0 * PI * p.ts)))
}

/// Compliant band over which [`HinfRow::s_band`] is taken, Hz.
pub const COMPLIANT_BAND: (f64, f64) = (0.3, 3.0);

/// H-infinity norms of `S` and `T` of one controller on the nominal plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfRow {
    /// `||S||_inf`, continuous (1e-3 .. 1e3 Hz).
    pub s_continuous: Peak,
    /// `||T||_inf`, continuous.
    pub t_continuous: Peak,
    /// `||S||_inf`, sampled loop, Gauss-Seidel (1e-3 Hz .. Nyquist).
    pub s_discrete: Peak,
    /// `||T||_inf`, sampled loop, Gauss-Seidel.
    pub t_discrete: Peak,
    /// Peak of the continuous `|S|` over the compliant band [`COMPLIANT_BAND`].
    pub s_band: Peak,
}

/// The H-infinity norms of `S = S_tdof` and `T = T_tdof` (for PD only these are `S_fb` and
/// `T_fb`).
pub fn hinf(c: QMode) -> Result<HinfRow, PaperError> {
    let p = c.params(true);
    let plant = Plant::nominal(&p);
    let what = || format!("{} H-infinity norms", c.label());
    let cl = ContinuousLoop::new(&p, plant).map_err(context(what()))?;
    let dl = DiscreteLoop::new(&p, plant, LoopDelay::GaussSeidel).map_err(context(what()))?;
    let nyquist = 0.5 / p.ts;
    let cont = |r: Response| {
        hinf_norm(
            |f| cl.response(r, f).map(|h| h.norm()).unwrap_or(f64::NAN),
            1e-3,
            1e3,
        )
        .map_err(context(what()))
    };
    let band = hinf_norm(
        |f| {
            cl.response(Response::SensitivityTdof, f)
                .map(|h| h.norm())
                .unwrap_or(f64::NAN)
        },
        COMPLIANT_BAND.0,
        COMPLIANT_BAND.1,
    )
    .map_err(context(what()))?;
    let disc = |r: Response| {
        hinf_norm(
            |f| dl.response(r, f).map(|h| h.norm()).unwrap_or(f64::NAN),
            1e-3,
            0.999 * nyquist,
        )
        .map_err(context(what()))
    };
    Ok(HinfRow {
        s_continuous: cont(Response::SensitivityTdof)?,
        t_continuous: cont(Response::ComplementaryTdof)?,
        s_discrete: disc(Response::SensitivityTdof)?,
        t_discrete: disc(Response::ComplementaryTdof)?,
        s_band: band,
    })
}

/// A Bode curve: frequency (Hz), magnitude, phase (degrees, unwrapped from the first point).
#[derive(Debug, Clone, PartialEq)]
pub struct Bode {
    /// Name in the legend and the CSV header.
    pub name: String,
    /// Frequencies, Hz.
    pub freq: Vec<f64>,
    /// Magnitudes.
    pub mag: Vec<f64>,
    /// Phases, degrees, continuous along the curve.
    pub phase_deg: Vec<f64>,
}

impl Bode {
    /// Samples `h` at `freq`.
    pub fn sample(name: &str, freq: &[f64], h: impl Fn(f64) -> C64) -> Bode {
        let mut phase_deg = Vec::with_capacity(freq.len());
        let mut mag = Vec::with_capacity(freq.len());
        let mut last: Option<f64> = None;
        for &f in freq {
            let v = h(f);
            mag.push(v.norm());
            let mut ph = v.arg().to_degrees();
            if let Some(prev) = last {
                // Unwrap: the step between neighbouring points is the shortest turn.
                ph += 360.0 * ((prev - ph) / 360.0).round();
            }
            last = Some(ph);
            phase_deg.push(ph);
        }
        Bode {
            name: name.to_string(),
            freq: freq.to_vec(),
            mag,
            phase_deg,
        }
    }
}

/// Paper Fig. 4: the conventional Q, the impedance-shaping Q and its compliance filter
/// `(-tau_u s + 1)/(tau_l s + 1)` alone.
pub fn q_filters(freq: &[f64]) -> Result<Vec<Bode>, PaperError> {
    let conv = QMode::Conventional.params(true);
    let fsic = QMode::ImpedanceShaping.params(true);
    let loop_of = |p: &ControllerParams| {
        ContinuousLoop::new(p, Plant::nominal(p)).map_err(context("Q filters".into()))
    };
    let (lc, lf) = (loop_of(&conv)?, loop_of(&fsic)?);
    let at = |f: f64| C64::new(0.0, 2.0 * PI * f);
    let (tau_u, tau_l) = (fsic.tau_u, fsic.tau_l);
    Ok(vec![
        Bode::sample("conventional Q", freq, |f| lc.eval(Response::Q, at(f))),
        Bode::sample("impedance-shaping Q", freq, |f| lf.eval(Response::Q, at(f))),
        Bode::sample("filter for compliance", freq, |f| {
            let s = at(f);
            (C64::new(1.0, 0.0) - s * tau_u) / (s * tau_l + 1.0)
        }),
    ])
}

/// A closed-loop response of the nominal plant for the figures.
fn nominal_curve(name: &str, c: QMode, r: Response, freq: &[f64]) -> Result<Bode, PaperError> {
    let p = c.params(true);
    let cl =
        ContinuousLoop::new(&p, Plant::nominal(&p)).map_err(context(format!("{name} curve")))?;
    Ok(Bode::sample(name, freq, |f| {
        cl.eval(r, C64::new(0.0, 2.0 * PI * f))
    }))
}

/// Paper Fig. 5: `S_fb`, `S_tdof` with the conventional Q, `S_tdof` with FSIC.
pub fn sensitivities(freq: &[f64]) -> Result<Vec<Bode>, PaperError> {
    Ok(vec![
        nominal_curve(
            "S_fb (feedback only)",
            QMode::None,
            Response::SensitivityFb,
            freq,
        )?,
        nominal_curve(
            "S_tdof conventional DOB",
            QMode::Conventional,
            Response::SensitivityTdof,
            freq,
        )?,
        nominal_curve(
            "S_tdof FSIC",
            QMode::ImpedanceShaping,
            Response::SensitivityTdof,
            freq,
        )?,
    ])
}

/// Paper Fig. 7: `T_fb`, `T_tdof` conventional, `T_tdof` FSIC.
pub fn complementary(freq: &[f64]) -> Result<Vec<Bode>, PaperError> {
    Ok(vec![
        nominal_curve(
            "T_fb (feedback only)",
            QMode::None,
            Response::ComplementaryFb,
            freq,
        )?,
        nominal_curve(
            "T_tdof conventional DOB",
            QMode::Conventional,
            Response::ComplementaryTdof,
            freq,
        )?,
        nominal_curve(
            "T_tdof FSIC",
            QMode::ImpedanceShaping,
            Response::ComplementaryTdof,
            freq,
        )?,
    ])
}

/// Analytic compliance curves `|Y/D|` (continuous, nominal plant) of the given controllers.
pub fn compliance_curves(controllers: &[QMode], freq: &[f64]) -> Result<Vec<Bode>, PaperError> {
    controllers
        .iter()
        .map(|&c| nominal_curve(c.label(), c, Response::Compliance, freq))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FSIC-MATH section 4, the `|Y/D|` rows.
    const COMPLIANCE_ORACLE: [(QMode, [f64; 5]); 4] = [
        (QMode::None, [0.3257, 0.2516, 0.1831, 0.1392, 0.0744]),
        (
            QMode::Conventional,
            [0.01085, 0.03325, 0.04160, 0.04403, 0.04125],
        ),
        (
            QMode::ImpedanceShaping,
            [0.1213, 0.3263, 0.3333, 0.2872, 0.1587],
        ),
        (QMode::Fspac, [0.6476, 0.4594, 0.2821, 0.1705, 0.0315]),
    ];
    const FREQS: [f64; 5] = [0.1, 0.4, 0.7, 1.0, 2.0];

    #[test]
    fn compliance_matches_the_oracle_and_the_sampled_loop_is_close() {
        for (c, want) in COMPLIANCE_ORACLE {
            for (f, w) in FREQS.iter().zip(want) {
                let pair = compliance(c, *f).unwrap();
                let rel = (pair.continuous.mag - w).abs() / w;
                assert!(rel < 2e-3, "{c:?} {f}: {} vs {w}", pair.continuous.mag);
                let rel_d = (pair.discrete.mag / pair.continuous.mag - 1.0).abs();
                assert!(rel_d < 1.5e-2, "{c:?} {f}: sampled {rel_d}");
            }
        }
    }

    #[test]
    fn tracking_error_matches_the_oracle() {
        // FSIC-MATH section 6: |e/r| of FSIC, with and without feedforward, J = J_n and 2 J_n.
        let cases: [(bool, f64, [f64; 4]); 4] = [
            (true, 1.0, [0.0001, 0.0007, 0.0017, 0.0029]),
            (false, 1.0, [0.0128, 0.0420, 0.0594, 0.0734]),
            (true, 2.0, [0.0004, 0.0193, 0.0625, 0.1117]),
            (false, 2.0, [0.0124, 0.0352, 0.0836, 0.1529]),
        ];
        for (ff, ratio, want) in cases {
            for (f, w) in [0.1, 0.4, 0.7, 1.0].iter().zip(want) {
                let a = tracking(ff, ratio, *f).unwrap();
                let got = a.error.continuous.mag;
                assert!(
                    (got - w).abs() < 6e-5,
                    "ff {ff} J {ratio} f {f}: {got} vs {w}"
                );
                // Y/R + E/R = 1
                let y = C64::from_polar(
                    a.tracking.continuous.mag,
                    a.tracking.continuous.phase_deg.to_radians(),
                );
                let e = C64::from_polar(got, a.error.continuous.phase_deg.to_radians());
                assert!((y + e - C64::new(1.0, 0.0)).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn stability_ranges_match_the_oracle_table() {
        // FSIC-MATH section 4: (controller, continuous upper, GS lower, GS upper, Jacobi lower,
        // Jacobi upper, small-gain lower, small-gain upper); None = no bound.
        type Row = (
            QMode,
            Option<f64>,
            f64,
            Option<f64>,
            f64,
            Option<f64>,
            f64,
            Option<f64>,
        );
        let rows: [Row; 3] = [
            (QMode::None, None, 0.0514, None, 0.1294, None, 0.46, None),
            (
                QMode::Conventional,
                Some(56.2),
                0.0607,
                Some(54.77),
                0.1529,
                Some(53.72),
                0.50,
                Some(17.5),
            ),
            (
                QMode::ImpedanceShaping,
                Some(34.57),
                0.0383,
                Some(34.46),
                0.0972,
                Some(34.25),
                0.41,
                Some(34.57),
            ),
        ];
        let close = |got: Option<f64>, want: Option<f64>, digits: f64| match (got, want) {
            (None, None) => true,
            (Some(g), Some(w)) => (g - w).abs() <= 0.5 * 10f64.powf(-digits) * 1.0001,
            _ => false,
        };
        let decimals = |x: f64| -> f64 {
            // Number of decimals the oracle prints.
            let s = format!("{x}");
            s.split('.').nth(1).map(|d| d.len() as f64).unwrap_or(0.0)
        };
        for (c, cu, gl, gu, jl, ju, sl, su) in rows {
            let r = stability_ranges(c, c.params(true).bn).unwrap();
            assert!(
                close(r.continuous.upper, cu, cu.map(decimals).unwrap_or(0.0)),
                "{c:?} {r:?}"
            );
            assert!(
                close(r.gauss_seidel.lower, Some(gl), decimals(gl)),
                "{c:?} {r:?}"
            );
            assert!(
                close(r.gauss_seidel.upper, gu, gu.map(decimals).unwrap_or(0.0)),
                "{c:?} {r:?}"
            );
            assert!(close(r.jacobi.lower, Some(jl), decimals(jl)), "{c:?} {r:?}");
            assert!(
                close(r.jacobi.upper, ju, ju.map(decimals).unwrap_or(0.0)),
                "{c:?} {r:?}"
            );
            assert!(
                close(r.small_gain.lower, Some(sl), decimals(sl)),
                "{c:?} {r:?}"
            );
            assert!(
                close(r.small_gain.upper, su, su.map(decimals).unwrap_or(0.0)),
                "{c:?} {r:?}"
            );
        }
    }

    #[test]
    fn hinf_of_t_matches_the_oracle() {
        let fsic = hinf(QMode::ImpedanceShaping).unwrap();
        assert!((fsic.t_continuous.value - 1.032).abs() < 5e-4, "{fsic:?}");
        assert!((fsic.t_continuous.freq_hz - 0.48).abs() < 5e-3, "{fsic:?}");
        let conv = hinf(QMode::Conventional).unwrap();
        assert!((conv.t_continuous.value - 1.061).abs() < 5e-4, "{conv:?}");
        assert!((conv.t_continuous.freq_hz - 4.19).abs() < 5e-3, "{conv:?}");
        // In the compliant band FSIC's sensitivity is larger: |S_tdof| at 2 Hz is 0.2559 and
        // grows with frequency, against 0.0665 for the conventional DOB.
        assert!(
            fsic.s_band.value > 0.2559 && conv.s_band.value < 0.2,
            "{fsic:?} {conv:?}"
        );
    }

    #[test]
    fn q_filter_curves_have_the_papers_shape() {
        let freq = crate::cases::log_space(0.01, 100.0, 401);
        let q = q_filters(&freq).unwrap();
        // FSIC-MATH section 4: |Q_imp| at 1 Hz is 1.216 with phase -136.9 degrees.
        let i = freq.iter().position(|&f| (f - 1.0).abs() < 1e-9).unwrap();
        assert!((q[1].mag[i] - 1.216).abs() < 5e-4, "{}", q[1].mag[i]);
        assert!(
            (q[1].phase_deg[i] + 136.9).abs() < 0.05,
            "{}",
            q[1].phase_deg[i]
        );
        // The compliance filter goes from 0 to -180 degrees; the unwrapped Q_imp to -270.
        assert!(q[2].phase_deg[0].abs() < 2.0 && (q[2].phase_deg[400] + 180.0).abs() < 2.0);
        assert!(
            (q[1].phase_deg[400] + 270.0).abs() < 3.0,
            "{}",
            q[1].phase_deg[400]
        );
        // The conventional Q is a low pass with its corner at 3 Hz.
        let j = freq.iter().position(|&f| (f - 3.0).abs() < 0.05).unwrap();
        assert!(
            (q[0].mag[j] - 0.5f64.sqrt()).abs() < 0.02,
            "{}",
            q[0].mag[j]
        );
    }

    #[test]
    fn curves_of_figures_5_and_7() {
        let freq = [0.4];
        let s = sensitivities(&freq).unwrap();
        assert!((s[0].mag[0] - 0.0420).abs() < 5e-5);
        assert!((s[1].mag[0] - 0.0055).abs() < 5e-5);
        assert!((s[2].mag[0] - 0.0544).abs() < 5e-5);
        let t = complementary(&freq).unwrap();
        assert!((t[2].mag[0] - 1.0307).abs() < 5e-5);
    }

    #[test]
    fn spectral_radius_crosses_one_at_the_boundary() {
        let r = stability_ranges(QMode::None, QMode::None.params(true).bn).unwrap();
        let lower = r.gauss_seidel.lower.unwrap();
        assert!(
            critical_mode(QMode::None, 1.01 * lower, LoopDelay::GaussSeidel)
                .unwrap()
                .0
                < 1.0
        );
        assert!(
            critical_mode(QMode::None, 0.99 * lower, LoopDelay::GaussSeidel)
                .unwrap()
                .0
                > 1.0
        );
        assert!(discrete_stable(QMode::None, 1.0, 1.0, LoopDelay::Jacobi).unwrap());
        let (rho, f) = critical_mode(QMode::None, lower, LoopDelay::GaussSeidel).unwrap();
        assert!(
            (rho - 1.0).abs() < 1e-6 && f > 0.0 && f <= 500.0,
            "{rho} {f}"
        );
        assert!(!discrete_stable(QMode::None, 0.9 * lower, 1.0, LoopDelay::GaussSeidel).unwrap());
    }
}
