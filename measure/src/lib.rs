//! Typed measurements of a run, computed from its recorded values: the paper's measurements
//! as a library, for the report, the Python package and sweeps alike.
//!
//! A metric is a small spec ([`Compliance`], [`MaxAbs`], [`Stability`], [`RmsError`]) that
//! names recorded columns by `instance.variable`, and evaluates to a typed value against
//! anything [`Recorded`]: the engine's in-memory [`cosim::sink::Recording`], the Python
//! package's NumPy columns, or a test's synthetic rows. Nothing here runs a simulation or
//! reads a file.
//!
//! Why a crate of its own, above the engine: the master records and knows nothing of what is
//! measured, so the engine (and every user of it that measures nothing, such as the command
//! line) compiles no linear algebra; the measurements depend on the engine only for its
//! recording type, which implements [`Recorded`] here, and for its number formatting.
//!
//! **Row times.** A master records row `t_{k+1}` after the step from `t_k`. An output column
//! at row `t_{k+1}` is the output at `t_{k+1}`; an *input* column at row `t_{k+1}` holds the
//! value that was set at `t_k` and held over the step. [`Compliance`] therefore reads its input
//! column shifted by one row: the value at row `i` is taken as the input at time `t_{i-1}`.
//! Without that shift a sampled sine input would look delayed by one step, and the phase of
//! the compliance would be off by `360 f H` degrees.

#![forbid(unsafe_code)]

pub mod fit;

use std::fmt;

use serde::{Deserialize, Serialize};

use cosim::recorder::Num;
use cosim::sink::{Recording, RunStatus};

pub use fit::{fit_sine, rms, wrap_deg, FitError, SineFit};

/// How a run ended, as the metrics need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunEnd<'a> {
    /// It reached its stop time.
    Completed,
    /// It stopped early without an error (an FMU returned fmi2Discard with Terminated, or it
    /// was cancelled), at the last recorded time.
    Early {
        /// Why, in words.
        reason: &'a str,
    },
    /// An FMU failed; the rows before the failure are recorded.
    Failed {
        /// The harness's message.
        message: &'a str,
    },
}

/// A run's recorded values as the metrics read them.
pub trait Recorded {
    /// Row times, s.
    fn time(&self) -> &[f64];
    /// A recorded column by `instance.variable` (Booleans as 0 and 1).
    fn column(&self, name: &str) -> Option<&[f64]>;
    /// How the run ended.
    fn end(&self) -> RunEnd<'_>;
}

/// Why a metric could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricError {
    /// The metric names a column that was not recorded.
    #[error("{metric}: {column} was not recorded (add it to the record list)")]
    NotRecorded {
        /// The metric.
        metric: &'static str,
        /// The column.
        column: String,
    },
    /// The run did not reach the end of the window the metric needs.
    #[error("{metric}: the run ended at t = {} s, before {} s ({reason})", Num(*.end), Num(*.needed))]
    TooShort {
        metric: &'static str,
        end: f64,
        needed: f64,
        reason: String,
    },
    /// The sine fit failed.
    #[error("{metric}: fit of {column}: {source}")]
    Fit {
        metric: &'static str,
        column: String,
        source: FitError,
    },
    /// No sample falls into the window.
    #[error("{metric}: no sample of {column} in [{}, {}) s", Num(*.start), Num(*.end))]
    EmptyWindow {
        metric: &'static str,
        column: String,
        start: f64,
        end: f64,
    },
    /// A parameter of the spec is out of its domain.
    #[error("{metric}: {message}")]
    Spec {
        metric: &'static str,
        message: String,
    },
}

/// A time window `[start, end)`, `end` = the end of the recording when `None`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    pub start: f64,
    #[serde(default)]
    pub end: Option<f64>,
}

impl Window {
    /// The whole recording.
    pub const ALL: Window = Window {
        start: f64::NEG_INFINITY,
        end: None,
    };

    /// `[start, end of recording)`.
    pub fn from(start: f64) -> Window {
        Window { start, end: None }
    }

    /// Whether row time `t` is inside, with the tolerance of the grid (`1e-9` relative): a
    /// row on `start` is in, a row on `end` is out.
    fn contains(&self, t: f64, last: f64) -> bool {
        let end = self.end.unwrap_or(f64::INFINITY);
        let eps = 1e-9 * last.abs().max(1.0);
        t >= self.start - eps && (self.end.is_none() || t < end - eps)
    }
}

fn column<'r>(
    run: &'r dyn Recorded,
    metric: &'static str,
    name: &str,
) -> Result<&'r [f64], MetricError> {
    run.column(name).ok_or_else(|| MetricError::NotRecorded {
        metric,
        column: name.to_string(),
    })
}

fn last_time(run: &dyn Recorded) -> f64 {
    run.time().last().copied().unwrap_or(f64::NAN)
}

fn end_reason(run: &dyn Recorded) -> String {
    match run.end() {
        RunEnd::Completed => "completed".into(),
        RunEnd::Early { reason } => format!("ended early: {reason}"),
        RunEnd::Failed { message } => format!("failed: {message}"),
    }
}

/// The steady-state response of `output` to a sine `input` at `f`: both are fitted with a
/// sine at `f` over the whole periods from `settle` to the end of the recording, and the
/// compliance is the ratio of amplitudes and the difference of phases. The input column is
/// shifted by one row (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Compliance {
    /// The response, e.g. `plant.theta`.
    pub output: String,
    /// The excitation, an input column, e.g. `plant.tau_ext`.
    pub input: String,
    /// Frequency, Hz.
    pub f: f64,
    /// Start of the fit window, s.
    pub settle: f64,
}

/// What [`Compliance`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplianceValue {
    /// `|output| / |input|`.
    pub amplitude: f64,
    /// Phase of the output against the input, rad, in `(-pi, pi]`.
    pub phase: f64,
    /// The same phase in degrees, in `(-180, 180]` (computed in degrees, not converted back
    /// from `phase`).
    pub phase_deg: f64,
    /// The fit of the output.
    pub output: SineFit,
    /// The fit of the input (at the shifted times).
    pub input: SineFit,
    /// The fit window, `[settle, settle + n/f)` with `n` whole periods.
    pub window: (f64, f64),
}

impl Compliance {
    const NAME: &'static str = "compliance";

    /// The fit window: the largest whole number of periods from `settle` that the recording
    /// holds (a run planned to last exactly `n` periods, up to rounding of the grid, holds
    /// `n`).
    pub fn window(&self, end: f64) -> Result<(f64, f64), MetricError> {
        self.check()?;
        let periods = ((end - self.settle) * self.f + 1e-6).floor();
        if periods.is_nan() || periods < 1.0 {
            return Err(MetricError::TooShort {
                metric: Self::NAME,
                end,
                needed: self.settle + 1.0 / self.f,
                reason: "less than one period after the settling time".into(),
            });
        }
        Ok((self.settle, self.settle + periods / self.f))
    }

    /// Refuses a spec out of its domain: a frequency that is not positive and finite, a
    /// settling time that is negative or not finite.
    pub fn check(&self) -> Result<(), MetricError> {
        let spec = |message: String| {
            Err(MetricError::Spec {
                metric: Self::NAME,
                message,
            })
        };
        if !(self.f.is_finite() && self.f > 0.0) {
            return spec(format!("frequency {} Hz must be positive", self.f));
        }
        if !(self.settle.is_finite() && self.settle >= 0.0) {
            return spec(format!(
                "settle {} s must be zero or positive and finite",
                self.settle
            ));
        }
        Ok(())
    }

    /// Refuses a frequency the rows cannot resolve: at or above half their sampling rate,
    /// from the mean spacing of the rows in the window `(start, end)` (within `1e-9` relative,
    /// so that the rounding of row times does not decide).
    fn resolvable(&self, time: &[f64], (start, end): (f64, f64)) -> Result<(), MetricError> {
        let inside: Vec<f64> = time
            .iter()
            .copied()
            .filter(|&t| t >= start && t < end)
            .collect();
        let (Some(first), Some(last)) = (inside.first(), inside.last()) else {
            return Ok(());
        };
        if inside.len() < 2 {
            return Ok(());
        }
        let spacing = (last - first) / (inside.len() - 1) as f64;
        let half_rate = 0.5 / spacing;
        if self.f >= half_rate * (1.0 - 1e-9) {
            // Rounded to 12 digits: 50 Hz, not 49.999999999992184.
            let round = |x: f64| format!("{:.12e}", x).parse::<f64>().unwrap_or(x);
            return Err(MetricError::Spec {
                metric: Self::NAME,
                message: format!(
                    "frequency {} Hz is at or above half the sampling rate of the recorded rows \
                     ({} Hz, rows {} s apart): record more often",
                    self.f,
                    round(half_rate),
                    round(spacing)
                ),
            });
        }
        Ok(())
    }

    /// Evaluate on a completed run.
    pub fn evaluate(&self, run: &dyn Recorded) -> Result<ComplianceValue, MetricError> {
        self.check()?;
        if run.end() != RunEnd::Completed {
            return Err(MetricError::TooShort {
                metric: Self::NAME,
                end: last_time(run),
                needed: f64::NAN,
                reason: end_reason(run),
            });
        }
        let time = run.time();
        let y = column(run, Self::NAME, &self.output)?;
        let u = column(run, Self::NAME, &self.input)?;
        let w = self.window(last_time(run))?;
        self.resolvable(time, w)?;
        let fit = |t: &[f64], v: &[f64], name: &str| {
            fit_sine(t, v, self.f, w.0, w.1).map_err(|source| MetricError::Fit {
                metric: Self::NAME,
                column: name.to_string(),
                source,
            })
        };
        let output = fit(time, y, &self.output)?;
        // Row i of an input column holds the value set at t_{i-1}.
        let n = time.len().min(u.len());
        let input = if n < 2 {
            fit(&[], &[], &self.input)?
        } else {
            fit(&time[..n - 1], &u[1..n], &self.input)?
        };
        // An input without a component at f (all zero, or constant) leaves the ratio
        // undefined: 0/0 or x/0, not a compliance.
        let amplitude = output.amplitude / input.amplitude;
        if !(input.amplitude > 0.0 && amplitude.is_finite()) {
            return Err(MetricError::Spec {
                metric: Self::NAME,
                message: format!(
                    "the input {} has no component at {} Hz (amplitude {}): the compliance \
                     is undefined",
                    self.input,
                    self.f,
                    Num(input.amplitude)
                ),
            });
        }
        let dphi = output.phase - input.phase;
        let phase_deg = wrap_deg(dphi.to_degrees());
        Ok(ComplianceValue {
            amplitude,
            phase: phase_deg.to_radians(),
            phase_deg,
            output,
            input,
            window: w,
        })
    }
}

/// `max |variable|` over a window (NaN or infinity counts as infinite).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaxAbs {
    pub variable: String,
    #[serde(default = "all")]
    pub window: Window,
}

fn all() -> Window {
    Window::ALL
}

/// `max |v|` over the values, infinite when one is not finite.
fn max_abs<'a>(values: impl Iterator<Item = &'a f64>) -> f64 {
    values.fold(0.0f64, |m, v| {
        if v.is_finite() {
            m.max(v.abs())
        } else {
            f64::INFINITY
        }
    })
}

impl MaxAbs {
    const NAME: &'static str = "max_abs";

    /// Evaluate on whatever was recorded.
    pub fn evaluate(&self, run: &dyn Recorded) -> Result<f64, MetricError> {
        let y = column(run, Self::NAME, &self.variable)?;
        let last = last_time(run);
        let mut inside = run
            .time()
            .iter()
            .zip(y)
            .filter(|(&t, _)| self.window.contains(t, last))
            .map(|(_, v)| v)
            .peekable();
        if inside.peek().is_none() {
            return Err(self.empty(last));
        }
        Ok(max_abs(inside))
    }

    fn empty(&self, last: f64) -> MetricError {
        MetricError::EmptyWindow {
            metric: Self::NAME,
            column: self.variable.clone(),
            start: self.window.start,
            end: self.window.end.unwrap_or(last),
        }
    }
}

/// RMS of a variable (an error signal) over a window of a completed run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RmsError {
    pub variable: String,
    #[serde(default = "all")]
    pub window: Window,
}

impl RmsError {
    const NAME: &'static str = "rms_error";

    /// Evaluate on a completed run.
    pub fn evaluate(&self, run: &dyn Recorded) -> Result<f64, MetricError> {
        if run.end() != RunEnd::Completed {
            return Err(MetricError::TooShort {
                metric: Self::NAME,
                end: last_time(run),
                needed: self.window.end.unwrap_or(f64::NAN),
                reason: end_reason(run),
            });
        }
        let y = column(run, Self::NAME, &self.variable)?;
        let last = last_time(run);
        let (sum, n) = run
            .time()
            .iter()
            .zip(y)
            .filter(|(&t, _)| self.window.contains(t, last))
            .fold((0.0, 0usize), |(s, n), (_, &v)| (s + v * v, n + 1));
        if n == 0 {
            return Err(MetricError::EmptyWindow {
                metric: Self::NAME,
                column: self.variable.clone(),
                start: self.window.start,
                end: self.window.end.unwrap_or(last),
            });
        }
        Ok((sum / n as f64).sqrt())
    }
}

/// The thresholds of [`Stability`], as multiples of the offset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thresholds {
    /// Stable when the tail envelope is below `stable * offset`.
    pub stable: f64,
    /// Unstable as soon as `|variable|` exceeds `unstable * offset` (or is NaN).
    pub unstable: f64,
}

impl Default for Thresholds {
    /// The paper's criterion (FSIC-MATH section 6): 0.1x and 10x the offset.
    fn default() -> Self {
        Thresholds {
            stable: 0.1,
            unstable: 10.0,
        }
    }
}

/// The stability criterion of a run started `offset` away from rest with nothing driving it
/// (FSIC-MATH section 6): unstable when `|variable|` exceeds `thresholds.unstable * offset`,
/// when the `saturation` flag turns true, or when the run ended early or failed; stable when
/// the envelope `max |variable|` over the last `window` seconds is below
/// `thresholds.stable * offset`; undecided otherwise (a limit cycle, or a decay too slow for
/// the run). The earliest decisive event names the reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stability {
    pub variable: String,
    /// The initial offset, in the variable's unit (positive).
    pub offset: f64,
    /// Length of the tail whose envelope decides "stable", s.
    pub window: f64,
    #[serde(default)]
    pub thresholds: Thresholds,
    /// A Boolean column that marks saturation (e.g. `controller.saturated`).
    #[serde(default)]
    pub saturation: Option<String>,
}

/// The three outcomes of [`Stability`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Stable,
    Unstable,
    Undecided,
}

impl Verdict {
    /// The word: `stable`, `unstable`, `undecided`.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Unstable => "unstable",
            Verdict::Undecided => "undecided",
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.word())
    }
}

/// What [`Stability`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityValue {
    pub verdict: Verdict,
    /// Why, in words (the first event that decided it).
    pub reason: String,
    /// `max |variable|` over the tail window.
    pub envelope: f64,
    /// `max |variable|` over the run.
    pub max_abs: f64,
    /// First time the saturation flag was true.
    pub saturated_at: Option<f64>,
    /// Last recorded time.
    pub end_time: f64,
}

impl Stability {
    const NAME: &'static str = "stability";

    /// Refuses a spec out of its domain: an offset or a window that is not positive and
    /// finite, thresholds that are not `0 < stable <= unstable`.
    pub fn check(&self) -> Result<(), MetricError> {
        let spec = |message: String| {
            Err(MetricError::Spec {
                metric: Self::NAME,
                message,
            })
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.offset) {
            return spec(format!("offset {} must be positive", self.offset));
        }
        if !positive(self.window) {
            return spec(format!(
                "window {} s must be positive and finite",
                self.window
            ));
        }
        let Thresholds { stable, unstable } = self.thresholds;
        if !(positive(stable) && positive(unstable) && stable <= unstable) {
            return spec(format!(
                "thresholds stable = {stable}, unstable = {unstable} must be positive and \
                 finite, stable at most unstable"
            ));
        }
        Ok(())
    }

    /// Evaluate on any run, completed or not.
    pub fn evaluate(&self, run: &dyn Recorded) -> Result<StabilityValue, MetricError> {
        self.check()?;
        let time = run.time();
        let y = column(run, Self::NAME, &self.variable)?;
        let end_time = last_time(run);
        let saturated_at = match &self.saturation {
            None => None,
            Some(name) => time
                .iter()
                .zip(column(run, Self::NAME, name)?)
                .find(|(_, &v)| v != 0.0)
                .map(|(&t, _)| t),
        };
        let max_abs_all = max_abs(y.iter());
        let limit = self.thresholds.unstable * self.offset;
        let exceeded_at = time
            .iter()
            .zip(y)
            .find(|(_, v)| v.is_nan() || v.abs() > limit)
            .map(|(&t, _)| t);
        let tail = Window::from(end_time - self.window);
        let envelope = max_abs(
            time.iter()
                .zip(y)
                .filter(|(&t, _)| tail.contains(t, end_time))
                .map(|(_, v)| v),
        );
        let mut events: Vec<(f64, String)> = Vec::new();
        if let Some(t) = saturated_at {
            events.push((t, format!("saturated at t = {t:.3} s")));
        }
        if let Some(t) = exceeded_at {
            events.push((
                t,
                format!(
                    "|{}| > {}x offset at t = {t:.3} s",
                    short(&self.variable),
                    self.thresholds.unstable
                ),
            ));
        }
        match run.end() {
            RunEnd::Completed => {}
            RunEnd::Early { reason } => events.push((
                end_time,
                format!("run ended early at t = {end_time:.3} s: {reason}"),
            )),
            RunEnd::Failed { message } => events.push((
                end_time,
                format!("run failed at t = {end_time:.3} s: {message}"),
            )),
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (verdict, reason) = if let Some((_, why)) = events.into_iter().next() {
            (Verdict::Unstable, why)
        } else if envelope < self.thresholds.stable * self.offset {
            (
                Verdict::Stable,
                format!(
                    "envelope of the last {} s = {:.2e} x offset",
                    self.window,
                    envelope / self.offset
                ),
            )
        } else {
            (
                Verdict::Undecided,
                format!(
                    "envelope of the last {} s = {:.3} x offset, max |{}| = {:.3} x offset",
                    self.window,
                    envelope / self.offset,
                    short(&self.variable),
                    max_abs_all / self.offset
                ),
            )
        };
        Ok(StabilityValue {
            verdict,
            reason,
            envelope,
            max_abs: max_abs_all,
            saturated_at,
            end_time,
        })
    }
}

/// `theta` of `plant.theta`.
fn short(name: &str) -> &str {
    name.rsplit('.').next().unwrap_or(name)
}

/// Rows built in memory, for tests and for callers that computed columns themselves.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rows {
    pub time: Vec<f64>,
    pub columns: Vec<(String, Vec<f64>)>,
    /// `None`: completed; `Some(Ok(reason))`: ended early; `Some(Err(message))`: failed.
    pub ended: Option<Result<String, String>>,
}

impl Recorded for Rows {
    fn time(&self) -> &[f64] {
        &self.time
    }
    fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
    fn end(&self) -> RunEnd<'_> {
        match &self.ended {
            None => RunEnd::Completed,
            Some(Ok(reason)) => RunEnd::Early { reason },
            Some(Err(message)) => RunEnd::Failed { message },
        }
    }
}

impl Recorded for Recording {
    fn time(&self) -> &[f64] {
        &self.time
    }
    fn column(&self, name: &str) -> Option<&[f64]> {
        self.values(name)
    }
    fn end(&self) -> RunEnd<'_> {
        match &self.status {
            RunStatus::Completed => RunEnd::Completed,
            RunStatus::Discarded(_) | RunStatus::Cancelled { .. } => RunEnd::Early {
                reason: self.end_text(),
            },
            RunStatus::Failed(_) => RunEnd::Failed {
                message: self.end_text(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const H: f64 = 1e-3;

    fn rows(stop: f64, columns: &[(&str, &dyn Fn(f64) -> f64)]) -> Rows {
        let n = (stop / H).round() as usize;
        let time: Vec<f64> = (0..=n).map(|k| k as f64 * H).collect();
        Rows {
            columns: columns
                .iter()
                .map(|(name, f)| (name.to_string(), time.iter().map(|&t| f(t)).collect()))
                .collect(),
            time,
            ended: None,
        }
    }

    /// A recorded input column holds at row t_{k+1} the value set at t_k: the input is a
    /// sine of the *previous* row time.
    fn input_column(t: f64, f: f64, amplitude: f64) -> f64 {
        amplitude * (2.0 * PI * f * (t - H)).sin()
    }

    #[test]
    fn compliance_measures_gain_and_a_known_delay() {
        let (f, delay, gain) = (0.4, 0.05, 0.3);
        let r = rows(
            15.0,
            &[
                ("plant.tau_ext", &|t| input_column(t, f, 0.5)),
                ("plant.theta", &|t| {
                    gain * 0.5 * (2.0 * PI * f * (t - delay)).sin() + 0.01
                }),
            ],
        );
        let c = Compliance {
            output: "plant.theta".into(),
            input: "plant.tau_ext".into(),
            f,
            settle: 5.0,
        };
        let v = c.evaluate(&r).unwrap();
        assert!((v.amplitude - gain).abs() < 1e-12, "{v:?}");
        let expected = -2.0 * PI * f * delay;
        assert!(
            (v.phase - expected).abs() < 1e-10,
            "{} vs {expected}",
            v.phase
        );
        assert_eq!(v.window, (5.0, 15.0));
        assert!((v.phase_deg - expected.to_degrees()).abs() < 1e-8);
        assert!((v.input.amplitude - 0.5).abs() < 1e-12);
        assert!((v.output.offset - 0.01).abs() < 1e-12);
        // Without the one-row shift the phase would be off by 2 pi f H.
        let unshifted = fit_sine(&r.time, r.column("plant.tau_ext").unwrap(), f, 5.0, 15.0)
            .unwrap()
            .phase;
        assert!((v.input.phase - unshifted - 2.0 * PI * f * H).abs() < 1e-10);
    }

    #[test]
    fn compliance_windows_hold_whole_periods_and_refuse_short_runs() {
        let c = Compliance {
            output: "y".into(),
            input: "u".into(),
            f: 0.7,
            settle: 5.0,
        };
        let (a, b) = c.window(15.0 + 1e-12).unwrap();
        assert_eq!(a, 5.0);
        assert!((b - (5.0 + 7.0 / 0.7)).abs() < 1e-12, "{b}");
        assert!(matches!(c.window(5.5), Err(MetricError::TooShort { .. })));
        let bad = Compliance {
            f: 0.0,
            ..c.clone()
        };
        assert!(matches!(bad.window(15.0), Err(MetricError::Spec { .. })));
        let mut r = rows(15.0, &[("y", &|t| t.sin()), ("u", &|t| t.cos())]);
        r.ended = Some(Ok("fmi2Discard".into()));
        assert!(matches!(c.evaluate(&r), Err(MetricError::TooShort { .. })));
        let missing = rows(15.0, &[("y", &|t| t.sin())]);
        assert_eq!(
            c.evaluate(&missing).unwrap_err().to_string(),
            "compliance: u was not recorded (add it to the record list)"
        );
    }

    #[test]
    fn max_abs_and_rms_over_windows() {
        let r = rows(
            2.0,
            &[("e", &|t| {
                if t < 1.0 {
                    3.0
                } else {
                    (2.0 * PI * 10.0 * t).sin()
                }
            })],
        );
        let all = MaxAbs {
            variable: "e".into(),
            window: Window::ALL,
        };
        assert_eq!(all.evaluate(&r).unwrap(), 3.0);
        let tail = MaxAbs {
            variable: "e".into(),
            window: Window::from(1.0),
        };
        assert!((tail.evaluate(&r).unwrap() - 1.0).abs() < 1e-9);
        let rms = RmsError {
            variable: "e".into(),
            window: Window {
                start: 1.0,
                end: Some(2.0),
            },
        };
        assert!((rms.evaluate(&r).unwrap() - 0.5f64.sqrt()).abs() < 1e-12);
        let empty = RmsError {
            variable: "e".into(),
            window: Window {
                start: 5.0,
                end: Some(6.0),
            },
        };
        assert!(matches!(
            empty.evaluate(&r),
            Err(MetricError::EmptyWindow { .. })
        ));
        let mut nan = r.clone();
        nan.columns[0].1[10] = f64::NAN;
        assert_eq!(all.evaluate(&nan).unwrap(), f64::INFINITY);
    }

    fn stability(stop: f64, theta: &dyn Fn(f64) -> f64, saturated_from: Option<f64>) -> Rows {
        rows(
            stop,
            &[
                ("plant.theta", theta),
                ("controller.saturated", &|t| {
                    f64::from(u8::from(saturated_from.is_some_and(|s| t >= s)))
                }),
            ],
        )
    }

    #[test]
    fn the_stability_criterion_reaches_each_verdict() {
        let s = Stability {
            variable: "plant.theta".into(),
            offset: 0.01,
            window: 5.0,
            thresholds: Thresholds::default(),
            saturation: Some("controller.saturated".into()),
        };
        let judge = |r: &Rows| s.evaluate(r).unwrap();
        let v = judge(&stability(20.0, &|t| 0.01 * (-t).exp(), None));
        assert_eq!(v.verdict, Verdict::Stable, "{v:?}");
        assert!(v.envelope < 1e-3);
        let v = judge(&stability(20.0, &|t| 0.01 * (-t / 12.0).exp(), None));
        assert_eq!(v.verdict, Verdict::Undecided, "{v:?}");
        let v = judge(&stability(20.0, &|t| 0.02 * (50.0 * t).sin(), Some(0.2)));
        assert_eq!(v.verdict, Verdict::Unstable);
        assert!(v.reason.contains("saturated at t = 0.200"), "{}", v.reason);
        let v = judge(&stability(20.0, &|t| 0.01 * (0.2 * t).exp(), None));
        assert_eq!(v.verdict, Verdict::Unstable);
        assert!(v.reason.contains("|theta| > 10x offset"), "{}", v.reason);
        let mut early = stability(12.0, &|_| 0.0, None);
        early.ended = Some(Ok("the plant was terminated".into()));
        let v = judge(&early);
        assert_eq!(v.verdict, Verdict::Unstable);
        assert!(v.reason.contains("ended early"), "{}", v.reason);
        let mut failed = stability(3.0, &|_| 0.0, None);
        failed.ended = Some(Err("plant: fmi2DoStep failed".into()));
        let v = judge(&failed);
        assert_eq!(v.verdict, Verdict::Unstable);
        assert!(v.reason.contains("fmi2DoStep"), "{}", v.reason);
        // Without a saturation column the clamp is not looked at.
        let no_sat = Stability {
            saturation: None,
            ..s.clone()
        };
        let v = no_sat
            .evaluate(&stability(20.0, &|t| 0.01 * (-t).exp(), Some(0.2)))
            .unwrap();
        assert_eq!(v.verdict, Verdict::Stable);
    }

    #[test]
    fn specs_read_from_toml() {
        let s: Stability = toml::from_str(
            "variable = \"plant.theta\"\noffset = 0.05\nwindow = 5.0\nsaturation = \"controller.saturated\"\n",
        )
        .unwrap();
        assert_eq!(s.thresholds, Thresholds::default());
        let m: MaxAbs = toml::from_str("variable = \"plant.theta\"\n").unwrap();
        assert_eq!(m.window, Window::ALL);
        assert!(toml::from_str::<MaxAbs>("variable = \"x\"\ntypo = 1\n").is_err());
    }
}
