//! Where recorded values go: a [`Sink`] receives the rows of a run step by step.
//!
//! - [`CsvSink`] streams every row to a CSV file ([`crate::recorder`]) and keeps nothing.
//! - [`MemorySink`] keeps the rows in columns, preallocated for the number of rows the run
//!   will give (with `try_reserve`, so an allocation that cannot be made is an error, not an
//!   abort), and yields a [`Recording`], which the measurements of the `measure` crate read.
//!
//! Before a run starts the master asks the sink whether its rows fit ([`Sink::check`]): each
//! sink has a documented limit, and a run that would exceed it is refused with an error that
//! names the limit and the option that raises it ([`LimitExceeded`]).

use std::path::{Path, PathBuf};

use crate::master::{EarlyEnd, FailureReport};
use crate::recorder::{self, Cell, CsvRecorder, Num};
use crate::system::{Array, Port, Value, ValueType};

mod cells;
use cells::{element_number, Cells};

/// The default limit of CSV output, bytes (10 GiB).
pub const DEFAULT_MAX_CSV_BYTES: u64 = 10 << 30;
/// The default limit of in-memory results, bytes of values (2 GiB).
pub const DEFAULT_MAX_MEMORY_BYTES: u64 = 2 << 30;
/// The most bytes one value takes in a CSV file, separator included: the longest shortest
/// round-trip text of an f64 in Python's layout is 24 characters (`-2.2250738585072014e-308`),
/// an Integer at most 11, a Boolean 1. Strings are counted at this bound too, though a longer
/// string takes more.
pub const CSV_BYTES_PER_VALUE: u64 = 25;
/// Bytes per value in memory: an f64 (a String column keeps a `String` per row, counted at
/// the size of its header).
pub const MEMORY_BYTES_PER_VALUE: u64 = 8;

/// A run that would exceed a limit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the run needs {} {quantity}, more than the limit of {limit} (raise it with {option}, or {field} in the library)", needed_text(*.needed))]
pub struct LimitExceeded {
    /// What is counted, e.g. `steps` or `bytes of CSV output`.
    pub quantity: String,
    pub needed: u64,
    pub limit: u64,
    /// The command-line option that raises it, e.g. `--max-steps`.
    pub option: &'static str,
    /// The library field, e.g. `Limits::max_steps`.
    pub field: &'static str,
}

/// A count, or "more than 10^19" for one that saturated at `u64::MAX` (a run of absurd size
/// whose exact count is of no use).
fn needed_text(needed: u64) -> String {
    if needed == u64::MAX {
        "more than 10^19".to_string()
    } else {
        needed.to_string()
    }
}

/// Why a sink failed.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error(transparent)]
    Limit(#[from] LimitExceeded),
    #[error(transparent)]
    Csv(#[from] recorder::RecordError),
    #[error("cannot reserve memory for {rows} rows of {columns} columns: {message} (record fewer variables or use --record-every)")]
    Memory {
        rows: u64,
        columns: usize,
        message: String,
    },
    #[error("{0}")]
    Other(String),
}

/// Receives the recorded values of a run.
pub trait Sink {
    /// Before anything runs: refuses `rows` rows of `columns` (besides time) when they would
    /// exceed the sink's limit.
    fn check(&self, columns: &[Port], rows: u64) -> Result<(), SinkError>;
    /// Before the first row, with at most `rows` rows to come.
    fn begin(&mut self, columns: &[Port], rows: u64) -> Result<(), SinkError>;
    /// One row: the time and one value per column.
    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), SinkError>;
    /// After the last row, whatever the outcome: flush.
    fn finish(&mut self) -> Result<(), SinkError>;
}

/// Streams rows to a CSV file; nothing is kept in memory.
///
/// [`Sink::begin`] writes the header to a temporary file in the same directory
/// (`.<name>.<random>.part`), and the rows stream into it; [`Sink::finish`] renames it over
/// the output when the run ends, at its stop time, on a cancel or after a failure (keeping the
/// rows before it). Until then the output is the earlier file, whole. A run refused by its
/// checks, or one that fails before its first row (in initialisation), leaves an existing file
/// at the path untouched and no temporary file behind. A killed process leaves its temporary
/// file, which the next run over the same output removes ([`remove_stale_parts`]): each run
/// holds an exclusive lock on its own, so a part that can be locked belongs to no run.
pub struct CsvSink {
    path: PathBuf,
    /// Column names; `None` for the `instance.variable` names of the ports.
    names: Option<Vec<String>>,
    max_bytes: u64,
    recorder: Option<CsvRecorder<std::fs::File>>,
    /// The temporary file until [`Sink::finish`] renames it to `path`; dropping it removes it.
    pending: Option<tempfile::TempPath>,
    rows: u64,
    /// fmpy's `write_csv` cells ([`CsvSink::fmpy_cells`]), with the reused texts of array cells.
    fmpy: Option<FmpyCells>,
    /// Whether a column is an array (its row is laid out a cell per element).
    arrays: bool,
}

/// The state of fmpy's cells: one reused text per column, and scratch for the digits.
#[derive(Default)]
struct FmpyCells {
    texts: Vec<String>,
    scratch: String,
}

impl CsvSink {
    /// A sink writing `path`, refusing runs that need more than `max_bytes`.
    pub fn new(path: &Path, max_bytes: u64) -> CsvSink {
        CsvSink {
            path: path.to_path_buf(),
            names: None,
            max_bytes,
            recorder: None,
            pending: None,
            rows: 0,
            fmpy: None,
            arrays: false,
        }
    }

    /// Cells as fmpy's `write_csv` writes them (`harness simulate`): Booleans `True` and
    /// `False`, and an array variable as one column whose cell holds its elements as `%.16g`,
    /// separated by spaces.
    pub fn fmpy_cells(mut self) -> CsvSink {
        self.fmpy = Some(FmpyCells::default());
        self
    }

    /// Header names other than the ports' `instance.variable` (`simulate` writes the bare
    /// variable names, as fmpy does).
    pub fn with_names(mut self, names: Vec<String>) -> CsvSink {
        self.names = Some(names);
        self
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn header(&self, columns: &[Port]) -> Vec<String> {
        self.names
            .clone()
            .unwrap_or_else(|| columns.iter().flat_map(Port::column_names).collect())
    }

    /// The values of a row in the file: one per element of an array column, except in
    /// fmpy's cells, where an array is one.
    fn values(&self, columns: &[Port]) -> u64 {
        if self.fmpy.is_some() {
            columns.len() as u64
        } else {
            columns.iter().map(|p| p.columns() as u64).sum()
        }
    }

    /// The estimated size of the file: the header, then `rows` rows of time and the columns
    /// at [`CSV_BYTES_PER_VALUE`] each.
    pub fn estimate(&self, columns: &[Port], rows: u64) -> u64 {
        let header: u64 = self
            .header(columns)
            .iter()
            .map(|n| n.len() as u64 + 3)
            .sum::<u64>()
            + 7;
        let per_row = (self.values(columns) + 1).saturating_mul(CSV_BYTES_PER_VALUE);
        header.saturating_add(rows.saturating_mul(per_row))
    }
}

impl Sink for CsvSink {
    fn check(&self, columns: &[Port], rows: u64) -> Result<(), SinkError> {
        if self.fmpy.is_some() {
            // fmpy writes arrays as one column each.
            return within_bytes(
                &[],
                self.estimate(columns, rows),
                self.max_bytes,
                || format!("bytes of CSV output ({rows} rows)"),
                ("--max-output-bytes", "Limits::max_csv_bytes"),
            );
        }
        within_bytes(
            columns,
            self.estimate(columns, rows),
            self.max_bytes,
            || {
                format!(
                    "bytes of CSV output ({rows} rows of {} values at up to \
                     {CSV_BYTES_PER_VALUE} bytes)",
                    self.values(columns) + 1
                )
            },
            ("--max-output-bytes", "Limits::max_csv_bytes"),
        )
    }

    fn begin(&mut self, columns: &[Port], _rows: u64) -> Result<(), SinkError> {
        use std::os::unix::fs::PermissionsExt;
        let names = self.header(columns);
        let file = self.path.display().to_string();
        let io = |source| recorder::RecordError::Io {
            file: file.clone(),
            source,
        };
        let (dir, prefix) = part_prefix(&self.path);
        remove_stale_parts(dir, &prefix);
        let temp = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(PART_SUFFIX)
            // The mode of a file created with File::create (the umask applies).
            .permissions(std::fs::Permissions::from_mode(0o666))
            .tempfile_in(dir)
            .map_err(io)?;
        // Held until the handle is closed (by this sink, or by the kernel for a killed
        // process); another run takes a part it can lock for a stale one.
        temp.as_file().lock().map_err(io)?;
        let (handle, temp_path) = temp.into_parts();
        let mut recorder = CsvRecorder::new(handle, file, &names)?;
        // The header on disk at once: a part with bytes in it and no lock is stale.
        recorder.flush()?;
        self.recorder = Some(recorder);
        self.arrays = columns.iter().any(|p| p.elements().is_some());
        self.pending = Some(temp_path);
        Ok(())
    }

    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), SinkError> {
        let recorder = self
            .recorder
            .as_mut()
            .ok_or_else(|| SinkError::Other("a row before the header".into()))?;
        if let Some(fmpy) = &mut self.fmpy {
            fmpy.texts.resize(values.len(), String::new());
            for (v, text) in values.iter().zip(fmpy.texts.iter_mut()) {
                text.clear();
                if let Value::Array(a) = v {
                    crate::gformat::format_array(a, text, &mut fmpy.scratch);
                }
            }
            recorder.write_cells(
                time,
                values.iter().zip(&fmpy.texts).map(|(v, text)| match v {
                    Value::Boolean(b) => Cell::Text(if *b { "True" } else { "False" }),
                    Value::Array(_) => Cell::Text(text),
                    other => cell(other),
                }),
            )?;
        } else if self.arrays {
            // A cell per element of an array, made as the row is laid out.
            recorder.write_cells(time, Cells::new(values))?;
        } else {
            // Each value's cell is made as the row is laid out (a String's borrows from it).
            recorder.write_cells(time, values.iter().map(cell))?;
        }
        self.rows += 1;
        Ok(())
    }

    /// Flushes the rows and renames the temporary file over the output; without a row, the
    /// temporary file is removed and an existing output stays as it was.
    fn finish(&mut self) -> Result<(), SinkError> {
        let Some(temp) = self.pending.take() else {
            return Ok(());
        };
        if self.rows == 0 {
            return Ok(());
        }
        if let Some(r) = &mut self.recorder {
            r.flush()?;
        }
        temp.persist(&self.path)
            .map_err(|e| recorder::RecordError::Io {
                file: self.path.display().to_string(),
                source: e.error,
            })?;
        Ok(())
    }
}

/// The name ending of a CSV sink's temporary files.
const PART_SUFFIX: &str = ".part";

/// The directory of `path` and the name prefix of its temporary files (`.<name>.`).
fn part_prefix(path: &Path) -> (&Path, String) {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "results".into());
    (dir, format!(".{name}."))
}

/// A part older than this is stale even if it is empty.
const EMPTY_PART_AGE: std::time::Duration = std::time::Duration::from_secs(60);

/// Removes the temporary files `<prefix><random>.part` in `dir` that no run holds: those it can
/// lock. A run creates its part, then locks it, then writes the header, so an empty part that
/// can be locked may be one whose run has not locked it yet; it is removed only when it is
/// older than [`EMPTY_PART_AGE`]. What cannot be read or removed is left alone: the run does
/// not depend on it.
fn remove_stale_parts(dir: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if !(name.starts_with(prefix) && name.ends_with(PART_SUFFIX)) {
            continue;
        }
        if !entry.file_type().is_ok_and(|t| t.is_file()) {
            continue;
        }
        let path = entry.path();
        let Ok(file) = bounded_io::open_file(&path) else {
            continue;
        };
        if file.try_lock().is_err() {
            continue;
        }
        let stale = file.metadata().is_ok_and(|m| {
            m.len() > 0
                || m.modified()
                    .ok()
                    .and_then(|t| t.elapsed().ok())
                    .is_some_and(|age| age > EMPTY_PART_AGE)
        });
        if stale {
            let _ = std::fs::remove_file(&path);
        }
    }
}

/// The cell of a value.
fn cell(v: &Value) -> Cell<'_> {
    match v {
        Value::String(s) => Cell::Text(s),
        other => number_cell(other),
    }
}

/// The cell of a number or a Boolean; the sinks refuse Binary columns before the run
/// ([`recordable`]), a String goes through [`cell`] and an array through [`Cells`].
fn number_cell(v: &Value) -> Cell<'static> {
    match v {
        Value::Float32(x) => Cell::Real32(*x),
        Value::Float64(x) => Cell::Real(*x),
        Value::Int8(x) => Cell::Integer(i64::from(*x)),
        Value::UInt8(x) => Cell::Unsigned(u64::from(*x)),
        Value::Int16(x) => Cell::Integer(i64::from(*x)),
        Value::UInt16(x) => Cell::Unsigned(u64::from(*x)),
        Value::Int32(x) => Cell::Integer(i64::from(*x)),
        Value::UInt32(x) => Cell::Unsigned(u64::from(*x)),
        Value::Int64(x) => Cell::Integer(*x),
        Value::UInt64(x) => Cell::Unsigned(*x),
        Value::Boolean(x) => Cell::Boolean(*x),
        Value::String(_) | Value::Binary(_) | Value::Array(_) => Cell::Text(""),
    }
}

/// A number or a Boolean as the memory sink keeps it: an `f64` (integers beyond 2^53 are
/// rounded; Booleans are 0 and 1).
fn number(v: &Value) -> f64 {
    match v {
        Value::Float32(x) => f64::from(*x),
        Value::Float64(x) => *x,
        Value::Int8(x) => f64::from(*x),
        Value::UInt8(x) => f64::from(*x),
        Value::Int16(x) => f64::from(*x),
        Value::UInt16(x) => f64::from(*x),
        Value::Int32(x) => f64::from(*x),
        Value::UInt32(x) => f64::from(*x),
        Value::Int64(x) => *x as f64,
        Value::UInt64(x) => *x as f64,
        Value::Boolean(x) => f64::from(u8::from(*x)),
        Value::String(_) | Value::Binary(_) | Value::Array(_) => f64::NAN,
    }
}

/// A sink's check before a run: every column recordable, and the `needed` bytes within `limit`
/// (else a [`LimitExceeded`] counting `quantity()`, raised by the option and field named).
fn within_bytes(
    columns: &[Port],
    needed: u64,
    limit: u64,
    quantity: impl FnOnce() -> String,
    (option, field): (&'static str, &'static str),
) -> Result<(), SinkError> {
    recordable(columns)?;
    if needed > limit {
        return Err(LimitExceeded {
            quantity: quantity(),
            needed,
            limit,
            option,
            field,
        }
        .into());
    }
    Ok(())
}

/// Refuses the columns no sink records: Binary values (fmpy leaves them out too).
fn recordable(columns: &[Port]) -> Result<(), SinkError> {
    match columns.iter().find(|p| p.ty == ValueType::Binary) {
        Some(p) => Err(SinkError::Other(format!(
            "{} is a {} variable: the results record numbers, Booleans and Strings",
            p.name,
            p.type_text()
        ))),
        None => Ok(()),
    }
}

/// The values of one recorded column.
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnData {
    /// Reals, Integers and Booleans (as 0 and 1): every value of these types exactly, but
    /// for the 64-bit integers, which have variants of their own.
    Numbers(Vec<f64>),
    /// Int64 values (an FMI 3.0 Enumeration's too), exactly, and as the f64 the metrics read.
    Int64 { exact: Vec<i64>, numbers: Vec<f64> },
    /// UInt64 values, exactly, and as the f64 the metrics read.
    UInt64 { exact: Vec<u64>, numbers: Vec<f64> },
    /// Strings.
    Text(Vec<String>),
}

/// One recorded column.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// `instance.variable`.
    pub name: String,
    pub ty: ValueType,
    pub data: ColumnData,
}

/// How a recorded run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// It reached the end of its grid.
    Completed,
    /// An FMU discarded a step and asked to terminate: it ended early without an error.
    Discarded(EarlyEnd),
    /// The cancel flag was set; it stopped between two steps.
    Cancelled {
        /// The communication point it stopped at.
        time: f64,
    },
    /// An FMU failed; the rows before the failure are kept.
    Failed(Box<FailureReport>),
}

/// A run's recorded values in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Row times, s.
    pub time: Vec<f64>,
    pub columns: Vec<Column>,
    pub status: RunStatus,
    /// Warnings of the run (an early end is one).
    pub warnings: Vec<String>,
    /// The status in words ([`Recording::end_text`]).
    end_text: String,
}

impl Recording {
    /// Builds a recording (the status text is derived from `status`).
    pub fn new(
        time: Vec<f64>,
        columns: Vec<Column>,
        status: RunStatus,
        warnings: Vec<String>,
    ) -> Recording {
        let end_text = match &status {
            RunStatus::Completed => String::new(),
            RunStatus::Discarded(e) => format!(
                "{} discarded the step from t = {} and asked to terminate",
                e.slave,
                Num(e.step_start)
            ),
            RunStatus::Cancelled { time } => format!("cancelled at t = {}", Num(*time)),
            RunStatus::Failed(report) => report.to_string(),
        };
        Recording {
            time,
            columns,
            status,
            warnings,
            end_text,
        }
    }

    /// A numeric column by `instance.variable`.
    pub fn values(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .and_then(|c| match &c.data {
                ColumnData::Numbers(v)
                | ColumnData::Int64 { numbers: v, .. }
                | ColumnData::UInt64 { numbers: v, .. } => Some(v.as_slice()),
                ColumnData::Text(_) => None,
            })
    }

    /// A String column by `instance.variable`.
    pub fn text(&self, name: &str) -> Option<&[String]> {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .and_then(|c| match &c.data {
                ColumnData::Text(v) => Some(v.as_slice()),
                _ => None,
            })
    }

    /// The time of the last row.
    pub fn end_time(&self) -> Option<f64> {
        self.time.last().copied()
    }

    /// How the run ended, in words: empty for a completed run, else who ended or failed it
    /// and when.
    pub fn end_text(&self) -> &str {
        &self.end_text
    }
}

/// Keeps the rows in memory, preallocated; refuses runs whose values would take more than
/// `max_bytes`.
pub struct MemorySink {
    max_bytes: u64,
    time: Vec<f64>,
    columns: Vec<Column>,
}

impl MemorySink {
    pub fn new(max_bytes: u64) -> MemorySink {
        MemorySink {
            max_bytes,
            time: Vec::new(),
            columns: Vec::new(),
        }
    }

    /// The bytes `rows` rows of time and `columns` (an array's elements each) take; a 64-bit
    /// integer is kept twice (exactly, and as an f64).
    pub fn estimate(columns: &[Port], rows: u64) -> u64 {
        let values: u64 = columns
            .iter()
            .map(|p| {
                let wide = matches!(p.ty, ValueType::Int64 | ValueType::UInt64);
                p.columns() as u64 * if wide { 2 } else { 1 }
            })
            .sum();
        rows.saturating_mul(values + 1)
            .saturating_mul(MEMORY_BYTES_PER_VALUE)
    }

    /// The recording, with how the run ended.
    pub fn into_recording(self, status: RunStatus, warnings: Vec<String>) -> Recording {
        Recording::new(self.time, self.columns, status, warnings)
    }

    /// Rows kept so far.
    pub fn rows(&self) -> usize {
        self.time.len()
    }
}

impl Sink for MemorySink {
    fn check(&self, columns: &[Port], rows: u64) -> Result<(), SinkError> {
        within_bytes(
            columns,
            MemorySink::estimate(columns, rows),
            self.max_bytes,
            || {
                format!(
                    "bytes of in-memory results ({rows} rows of {} values at \
                     {MEMORY_BYTES_PER_VALUE} bytes)",
                    columns.iter().map(Port::columns).sum::<usize>() + 1
                )
            },
            ("a larger memory limit", "Limits::max_memory_bytes"),
        )
    }

    fn begin(&mut self, columns: &[Port], rows: u64) -> Result<(), SinkError> {
        let n = usize::try_from(rows).unwrap_or(usize::MAX);
        let fail = |e: std::collections::TryReserveError| SinkError::Memory {
            rows,
            columns: columns.len(),
            message: e.to_string(),
        };
        self.time = Vec::new();
        self.time.try_reserve_exact(n).map_err(fail)?;
        self.columns = Vec::with_capacity(columns.len());
        for p in columns {
            for name in p.column_names() {
                let mut numbers = Vec::new();
                let data = match p.ty {
                    ValueType::String => {
                        let mut v = Vec::new();
                        v.try_reserve_exact(n).map_err(fail)?;
                        ColumnData::Text(v)
                    }
                    ValueType::Int64 => {
                        let mut exact = Vec::new();
                        exact.try_reserve_exact(n).map_err(fail)?;
                        numbers.try_reserve_exact(n).map_err(fail)?;
                        ColumnData::Int64 { exact, numbers }
                    }
                    ValueType::UInt64 => {
                        let mut exact = Vec::new();
                        exact.try_reserve_exact(n).map_err(fail)?;
                        numbers.try_reserve_exact(n).map_err(fail)?;
                        ColumnData::UInt64 { exact, numbers }
                    }
                    _ => {
                        numbers.try_reserve_exact(n).map_err(fail)?;
                        ColumnData::Numbers(numbers)
                    }
                };
                self.columns.push(Column {
                    name,
                    ty: p.ty,
                    data,
                });
            }
        }
        Ok(())
    }

    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), SinkError> {
        let found: usize = values.iter().map(|v| v.elements().unwrap_or(1)).sum();
        if found != self.columns.len() {
            return Err(SinkError::Other(format!(
                "a row of {found} values for {} columns",
                self.columns.len()
            )));
        }
        self.time.push(time);
        let mut columns = self.columns.iter_mut();
        for value in values {
            match value {
                Value::Array(a) => {
                    for (k, column) in columns.by_ref().take(a.len()).enumerate() {
                        match (&mut column.data, a) {
                            (ColumnData::Text(v), Array::String(s)) => v.push(s[k].clone()),
                            (ColumnData::Text(v), other) => {
                                v.push(other.get(k).map(|x| x.to_string()).unwrap_or_default())
                            }
                            (ColumnData::Int64 { exact, numbers }, Array::Int64(x)) => {
                                exact.push(x[k]);
                                numbers.push(x[k] as f64);
                            }
                            (ColumnData::UInt64 { exact, numbers }, Array::UInt64(x)) => {
                                exact.push(x[k]);
                                numbers.push(x[k] as f64);
                            }
                            (
                                ColumnData::Numbers(v)
                                | ColumnData::Int64 { numbers: v, .. }
                                | ColumnData::UInt64 { numbers: v, .. },
                                other,
                            ) => v.push(element_number(other, k)),
                        }
                    }
                }
                scalar => {
                    if let Some(column) = columns.next() {
                        match (&mut column.data, scalar) {
                            (ColumnData::Text(v), Value::String(s)) => v.push(s.clone()),
                            (ColumnData::Text(v), other) => v.push(other.to_string()),
                            (ColumnData::Int64 { exact, numbers }, Value::Int64(x)) => {
                                exact.push(*x);
                                numbers.push(*x as f64);
                            }
                            (ColumnData::UInt64 { exact, numbers }, Value::UInt64(x)) => {
                                exact.push(*x);
                                numbers.push(*x as f64);
                            }
                            (
                                ColumnData::Numbers(v)
                                | ColumnData::Int64 { numbers: v, .. }
                                | ColumnData::UInt64 { numbers: v, .. },
                                other,
                            ) => v.push(number(other)),
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests;
