//! The odd multisine of the frequency-response identification, and the estimate of a
//! frequency response from one co-simulation with it.
//!
//! Design ([`design`]): lines on the grid `k/T` of the period `T`, only odd `k`, spread
//! evenly on a log axis between two frequencies (the nearest odd `k` to each point of a log
//! grid, moved up where two would coincide). The even lines, and the odd lines left out
//! between the excited ones, carry no excitation: what the response shows there is distortion
//! (or noise). Every line has the same amplitude, chosen so that the RMS of the sum equals that
//! of a given sine. The phases start as Schroeder's, `phi_i = -pi i (i - 1)/N`, and are then
//! improved by iterative clipping: the signal is clipped at a level below its peak, the
//! phases of the clipped signal at the excited lines are kept, the amplitudes are restored,
//! and the best crest factor found is kept. Everything is deterministic: the same
//! [`MultisineSpec`] gives the same phases bit for bit.
//!
//! Estimate ([`estimate`]): over whole periods after settling, the discrete Fourier
//! coefficients of the response and of the stimulus at each excited line (as the FMU received
//! it, the stimulus at the row times); their ratio is the frequency response, and the
//! amplitude of the response at each unexcited line is the distortion.

use std::f64::consts::PI;

use cosim::signal::Signal;

/// What the multisine should be.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineSpec {
    /// Period `T`, s (lines at `k/T`).
    pub period: f64,
    /// Lowest and highest frequency to excite, Hz.
    pub band: (f64, f64),
    /// Excited lines.
    pub lines: usize,
    /// The RMS equals that of a sine of this amplitude.
    pub sine_amplitude: f64,
    /// Crest factor to reach (peak over RMS).
    pub crest_target: f64,
    /// Samples per period of the grid on which the phases are optimised.
    pub design_samples: usize,
    /// Clipping iterations.
    pub iterations: usize,
}

/// A designed multisine.
#[derive(Debug, Clone, PartialEq)]
pub struct Multisine {
    /// Period, s.
    pub period: f64,
    /// The excited harmonics `k` (frequencies `k/T`), odd, increasing.
    pub harmonics: Vec<usize>,
    /// Amplitude of every line.
    pub amplitude: f64,
    /// Phase of each line, rad, for `sin(2 pi f t + phi)`.
    pub phases: Vec<f64>,
    /// Crest factor with Schroeder's phases, on the design grid.
    pub crest_schroeder: f64,
    /// Crest factor of the optimised phases, on the design grid.
    pub crest_design: f64,
}

impl Multisine {
    /// The excited frequencies, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        self.harmonics
            .iter()
            .map(|&k| k as f64 / self.period)
            .collect()
    }

    /// The harness stimulus, every line explicit.
    pub fn signal(&self) -> Signal {
        Signal::Multisine {
            frequencies: self.frequencies(),
            amplitudes: vec![self.amplitude; self.harmonics.len()],
            phases: self.phases.clone(),
            offset: 0.0,
            start_time: 0.0,
        }
    }

    /// The RMS of the signal, `amplitude sqrt(N/2)`.
    pub fn rms(&self) -> f64 {
        self.amplitude * (self.harmonics.len() as f64 / 2.0).sqrt()
    }

    /// Peak over RMS of the stimulus as the harness evaluates it at `t_j = j step` over one
    /// period (what the FMU receives).
    pub fn crest_sampled(&self, step: f64) -> f64 {
        let signal = self.signal();
        let n = (self.period / step).round() as usize;
        let (mut peak, mut sq) = (0.0f64, 0.0);
        for j in 0..n {
            let v = signal.value(j as f64 * step);
            peak = peak.max(v.abs());
            sq += v * v;
        }
        peak / (sq / n as f64).sqrt()
    }
}

/// The odd harmonics: the nearest odd `k` to each of `n` log-spaced points of `[k_lo, k_hi]`,
/// each at least 2 above the one before.
pub fn odd_harmonics(period: f64, band: (f64, f64), n: usize) -> Vec<usize> {
    let odd = |x: f64| -> usize {
        let k = (((x - 1.0) / 2.0).round() * 2.0 + 1.0).max(1.0);
        k as usize
    };
    let k_lo = odd(band.0 * period);
    let k_hi = {
        let k = odd(band.1 * period);
        if k as f64 > band.1 * period + 1e-9 {
            k - 2
        } else {
            k
        }
    };
    let mut ks: Vec<usize> = Vec::with_capacity(n);
    for i in 0..n {
        let x = if n == 1 {
            k_lo as f64
        } else {
            k_lo as f64 * (k_hi as f64 / k_lo as f64).powf(i as f64 / (n - 1) as f64)
        };
        let mut k = odd(x);
        if let Some(&last) = ks.last() {
            k = k.max(last + 2);
        }
        ks.push(k);
    }
    ks
}

/// Sine table of one period on `m` samples: `sin(2 pi j/m)`.
fn sine_table(m: usize) -> Vec<f64> {
    (0..m)
        .map(|j| (2.0 * PI * j as f64 / m as f64).sin())
        .collect()
}

/// `sum_i a sin(2 pi k_i j/m + phi_i)` on the `m` samples.
fn synthesise(ks: &[usize], a: f64, phases: &[f64], table: &[f64]) -> Vec<f64> {
    let m = table.len();
    let quarter = m / 4;
    let mut x = vec![0.0; m];
    for (&k, &phi) in ks.iter().zip(phases) {
        let (c, s) = (a * phi.cos(), a * phi.sin());
        let mut idx = 0usize;
        for v in x.iter_mut() {
            // sin(w + phi) = sin w cos phi + cos w sin phi, cos w = sin(w + pi/2).
            *v += c * table[idx] + s * table[(idx + quarter) % m];
            idx = (idx + k) % m;
        }
    }
    x
}

fn crest(x: &[f64]) -> f64 {
    let peak = x.iter().fold(0.0f64, |p, v| p.max(v.abs()));
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    peak / rms
}

/// The phase of `x` at harmonic `k` for `sin(2 pi k j/m + phi)`.
fn phase_at(x: &[f64], k: usize, table: &[f64]) -> f64 {
    let m = table.len();
    let quarter = m / 4;
    let (mut s, mut c) = (0.0, 0.0);
    let mut idx = 0usize;
    for v in x {
        s += v * table[idx];
        c += v * table[(idx + quarter) % m];
        idx = (idx + k) % m;
    }
    // x = A sin(w + phi) = A cos phi sin w + A sin phi cos w.
    c.atan2(s)
}

/// Designs the multisine of `spec`.
pub fn design(spec: &MultisineSpec) -> Multisine {
    let ks = odd_harmonics(spec.period, spec.band, spec.lines);
    let n = ks.len();
    let amplitude = spec.sine_amplitude / (n as f64).sqrt();
    // The design grid needs a multiple of 4 samples (the cosine is the sine a quarter on).
    let m = spec.design_samples.div_ceil(4) * 4;
    let table = sine_table(m);
    let schroeder: Vec<f64> = (1..=n)
        .map(|i| -PI * (i * (i - 1)) as f64 / n as f64)
        .collect();
    let x0 = synthesise(&ks, amplitude, &schroeder, &table);
    let crest_schroeder = crest(&x0);
    let mut best = schroeder;
    let mut best_crest = crest_schroeder;
    let mut x = x0;
    for it in 0..spec.iterations {
        let peak = x.iter().fold(0.0f64, |p, v| p.max(v.abs()));
        // Clip harder early on, more gently near the end.
        let level = peak * if it < spec.iterations / 2 { 0.8 } else { 0.92 };
        let clipped: Vec<f64> = x.iter().map(|v| v.clamp(-level, level)).collect();
        let phases: Vec<f64> = ks.iter().map(|&k| phase_at(&clipped, k, &table)).collect();
        x = synthesise(&ks, amplitude, &phases, &table);
        let c = crest(&x);
        if c < best_crest {
            best_crest = c;
            best.clone_from(&phases);
        }
    }
    Multisine {
        period: spec.period,
        harmonics: ks,
        amplitude,
        phases: best,
        crest_schroeder,
        crest_design: best_crest,
    }
}

/// A frequency response at one excited line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Hz.
    pub freq: f64,
    /// `|Y/U|`.
    pub mag: f64,
    /// `arg Y/U`, degrees.
    pub phase_deg: f64,
}

/// What one multisine run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The response at each excited line.
    pub lines: Vec<Line>,
    /// Largest amplitude of the response at an unexcited odd line inside the band, over the
    /// RMS of its amplitudes at the excited lines.
    pub odd_distortion: f64,
    /// The same at the unexcited even lines.
    pub even_distortion: f64,
    /// Whole periods fitted.
    pub periods: usize,
}

/// Estimates the response `y` to the multisine `ms` over `periods` whole periods from
/// `settle` (s): `time` is the row times, `u` the stimulus at the row times. The rows must lie
/// on the grid `j step`.
pub fn estimate(
    ms: &Multisine,
    time: &[f64],
    y: &[f64],
    u: &[f64],
    settle: f64,
    step: f64,
    periods: usize,
) -> Result<Estimate, String> {
    let m = (ms.period / step).round() as usize;
    if !m.is_multiple_of(4) {
        return Err(format!("{m} samples per period: a multiple of 4 is needed"));
    }
    let first = time
        .iter()
        .position(|&t| t >= settle - 1e-9 * settle.max(1.0))
        .ok_or_else(|| format!("no row at or after the settling time {settle} s"))?;
    let needed = first + periods * m;
    if needed > time.len() || needed > y.len() || needed > u.len() {
        return Err(format!(
            "{periods} periods of {m} rows from t = {settle} s need {needed} rows, the run has {}",
            time.len().min(y.len()).min(u.len())
        ));
    }
    if let Some(&v) = y[first..needed].iter().find(|v| !v.is_finite()) {
        return Err(format!("the response is not finite ({v})"));
    }
    // The average period of each signal: whole periods, so the lines stay lines.
    let average = |v: &[f64]| -> Vec<f64> {
        let mut a = vec![0.0; m];
        for p in 0..periods {
            for (j, x) in a.iter_mut().enumerate() {
                *x += v[first + p * m + j];
            }
        }
        a.iter_mut().for_each(|x| *x /= periods as f64);
        a
    };
    let (ya, ua) = (average(y), average(u));
    let table = sine_table(m);
    let quarter = m / 4;
    let coefficient = |x: &[f64], k: usize| -> (f64, f64) {
        let (mut re, mut im) = (0.0, 0.0);
        let mut idx = 0usize;
        for v in x {
            re += v * table[(idx + quarter) % m];
            im -= v * table[idx];
            idx = (idx + k) % m;
        }
        (re, im)
    };
    let mut lines = Vec::with_capacity(ms.harmonics.len());
    let mut excited_sq = 0.0;
    for &k in &ms.harmonics {
        let (yr, yi) = coefficient(&ya, k);
        let (ur, ui) = coefficient(&ua, k);
        let den = ur * ur + ui * ui;
        if den == 0.0 {
            return Err(format!("the stimulus has no power at line k = {k}"));
        }
        let (hr, hi) = ((yr * ur + yi * ui) / den, (yi * ur - yr * ui) / den);
        lines.push(Line {
            freq: k as f64 / ms.period,
            mag: hr.hypot(hi),
            phase_deg: hi.atan2(hr).to_degrees(),
        });
        excited_sq += yr * yr + yi * yi;
    }
    let excited_rms = (excited_sq / ms.harmonics.len() as f64).sqrt();
    let (k_lo, k_hi) = (
        ms.harmonics.first().copied().unwrap_or(1),
        ms.harmonics.last().copied().unwrap_or(1),
    );
    let (mut odd, mut even) = (0.0f64, 0.0f64);
    for k in k_lo..=k_hi {
        if ms.harmonics.binary_search(&k).is_ok() {
            continue;
        }
        let (r, i) = coefficient(&ya, k);
        let level = r.hypot(i) / excited_rms;
        if k % 2 == 1 {
            odd = odd.max(level);
        } else {
            even = even.max(level);
        }
    }
    Ok(Estimate {
        lines,
        odd_distortion: odd,
        even_distortion: even,
        periods,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> MultisineSpec {
        MultisineSpec {
            period: 100.0,
            band: (0.05, 10.0),
            lines: 30,
            sine_amplitude: 0.5,
            crest_target: 3.0,
            design_samples: 20_000,
            iterations: 200,
        }
    }

    #[test]
    fn the_lines_are_odd_distinct_and_span_the_band() {
        let ks = odd_harmonics(100.0, (0.05, 10.0), 30);
        assert_eq!(ks.len(), 30);
        assert_eq!(ks[0], 5);
        assert_eq!(*ks.last().unwrap(), 999);
        assert!(ks.iter().all(|k| k % 2 == 1));
        assert!(ks.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn the_design_meets_its_crest_factor_and_rms_and_is_deterministic() {
        let ms = design(&spec());
        assert!(ms.crest_schroeder > 3.0, "{}", ms.crest_schroeder);
        assert!(ms.crest_design <= 3.0, "{}", ms.crest_design);
        let sampled = ms.crest_sampled(1e-3);
        assert!(sampled <= 3.0, "{sampled}");
        assert!((ms.rms() - 0.5 / 2f64.sqrt()).abs() < 1e-15);
        let again = design(&spec());
        assert_eq!(again, ms);
    }

    #[test]
    fn a_linear_filter_is_identified_exactly() {
        // y = a u + b u delayed by one sample, settled from the start.
        let ms = MultisineSpec {
            lines: 20,
            iterations: 20,
            ..spec()
        };
        let ms = design(&ms);
        let step = 1e-3;
        let n = (2.0 * ms.period / step) as usize + 10;
        let time: Vec<f64> = (0..n).map(|j| j as f64 * step).collect();
        let signal = ms.signal();
        let u: Vec<f64> = time.iter().map(|&t| signal.value(t)).collect();
        let y: Vec<f64> = (0..n)
            .map(|j| 2.0 * u[j] + if j > 0 { 0.5 * u[j - 1] } else { 0.0 })
            .collect();
        let e = estimate(&ms, &time, &y, &u, 1.0, step, 1).unwrap();
        for l in &e.lines {
            let w = 2.0 * PI * l.freq * step;
            let h = nalgebra::Complex::new(2.0 + 0.5 * w.cos(), -0.5 * w.sin());
            assert!((l.mag / h.norm() - 1.0).abs() < 1e-9, "{l:?}");
            assert!((l.phase_deg - h.arg().to_degrees()).abs() < 1e-7, "{l:?}");
        }
        assert!(e.odd_distortion < 1e-9 && e.even_distortion < 1e-9, "{e:?}");
        // A square law shows at the even lines.
        let y2: Vec<f64> = u.iter().map(|v| v + 0.3 * v * v).collect();
        let e = estimate(&ms, &time, &y2, &u, 1.0, step, 1).unwrap();
        assert!(e.even_distortion > 1e-3, "{e:?}");
        assert!(estimate(&ms, &time, &y, &u, 150.0, step, 1).is_err());
    }
}
