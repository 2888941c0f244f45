//! Time signals that drive FMU inputs: the closed-form stimuli of a scenario (constant, step,
//! ramp, sine, chirp, multisine) and sampled tables read from CSV.
//!
//! A signal is a pure function of time, evaluated by the master at each communication point
//! `t_k` before the step from `t_k` to `t_{k+1}`; it keeps no state, so a rerun gives the same
//! values bit for bit. Tables follow the rules of fmpy's `Input` class exactly (hold the first
//! and last sample, linear interpolation written as `w0 v0 + w1 v1` with `w1 = 1 - w0`, the
//! right-hand value at a repeated time, and sample-and-hold for discrete variables), because
//! `harness simulate` must agree with `fmpy simulate` on the same input file.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use bounded_io::Bound;
use serde::{Deserialize, Serialize};

use crate::recorder::Num;

/// An input stimulus, a function of time only.
///
/// This one type is both the resolved signal and its serde form in a system file: it is
/// tagged by `kind` (`constant`, `step`, `ramp`, `sine`, `chirp`, `multisine`, `table`), the
/// keys are the
/// field names, and a key marked "default" may be left out. A table names its CSV file; the
/// samples are read when the system is resolved ([`TableSource`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Signal {
    /// `v(t) = value`.
    Constant { value: f64 },
    /// `v(t) = before` (default 0) for `t < time`, `after` from `time` on (see [`reached`]).
    Step {
        time: f64,
        #[serde(default)]
        before: f64,
        after: f64,
    },
    /// `v(t) = offset + height * clamp((t - start_time)/duration, 0, 1)`; a zero duration is a
    /// step of `height` at `start_time`. `start_time` and `offset` default to 0.
    Ramp {
        #[serde(default)]
        start_time: f64,
        duration: f64,
        height: f64,
        #[serde(default)]
        offset: f64,
    },
    /// `v(t) = offset + amplitude * sin(2 pi f (t - start_time) + phase)` from `start_time` on,
    /// `offset` before. `phase`, `offset` and `start_time` default to 0.
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        offset: f64,
        #[serde(default)]
        start_time: f64,
    },
    /// Linear chirp: with `tau = t - start_time` and `k = (f1 - f0)/duration`,
    /// `phi(tau) = 2 pi (f0 tau + k tau^2 / 2)` for `tau <= duration`, then continued at `f1`
    /// (`phi(duration) + 2 pi f1 (tau - duration)`) so the phase stays continuous;
    /// `v(t) = offset + amplitude * sin(phi(tau) + phase)`, `offset` before `start_time`.
    /// `phase`, `offset` and `start_time` default to 0.
    Chirp {
        amplitude: f64,
        f0: f64,
        f1: f64,
        duration: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        offset: f64,
        #[serde(default)]
        start_time: f64,
    },
    /// A sum of sines with explicit lines, so that a designed excitation (for frequency
    /// response identification) reproduces exactly from its file:
    /// `v(t) = offset + sum_i amplitudes[i] * sin(2 pi frequencies[i] (t - start_time) + phases[i])`
    /// from `start_time` on, `offset` before. The three lists have one entry per line, at least
    /// one. `offset` and `start_time` default to 0.
    Multisine {
        frequencies: Vec<f64>,
        amplitudes: Vec<f64>,
        phases: Vec<f64>,
        #[serde(default)]
        offset: f64,
        #[serde(default)]
        start_time: f64,
    },
    /// A sampled table read from a CSV file.
    Table(TableSource),
}

/// A table stimulus: where its samples come from, and (once read) the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSource {
    /// CSV with a first column `time`; relative to the system file in a file, absolute once
    /// resolved.
    pub file: PathBuf,
    /// The column; default: the input's variable name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// Default: linear for continuous Real inputs, hold otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<Interpolation>,
    /// The samples, read at resolution (never written to a file).
    #[serde(skip)]
    pub samples: Option<Table>,
}

impl TableSource {
    /// A table already read: `file` and `column` say where it came from.
    pub fn read(file: PathBuf, column: String, table: Table) -> TableSource {
        TableSource {
            file,
            column: Some(column),
            interpolation: Some(table.interpolation),
            samples: Some(table),
        }
    }
}

/// How a [`Table`] is read between its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Linear between samples (continuous Real inputs).
    Linear,
    /// The last sample at or before `t` (discrete, Integer, Boolean inputs).
    Hold,
}

/// One column of sampled values over a non-decreasing time vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub times: Vec<f64>,
    pub values: Vec<f64>,
    pub interpolation: Interpolation,
}

/// A CSV file read into columns: the first column is time, the others are named signals.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvColumns {
    pub times: Vec<f64>,
    pub columns: Vec<(String, Vec<f64>)>,
}

/// Errors building a signal or reading a table.
#[derive(Debug, thiserror::Error)]
pub enum SignalError {
    /// The table is not a regular file, or larger than a table may be.
    #[error(transparent)]
    Read(#[from] bounded_io::FileError),
    #[error("{file}: {source}")]
    Csv {
        file: String,
        #[source]
        source: csv::Error,
    },
    #[error("{file}: the file has no header row")]
    NoHeader { file: String },
    #[error("{file}: the first column must be \"time\", found \"{found}\"")]
    NoTimeColumn { file: String, found: String },
    #[error("{file}: row {row}, column \"{column}\": \"{text}\" is not a number")]
    NotANumber {
        file: String,
        row: usize,
        column: String,
        text: String,
    },
    #[error("{file}: row {row}, column \"{column}\": {} is not finite", Num(*.value))]
    NotFinite {
        file: String,
        row: usize,
        column: String,
        value: f64,
    },
    #[error("{file}: row {row} has {found} fields, the header has {expected}")]
    RowLength {
        file: String,
        row: usize,
        found: usize,
        expected: usize,
    },
    #[error("{file}: time decreases at row {row} ({} then {})", Num(*.previous), Num(*.time))]
    TimeDecreases {
        file: String,
        row: usize,
        previous: f64,
        time: f64,
    },
    #[error("{file}: no data rows")]
    Empty { file: String },
    #[error("{file}: column \"{column}\" appears twice in the header (columns {first} and {second}); each column must have its own name")]
    RepeatedColumn {
        file: String,
        column: String,
        /// 1-based positions of the first two copies.
        first: usize,
        second: usize,
    },
    #[error("{what}: {reason}")]
    Invalid { what: String, reason: String },
}

/// `math.isclose(a, b)` with Python's default `rel_tol = 1e-9`, `abs_tol = 0`: the comparison
/// fmpy uses for times, reproduced so that table lookups and time grids agree with it.
pub fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Whether time `t` has reached the switching time `at`: `t >= at`, or `t` within 1e-9
/// relative of `at`, so that a communication point `t_0 + k H` that lands a few ULP before a
/// switching time on the same grid still counts as reaching it.
pub fn reached(t: f64, at: f64) -> bool {
    t >= at || isclose(t, at)
}

impl Signal {
    /// Checks the parameters: every number finite, durations non-negative, frequencies
    /// non-negative. `what` names the stimulus in the error.
    pub fn validate(&self, what: &str) -> Result<(), SignalError> {
        let bad = |reason: String| {
            Err(SignalError::Invalid {
                what: what.to_string(),
                reason,
            })
        };
        let finite = |name: &str, v: f64| -> Result<(), SignalError> {
            if v.is_finite() {
                Ok(())
            } else {
                bad(format!("{name} = {} is not finite", Num(v)))
            }
        };
        match self {
            Signal::Constant { value } => finite("value", *value),
            Signal::Step {
                time,
                before,
                after,
            } => {
                finite("time", *time)?;
                finite("before", *before)?;
                finite("after", *after)
            }
            Signal::Ramp {
                start_time,
                duration,
                height,
                offset,
            } => {
                finite("start_time", *start_time)?;
                finite("duration", *duration)?;
                finite("height", *height)?;
                finite("offset", *offset)?;
                if *duration < 0.0 {
                    return bad(format!("duration = {} is negative", Num(*duration)));
                }
                Ok(())
            }
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                offset,
                start_time,
            } => {
                finite("amplitude", *amplitude)?;
                finite("frequency", *frequency)?;
                finite("phase", *phase)?;
                finite("offset", *offset)?;
                finite("start_time", *start_time)?;
                if *frequency < 0.0 {
                    return bad(format!("frequency = {} is negative", Num(*frequency)));
                }
                Ok(())
            }
            Signal::Chirp {
                amplitude,
                f0,
                f1,
                duration,
                phase,
                offset,
                start_time,
            } => {
                for (n, v) in [
                    ("amplitude", amplitude),
                    ("f0", f0),
                    ("f1", f1),
                    ("duration", duration),
                    ("phase", phase),
                    ("offset", offset),
                    ("start_time", start_time),
                ] {
                    finite(n, *v)?;
                }
                if *f0 < 0.0 || *f1 < 0.0 {
                    return bad(format!(
                        "frequencies f0 = {}, f1 = {} must be >= 0",
                        Num(*f0),
                        Num(*f1)
                    ));
                }
                if *duration <= 0.0 {
                    return bad(format!("duration = {} must be > 0", Num(*duration)));
                }
                Ok(())
            }
            Signal::Multisine {
                frequencies,
                amplitudes,
                phases,
                offset,
                start_time,
            } => {
                finite("offset", *offset)?;
                finite("start_time", *start_time)?;
                if frequencies.is_empty() {
                    return bad("a multisine needs at least one line".to_string());
                }
                if amplitudes.len() != frequencies.len() || phases.len() != frequencies.len() {
                    return bad(format!(
                        "a multisine needs one amplitude and one phase per frequency ({} \
                         frequencies, {} amplitudes, {} phases)",
                        frequencies.len(),
                        amplitudes.len(),
                        phases.len()
                    ));
                }
                for (name, list) in [
                    ("frequencies", frequencies),
                    ("amplitudes", amplitudes),
                    ("phases", phases),
                ] {
                    if let Some((i, v)) = list.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                        return bad(format!("{name}[{i}] = {v} is not finite"));
                    }
                }
                if let Some((i, f)) = frequencies.iter().enumerate().find(|(_, f)| **f < 0.0) {
                    return bad(format!("frequencies[{i}] = {f} is negative"));
                }
                Ok(())
            }
            Signal::Table(source) => {
                let Some(table) = &source.samples else {
                    return bad(format!(
                        "the table {} has not been read",
                        source.file.display()
                    ));
                };
                if table.times.is_empty() || table.times.len() != table.values.len() {
                    return bad(format!(
                        "a table needs as many values as times, and at least one ({} times, {} values)",
                        table.times.len(),
                        table.values.len()
                    ));
                }
                if let Some(w) = table.times.windows(2).find(|w| w[1] < w[0]) {
                    return bad(format!(
                        "table time decreases ({} then {})",
                        Num(w[0]),
                        Num(w[1])
                    ));
                }
                if table
                    .times
                    .iter()
                    .chain(&table.values)
                    .any(|v| !v.is_finite())
                {
                    return bad("a table entry is not finite".to_string());
                }
                Ok(())
            }
        }
    }

    /// Checks the parameters ([`Signal::validate`]) and that the signal stays finite over the
    /// run `[t0, tn]`: a sine of frequency `1e308` has finite parameters but an infinite phase,
    /// and would send NaN to the FMU. Each closed form is bounded by its parameters
    /// (`|offset| + |amplitude|`, `offset + height`), and its phase grows monotonically with
    /// time, so the values at `t0` and `tn` and the bound decide it.
    pub fn validate_over(&self, what: &str, t0: f64, tn: f64) -> Result<(), SignalError> {
        self.validate(what)?;
        let bad = |reason: String| {
            Err(SignalError::Invalid {
                what: what.to_string(),
                reason,
            })
        };
        let bound = match self {
            Signal::Ramp { height, offset, .. } => offset.abs() + height.abs(),
            Signal::Sine {
                amplitude, offset, ..
            }
            | Signal::Chirp {
                amplitude, offset, ..
            } => offset.abs() + amplitude.abs(),
            Signal::Multisine {
                amplitudes, offset, ..
            } => offset.abs() + amplitudes.iter().map(|a| a.abs()).sum::<f64>(),
            _ => 0.0,
        };
        if !bound.is_finite() {
            return bad(format!(
                "its value is not finite (offset and amplitude or height add up to {})",
                Num(bound)
            ));
        }
        for t in [t0, tn] {
            let v = self.value(t);
            if !v.is_finite() {
                return bad(format!(
                    "its value at t = {} is {}, not finite over the run [{}, {}]",
                    Num(t),
                    Num(v),
                    Num(t0),
                    Num(tn)
                ));
            }
        }
        Ok(())
    }

    /// The value at the start time `t`, in initialisation mode: a table's before an event at
    /// `t` ([`Table::value_at`]), as fmpy sets it then; any other signal's [`Signal::value`].
    pub fn initial_value(&self, t: f64) -> f64 {
        match self {
            Signal::Table(TableSource {
                samples: Some(table),
                ..
            }) => table.value_at(t, false),
            other => other.value(t),
        }
    }

    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Constant { value } => *value,
            Signal::Step {
                time,
                before,
                after,
            } => {
                if reached(t, *time) {
                    *after
                } else {
                    *before
                }
            }
            Signal::Ramp {
                start_time,
                duration,
                height,
                offset,
            } => {
                if !reached(t, *start_time) {
                    *offset
                } else if *duration == 0.0 || reached(t, start_time + duration) {
                    offset + height
                } else {
                    offset + height * (t - start_time) / duration
                }
            }
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                offset,
                start_time,
            } => {
                if !reached(t, *start_time) {
                    *offset
                } else {
                    offset + amplitude * (2.0 * PI * frequency * (t - start_time) + phase).sin()
                }
            }
            Signal::Chirp {
                amplitude,
                f0,
                f1,
                duration,
                phase,
                offset,
                start_time,
            } => {
                if !reached(t, *start_time) {
                    return *offset;
                }
                let tau = t - start_time;
                let k = (f1 - f0) / duration;
                let phi = if tau <= *duration {
                    2.0 * PI * (f0 * tau + 0.5 * k * tau * tau)
                } else {
                    2.0 * PI * (f0 * duration + 0.5 * k * duration * duration)
                        + 2.0 * PI * f1 * (tau - duration)
                };
                offset + amplitude * (phi + phase).sin()
            }
            Signal::Multisine {
                frequencies,
                amplitudes,
                phases,
                offset,
                start_time,
            } => {
                if !reached(t, *start_time) {
                    return *offset;
                }
                let tau = t - start_time;
                let mut sum = 0.0;
                for ((f, a), p) in frequencies.iter().zip(amplitudes).zip(phases) {
                    sum += a * (2.0 * PI * f * tau + p).sin();
                }
                offset + sum
            }
            // A table that was never read gives NaN, which validation refuses.
            Signal::Table(source) => source
                .samples
                .as_ref()
                .map_or(f64::NAN, |table| table.value(t)),
        }
    }
}

impl Table {
    /// The table value at `t`, taken as fmpy's `Input.interpolate(time, t, table,
    /// discrete, after_event=True)` takes it (the call fmpy makes before every co-simulation
    /// step).
    pub fn value(&self, time: f64) -> f64 {
        self.value_at(time, true)
    }

    /// The table value at `t` before or after an event there: fmpy's
    /// `Input.interpolate(..., after_event)`. Before it (fmpy's call in initialisation mode),
    /// a held table gives the sample before `t` even when one is at `t`, and a linear one the
    /// first of the samples of a repeated `t`.
    pub fn value_at(&self, time: f64, after_event: bool) -> f64 {
        let t = &self.times;
        let v = &self.values;
        let n = t.len();
        if n == 0 {
            return 0.0;
        }
        if n < 2 {
            return v[0];
        }
        // numpy.searchsorted(t, time), side 'left': the first index with t[i] >= time.
        let i0 = t.partition_point(|&ti| ti < time);
        if i0 == 0 {
            return v[0];
        }
        if i0 == n {
            return v[n - 1];
        }
        if self.interpolation == Interpolation::Hold {
            let mut i = i0 - 1;
            while after_event && i + 1 < n && (t[i + 1] < time || isclose(time, t[i + 1])) {
                i += 1;
            }
            return v[i];
        }
        if isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
            if !after_event {
                return v[i0];
            }
            // A repeated time is a discontinuity: take the value after it.
            let mut i = i0;
            while i < n - 1 && isclose(t[i], t[i + 1]) {
                i += 1;
            }
            return v[i];
        }
        let (i0, i1) = (i0 - 1, i0);
        let (t0, t1) = (t[i0], t[i1]);
        let w0 = (t1 - time) / (t1 - t0);
        let w1 = 1.0 - w0;
        w0 * v[i0] + w1 * v[i1]
    }

    /// Times at which the table has a discontinuity, as fmpy's `Input.findEvents` finds them:
    /// each repeated time, and for a [`Interpolation::Hold`] table each time at which the
    /// value changes. Sorted, without duplicates.
    pub fn event_times(&self) -> Vec<f64> {
        let t = &self.times;
        let mut events = Vec::new();
        if t.len() < 2 {
            return events;
        }
        for i in 0..t.len() - 1 {
            if t[i + 1] == t[i] {
                events.push(t[i]);
            }
            if self.interpolation == Interpolation::Hold && self.values[i + 1] != self.values[i] {
                events.push(t[i + 1]);
            }
        }
        events.sort_by(f64::total_cmp);
        events.dedup();
        events
    }
}

impl CsvColumns {
    /// Reads a CSV file: a header row whose first field is `time` (quotes optional, as fmpy
    /// writes and reads them), then rows of numbers. Times must not decrease; every value
    /// must be finite.
    ///
    /// The file must be a regular file of at most [`Bound::TABLE`] bytes: a device such as
    /// `/dev/zero` or a FIFO is refused before anything is read.
    pub fn read(path: &Path) -> Result<CsvColumns, SignalError> {
        let file = path.display().to_string();
        let bytes = bounded_io::read(path, Bound::TABLE)?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .from_reader(bytes.as_slice());
        let headers = reader
            .headers()
            .map_err(|source| SignalError::Csv {
                file: file.clone(),
                source,
            })?
            .clone();
        if headers.is_empty() {
            return Err(SignalError::NoHeader { file });
        }
        let names: Vec<String> = headers.iter().map(|h| h.to_string()).collect();
        if names[0] != "time" {
            return Err(SignalError::NoTimeColumn {
                file,
                found: names[0].clone(),
            });
        }
        for (j, name) in names.iter().enumerate() {
            if let Some(first) = names[..j].iter().position(|n| n == name) {
                return Err(SignalError::RepeatedColumn {
                    file,
                    column: name.clone(),
                    first: first + 1,
                    second: j + 1,
                });
            }
        }
        let mut times = Vec::new();
        let mut columns: Vec<(String, Vec<f64>)> =
            names[1..].iter().map(|n| (n.clone(), Vec::new())).collect();
        for (index, record) in reader.records().enumerate() {
            // Row numbers count the header as row 1, as a spreadsheet shows them.
            let row = index + 2;
            let record = record.map_err(|source| SignalError::Csv {
                file: file.clone(),
                source,
            })?;
            if record.len() != names.len() {
                return Err(SignalError::RowLength {
                    file,
                    row,
                    found: record.len(),
                    expected: names.len(),
                });
            }
            for (j, text) in record.iter().enumerate() {
                let value: f64 = text.parse().map_err(|_| SignalError::NotANumber {
                    file: file.clone(),
                    row,
                    column: names[j].clone(),
                    text: text.to_string(),
                })?;
                if !value.is_finite() {
                    return Err(SignalError::NotFinite {
                        file,
                        row,
                        column: names[j].clone(),
                        value,
                    });
                }
                if j == 0 {
                    if let Some(&previous) = times.last() {
                        if value < previous {
                            return Err(SignalError::TimeDecreases {
                                file,
                                row,
                                previous,
                                time: value,
                            });
                        }
                    }
                    times.push(value);
                } else {
                    columns[j - 1].1.push(value);
                }
            }
        }
        if times.is_empty() {
            return Err(SignalError::Empty { file });
        }
        Ok(CsvColumns { times, columns })
    }

    /// The table of one column.
    pub fn table(&self, column: &str, interpolation: Interpolation) -> Option<Table> {
        self.columns
            .iter()
            .find(|(name, _)| name == column)
            .map(|(_, values)| Table {
                times: self.times.clone(),
                values: values.clone(),
                interpolation,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(times: &[f64], values: &[f64], interpolation: Interpolation) -> Table {
        Table {
            times: times.to_vec(),
            values: values.to_vec(),
            interpolation,
        }
    }

    #[test]
    fn step_switches_at_its_time_even_a_few_ulp_early() {
        let s = Signal::Step {
            time: 0.3,
            before: 1.0,
            after: 2.0,
        };
        assert_eq!(s.value(0.2999), 1.0);
        // A grid point computed as t0 + k H can land a few ULP before the switching time.
        assert_eq!(s.value(0.3 - 1e-16), 2.0);
        assert_eq!(s.value(0.3), 2.0);
        assert_eq!(s.value(5.0), 2.0);
    }

    #[test]
    fn ramp_rises_linearly_then_holds() {
        let s = Signal::Ramp {
            start_time: 1.0,
            duration: 2.0,
            height: 4.0,
            offset: -1.0,
        };
        assert_eq!(s.value(0.0), -1.0);
        assert_eq!(s.value(2.0), 1.0);
        assert_eq!(s.value(3.0), 3.0);
        assert_eq!(s.value(10.0), 3.0);
    }

    #[test]
    fn sine_matches_its_formula_and_starts_at_start_time() {
        let s = Signal::Sine {
            amplitude: 0.5,
            frequency: 2.0,
            phase: 0.25,
            offset: 0.1,
            start_time: 0.5,
        };
        assert_eq!(s.value(0.2), 0.1);
        let t = 0.8_f64;
        let expected = 0.1 + 0.5 * (2.0 * PI * 2.0 * (t - 0.5) + 0.25).sin();
        assert_eq!(s.value(t), expected);
    }

    #[test]
    fn chirp_instantaneous_frequency_sweeps_and_phase_is_continuous() {
        let s = Signal::Chirp {
            amplitude: 1.0,
            f0: 1.0,
            f1: 5.0,
            duration: 2.0,
            phase: 0.0,
            offset: 0.0,
            start_time: 0.0,
        };
        // phi(tau) = 2 pi (tau + tau^2): at tau = 0.25, phi = 2 pi * 0.3125.
        assert!((s.value(0.25) - (2.0 * PI * 0.3125).sin()).abs() < 1e-15);
        // Continuity at the end of the sweep.
        let before = s.value(2.0 - 1e-9);
        let after = s.value(2.0 + 1e-9);
        assert!((before - after).abs() < 1e-6, "{before} vs {after}");
        // After the sweep the period is 1/f1.
        assert!((s.value(2.5) - s.value(2.7)).abs() < 1e-12);
    }

    #[test]
    fn multisine_is_the_sum_of_its_lines_and_round_trips_through_toml() {
        let s = Signal::Multisine {
            frequencies: vec![0.05, 0.13],
            amplitudes: vec![0.2, 0.1],
            phases: vec![0.3, -1.2],
            offset: 0.01,
            start_time: 1.0,
        };
        assert_eq!(s.value(0.5), 0.01);
        let t = 3.25_f64;
        let expected = 0.01
            + 0.2 * (2.0 * PI * 0.05 * (t - 1.0) + 0.3).sin()
            + 0.1 * (2.0 * PI * 0.13 * (t - 1.0) - 1.2).sin();
        assert_eq!(s.value(t), expected);
        s.validate_over("plant.tau_ext", 0.0, 100.0).unwrap();
        #[derive(Serialize, Deserialize)]
        struct Holder {
            stimulus: Signal,
        }
        let text = toml::to_string(&Holder {
            stimulus: s.clone(),
        })
        .unwrap();
        assert!(text.contains("kind = \"multisine\""), "{text}");
        let back: Holder = toml::from_str(&text).unwrap();
        assert_eq!(back.stimulus, s);
        // Bit for bit: the shortest round-trip form of each number is written.
        assert_eq!(back.stimulus.value(t).to_bits(), expected.to_bits());
        let parsed: Holder = toml::from_str(
            "[stimulus]\nkind = \"multisine\"\nfrequencies = [1.0]\namplitudes = [0.5]\nphases = [0.0]\n",
        )
        .unwrap();
        assert_eq!(parsed.stimulus.value(0.25), 0.5);
        // As a system file's [[stimulus]] entry, written and read back.
        let entry = crate::scenario::StimulusEntry {
            input: "plant.tau_ext".into(),
            signal: s.clone(),
        };
        #[derive(Serialize, Deserialize)]
        struct Entries {
            stimulus: Vec<crate::scenario::StimulusEntry>,
        }
        let text = toml::to_string(&Entries {
            stimulus: vec![entry.clone()],
        })
        .unwrap();
        let back: Entries = toml::from_str(&text).unwrap();
        assert_eq!(back.stimulus, vec![entry]);
    }

    #[test]
    fn multisine_validation_names_the_bad_list() {
        let ms = |f: Vec<f64>, a: Vec<f64>, p: Vec<f64>| Signal::Multisine {
            frequencies: f,
            amplitudes: a,
            phases: p,
            offset: 0.0,
            start_time: 0.0,
        };
        let err = |s: Signal| s.validate("u").unwrap_err().to_string();
        assert!(err(ms(vec![], vec![], vec![])).contains("at least one line"));
        let e = err(ms(vec![1.0, 2.0], vec![1.0], vec![0.0, 0.0]));
        assert!(e.contains("2 frequencies, 1 amplitudes, 2 phases"), "{e}");
        let e = err(ms(vec![1.0], vec![f64::NAN], vec![0.0]));
        assert!(e.contains("amplitudes[0]"), "{e}");
        let e = err(ms(vec![1.0, -2.0], vec![1.0, 1.0], vec![0.0, 0.0]));
        assert!(e.contains("frequencies[1] = -2 is negative"), "{e}");
        let huge = ms(vec![1.0, 1.0], vec![f64::MAX, f64::MAX], vec![0.0, 0.0]);
        assert!(huge.validate_over("u", 0.0, 1.0).is_err());
    }

    #[test]
    fn validate_refuses_bad_parameters_naming_the_stimulus() {
        let err = Signal::Chirp {
            amplitude: 1.0,
            f0: 1.0,
            f1: 2.0,
            duration: 0.0,
            phase: 0.0,
            offset: 0.0,
            start_time: 0.0,
        }
        .validate("plant.tau_ext")
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("plant.tau_ext") && err.contains("duration"),
            "{err}"
        );
        assert!(Signal::Constant { value: f64::NAN }.validate("x").is_err());
        let decreasing = Signal::Table(TableSource::read(
            "x.csv".into(),
            "x".into(),
            table(&[0.0, 2.0, 1.0], &[0.0; 3], Interpolation::Linear),
        ));
        assert!(decreasing.validate("x").is_err());
    }

    #[test]
    fn linear_table_interpolates_and_holds_the_ends() {
        let tab = table(&[0.0, 1.0, 3.0], &[0.0, 10.0, 30.0], Interpolation::Linear);
        assert_eq!(tab.value(-1.0), 0.0);
        assert_eq!(tab.value(0.5), 5.0);
        assert_eq!(tab.value(2.0), 20.0);
        assert_eq!(tab.value(3.0), 30.0);
        assert_eq!(tab.value(4.0), 30.0);
    }

    #[test]
    fn linear_table_uses_fmpy_weights_bit_for_bit() {
        let tab = table(&[0.0, 0.3], &[0.1, 0.7], Interpolation::Linear);
        let time = 0.1;
        let w0 = (0.3 - time) / (0.3 - 0.0);
        let w1 = 1.0 - w0;
        assert_eq!(tab.value(time).to_bits(), (w0 * 0.1 + w1 * 0.7).to_bits());
    }

    #[test]
    fn repeated_time_takes_the_value_after_the_jump() {
        let tab = table(
            &[0.0, 1.0, 1.0, 2.0],
            &[0.0, 1.0, 5.0, 5.0],
            Interpolation::Linear,
        );
        assert_eq!(tab.value(1.0), 5.0);
        assert_eq!(tab.value(0.5), 0.5);
        assert_eq!(tab.event_times(), vec![1.0]);
    }

    #[test]
    fn before_an_event_a_table_gives_the_value_fmpy_sets_in_initialisation_mode() {
        let linear = table(
            &[0.0, 1.0, 1.0, 2.0],
            &[0.0, 1.0, 5.0, 5.0],
            Interpolation::Linear,
        );
        assert_eq!(linear.value_at(1.0, false), 1.0);
        assert_eq!(linear.value_at(0.5, false), 0.5);
        let hold = table(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], Interpolation::Hold);
        assert_eq!(hold.value_at(1.0, false), 1.0);
        assert_eq!(hold.value_at(1.5, false), 2.0);
        // Before the first row the first value holds either way.
        assert_eq!(hold.value_at(0.0, false), 1.0);
        let s = Signal::Table(TableSource::read("x.csv".into(), "x".into(), hold));
        assert_eq!((s.initial_value(1.0), s.value(1.0)), (1.0, 2.0));
    }

    #[test]
    fn hold_table_keeps_the_last_sample() {
        let tab = table(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], Interpolation::Hold);
        assert_eq!(tab.value(0.5), 1.0);
        assert_eq!(tab.value(1.0), 2.0);
        assert_eq!(tab.value(1.0 - 1e-12), 2.0);
        assert_eq!(tab.value(1.9), 2.0);
        assert_eq!(tab.event_times(), vec![1.0, 2.0]);
    }

    #[test]
    fn csv_is_read_with_quoted_header_and_checked() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("in.csv");
        std::fs::write(&good, "\"time\",\"u\",\"v\"\n0,1,2\n0.5,3,4\n").unwrap();
        let cols = CsvColumns::read(&good).unwrap();
        assert_eq!(cols.times, vec![0.0, 0.5]);
        assert_eq!(cols.columns[1], ("v".to_string(), vec![2.0, 4.0]));
        assert_eq!(
            cols.table("u", Interpolation::Linear).unwrap().value(0.25),
            2.0
        );

        let bad = dir.path().join("bad.csv");
        std::fs::write(&bad, "time,u\n0,1\n1,x\n").unwrap();
        let err = CsvColumns::read(&bad).unwrap_err().to_string();
        assert!(err.contains("row 3") && err.contains("\"x\""), "{err}");

        std::fs::write(&bad, "t,u\n0,1\n").unwrap();
        assert!(matches!(
            CsvColumns::read(&bad),
            Err(SignalError::NoTimeColumn { .. })
        ));

        std::fs::write(&bad, "time,u,v,u\n0,1,2,3\n").unwrap();
        let err = CsvColumns::read(&bad).unwrap_err();
        assert!(
            matches!(
                &err,
                SignalError::RepeatedColumn { column, first: 2, second: 4, .. } if column == "u"
            ),
            "{err}"
        );

        std::fs::write(&bad, "time,u\n1,1\n0,1\n").unwrap();
        assert!(matches!(
            CsvColumns::read(&bad),
            Err(SignalError::TimeDecreases { row: 3, .. })
        ));
    }
}
