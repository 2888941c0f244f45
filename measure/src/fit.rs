//! Least-squares sine fit: the steady-state amplitude and phase of a co-simulated signal at a
//! known frequency.
//!
//! Over the samples `(t_i, y_i)` of a window the model `y = a sin(w t) + b cos(w t) + c` is
//! fitted by solving the 3x3 normal equations; then `y = A sin(w t + phi) + c` with
//! `A = sqrt(a^2 + b^2)`, `phi = atan2(b, a)`. Over whole periods the three regressors are
//! nearly orthogonal, so harmonics of a nonlinear response (the two-inertia plant) leak into
//! `A` only through the window's rounding to samples. The residual RMS, reported next to `A`,
//! measures how far the signal is from a sine (friction and backlash distortion).

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

/// A fitted sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineFit {
    /// Amplitude `A`.
    pub amplitude: f64,
    /// Phase `phi` relative to `sin(w t)`, rad, in `(-pi, pi]`.
    pub phase: f64,
    /// Offset `c`.
    pub offset: f64,
    /// RMS of `y - fit` over the window.
    pub residual_rms: f64,
    /// Samples used.
    pub samples: usize,
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// `t` and `y` differ in length.
    #[error("{t} times but {y} values")]
    Length {
        /// Times.
        t: usize,
        /// Values.
        y: usize,
    },
    /// Fewer than 8 samples fall into the window.
    #[error("only {0} samples in the fit window (8 needed)")]
    TooShort(usize),
    /// A sample is NaN or infinite.
    #[error("the value at t = {} is not finite", cosim::recorder::Num(*.0))]
    NonFinite(f64),
    /// The normal equations are singular (the window is far shorter than a period).
    #[error("the normal equations are singular")]
    Singular,
}

/// Fits `y(t)` at `freq_hz` over the samples with `t_start <= t < t_end`.
pub fn fit_sine(
    t: &[f64],
    y: &[f64],
    freq_hz: f64,
    t_start: f64,
    t_end: f64,
) -> Result<SineFit, FitError> {
    if t.len() != y.len() {
        return Err(FitError::Length {
            t: t.len(),
            y: y.len(),
        });
    }
    // Row times are multiples of the step; the tolerance keeps t_start itself and leaves out
    // t_end, so a window of n whole periods at a grid-aligned frequency holds n T/H samples.
    let eps = 1e-9 * t_end.abs().max(1.0);
    let w = 2.0 * PI * freq_hz;
    let mut m = Matrix3::<f64>::zeros();
    let mut rhs = Vector3::<f64>::zeros();
    let mut n = 0usize;
    for (&ti, &yi) in t.iter().zip(y) {
        if ti < t_start - eps || ti >= t_end - eps {
            continue;
        }
        if !yi.is_finite() {
            return Err(FitError::NonFinite(ti));
        }
        let x = Vector3::new((w * ti).sin(), (w * ti).cos(), 1.0);
        m += x * x.transpose();
        rhs += x * yi;
        n += 1;
    }
    if n < 8 {
        return Err(FitError::TooShort(n));
    }
    let coef = m.lu().solve(&rhs).ok_or(FitError::Singular)?;
    if coef.iter().any(|c| !c.is_finite()) {
        return Err(FitError::Singular);
    }
    let (a, b, c) = (coef[0], coef[1], coef[2]);
    let mut sq = 0.0;
    for (&ti, &yi) in t.iter().zip(y) {
        if ti < t_start - eps || ti >= t_end - eps {
            continue;
        }
        let r = yi - (a * (w * ti).sin() + b * (w * ti).cos() + c);
        sq += r * r;
    }
    Ok(SineFit {
        amplitude: a.hypot(b),
        phase: b.atan2(a),
        offset: c,
        residual_rms: (sq / n as f64).sqrt(),
        samples: n,
    })
}

/// RMS of `y` over the samples with `t_start <= t < t_end` (`None` when there are none).
pub fn rms(t: &[f64], y: &[f64], t_start: f64, t_end: f64) -> Option<f64> {
    let eps = 1e-9 * t_end.abs().max(1.0);
    let (sum, n) = t
        .iter()
        .zip(y)
        .filter(|(&ti, _)| ti >= t_start - eps && ti < t_end - eps)
        .fold((0.0, 0usize), |(s, n), (_, &v)| (s + v * v, n + 1));
    (n > 0).then(|| (sum / n as f64).sqrt())
}

/// Wraps an angle in degrees into `(-180, 180]`.
pub fn wrap_deg(x: f64) -> f64 {
    let r = (x + 180.0).rem_euclid(360.0) - 180.0;
    if r == -180.0 {
        180.0
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, h: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 * h).collect()
    }

    #[test]
    fn recovers_amplitude_phase_and_offset() {
        let t = grid(20001, 1e-3);
        let (f, amp, phi, c) = (0.7, 0.31, -2.1, 0.05);
        // A decaying transient before t = 5 s must not matter, a harmonic only a little.
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                amp * (2.0 * PI * f * t + phi).sin()
                    + c
                    + 3.0 * (-t * 3.0f64).exp() * (t < 5.0) as i32 as f64
            })
            .collect();
        let fit = fit_sine(&t, &y, f, 5.0, 5.0 + 4.0 / f).unwrap();
        assert!((fit.amplitude - amp).abs() < 1e-12, "{fit:?}");
        assert!((fit.phase - phi).abs() < 1e-11, "{fit:?}");
        assert!((fit.offset - c).abs() < 1e-12, "{fit:?}");
        assert!(fit.residual_rms < 1e-12);
        assert_eq!(fit.samples, 5715);

        let y3: Vec<f64> = t
            .iter()
            .map(|&t| (2.0 * PI * 2.0 * t).sin() + 0.1 * (2.0 * PI * 6.0 * t).sin())
            .collect();
        let fit = fit_sine(&t, &y3, 2.0, 5.0, 10.0).unwrap();
        assert!((fit.amplitude - 1.0).abs() < 1e-9, "{fit:?}");
        assert!(
            (fit.residual_rms - 0.1 / 2f64.sqrt()).abs() < 1e-6,
            "{fit:?}"
        );
        assert_eq!(fit.samples, 5000);
    }

    #[test]
    fn refuses_bad_windows_and_values() {
        let t = grid(100, 1e-3);
        let y = vec![0.0; 100];
        assert_eq!(
            fit_sine(&t, &y[..99], 1.0, 0.0, 1.0),
            Err(FitError::Length { t: 100, y: 99 })
        );
        assert_eq!(
            fit_sine(&t, &y, 1.0, 0.0, 0.005),
            Err(FitError::TooShort(5))
        );
        let mut bad = y.clone();
        bad[50] = f64::NAN;
        assert!(matches!(
            fit_sine(&t, &bad, 1.0, 0.0, 1.0),
            Err(FitError::NonFinite(_))
        ));
        // 30 ms of a 1e-3 Hz sine: sin and the constant are indistinguishable.
        assert_eq!(fit_sine(&t, &y, 1e-12, 0.0, 0.03), Err(FitError::Singular));
    }

    #[test]
    fn rms_and_wrapping() {
        let t = grid(1000, 1e-3);
        let y: Vec<f64> = t.iter().map(|&t| (2.0 * PI * 10.0 * t).sin()).collect();
        let r = rms(&t, &y, 0.0, 1.0).unwrap();
        assert!((r - 0.5f64.sqrt()).abs() < 1e-12, "{r}");
        assert_eq!(rms(&t, &y, 5.0, 6.0), None);
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(45.0), 45.0);
    }
}
