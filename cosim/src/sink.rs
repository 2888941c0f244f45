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

/// The cells of a row whose values hold arrays: one per scalar, one per element of an array.
struct Cells<'a> {
    values: std::slice::Iter<'a, Value>,
    /// The array being laid out and its next element.
    array: Option<(&'a Array, usize)>,
    left: usize,
}

impl<'a> Cells<'a> {
    fn new(values: &'a [Value]) -> Cells<'a> {
        Cells {
            left: values.iter().map(|v| v.elements().unwrap_or(1)).sum(),
            values: values.iter(),
            array: None,
        }
    }
}

impl<'a> Iterator for Cells<'a> {
    type Item = Cell<'a>;

    fn next(&mut self) -> Option<Cell<'a>> {
        loop {
            if let Some((a, k)) = &mut self.array {
                if *k < a.len() {
                    let c = element_cell(a, *k);
                    *k += 1;
                    self.left -= 1;
                    return Some(c);
                }
                self.array = None;
            }
            match self.values.next()? {
                Value::Array(a) => self.array = Some((a, 0)),
                v => {
                    self.left -= 1;
                    return Some(cell(v));
                }
            }
        }
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.left, Some(self.left))
    }
}

impl ExactSizeIterator for Cells<'_> {}

/// Element `k` of an array as a cell, as [`cell`] makes that of a scalar.
fn element_cell(a: &Array, k: usize) -> Cell<'_> {
    match a {
        Array::Float32(v) => Cell::Real32(v[k]),
        Array::Float64(v) => Cell::Real(v[k]),
        Array::Int8(v) => Cell::Integer(i64::from(v[k])),
        Array::UInt8(v) => Cell::Unsigned(u64::from(v[k])),
        Array::Int16(v) => Cell::Integer(i64::from(v[k])),
        Array::UInt16(v) => Cell::Unsigned(u64::from(v[k])),
        Array::Int32(v) => Cell::Integer(i64::from(v[k])),
        Array::UInt32(v) => Cell::Unsigned(u64::from(v[k])),
        Array::Int64(v) => Cell::Integer(v[k]),
        Array::UInt64(v) => Cell::Unsigned(v[k]),
        Array::Boolean(v) => Cell::Boolean(v[k]),
        Array::String(v) => Cell::Text(&v[k]),
        Array::Binary(_) => Cell::Text(""),
    }
}

/// Element `k` of an array as the memory sink keeps it ([`number`]).
fn element_number(a: &Array, k: usize) -> f64 {
    match element_cell(a, k) {
        Cell::Real32(x) => f64::from(x),
        Cell::Real(x) => x,
        Cell::Integer(x) => x as f64,
        Cell::Unsigned(x) => x as f64,
        Cell::Boolean(x) => f64::from(u8::from(x)),
        Cell::Text(_) => f64::NAN,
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
mod tests {
    use super::*;

    fn port(name: &str, ty: ValueType) -> Port {
        Port::scalar(0, 0, ty, name)
    }

    #[test]
    fn the_memory_sink_preallocates_and_keeps_typed_columns() {
        let columns = [
            port("a.x", ValueType::Float64),
            port("a.n", ValueType::Int32),
            port("a.b", ValueType::Boolean),
            port("a.s", ValueType::String),
        ];
        let mut sink = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
        sink.check(&columns, 3).unwrap();
        sink.begin(&columns, 3).unwrap();
        assert!(sink.time.capacity() >= 3);
        for k in 0..3 {
            sink.row(
                k as f64,
                &[
                    Value::Float64(0.5 * k as f64),
                    Value::Int32(k),
                    Value::Boolean(k == 1),
                    Value::String(format!("s{k}")),
                ],
            )
            .unwrap();
        }
        let r = sink.into_recording(RunStatus::Completed, Vec::new());
        assert_eq!(r.time, vec![0.0, 1.0, 2.0]);
        assert_eq!(r.values("a.x"), Some(&[0.0, 0.5, 1.0][..]));
        assert_eq!(r.values("a.n"), Some(&[0.0, 1.0, 2.0][..]));
        assert_eq!(r.values("a.b"), Some(&[0.0, 1.0, 0.0][..]));
        assert_eq!(r.text("a.s").unwrap()[2], "s2");
        assert_eq!(r.end_text(), "");
    }

    #[test]
    fn limits_are_named_with_their_option() {
        let columns = [port("a.x", ValueType::Float64)];
        let memory = MemorySink::new(1000);
        let e = memory.check(&columns, 1000).unwrap_err().to_string();
        assert!(
            e.contains("16000 bytes of in-memory results")
                && e.contains("Limits::max_memory_bytes"),
            "{e}"
        );
        memory.check(&columns, 62).unwrap();
        let csv = CsvSink::new(Path::new("/nonexistent/x.csv"), 1 << 20);
        let e = csv.check(&columns, 1 << 20).unwrap_err().to_string();
        assert!(
            e.contains("bytes of CSV output") && e.contains("--max-output-bytes"),
            "{e}"
        );
        // A refused run never creates its file.
        assert!(!Path::new("/nonexistent/x.csv").exists());
        // The estimate bounds what is written: the longest value texts, row after row.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.csv");
        let mut sink = CsvSink::new(&path, u64::MAX);
        let worst = [
            port("a.x", ValueType::Float64),
            port("a.n", ValueType::Int32),
        ];
        sink.begin(&worst, 100).unwrap();
        for _ in 0..100 {
            sink.row(
                -2.2250738585072014e-308,
                &[
                    Value::Float64(-2.2250738585072014e-308),
                    Value::Int32(i32::MIN),
                ],
            )
            .unwrap();
        }
        sink.finish().unwrap();
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(size <= sink.estimate(&worst, 100), "{size}");
        assert_eq!(sink.rows(), 100);
    }

    #[test]
    fn a_saturated_count_is_said_as_more_than() {
        let e = LimitExceeded {
            quantity: "steps".into(),
            needed: u64::MAX,
            limit: 1000,
            option: "--max-steps",
            field: "Limits::max_steps",
        };
        let text = e.to_string();
        assert!(
            text.starts_with("the run needs more than 10^19 steps, more than the limit of 1000"),
            "{text}"
        );
        assert!(!text.contains("18446744073709551615"), "{text}");
    }

    #[test]
    fn a_failed_allocation_is_an_error() {
        let columns = [port("a.x", ValueType::Float64)];
        let mut sink = MemorySink::new(u64::MAX);
        let e = sink.begin(&columns, u64::MAX / 4).unwrap_err();
        assert!(matches!(e, SinkError::Memory { .. }), "{e}");
    }

    #[test]
    fn binaries_are_not_recorded_and_other_numbers_are() {
        let csv = CsvSink::new(Path::new("x.csv"), u64::MAX);
        assert!(csv.check(&[port("a.b", ValueType::Binary)], 1).is_err());
        let columns = [
            port("a.f", ValueType::Float32),
            port("a.u", ValueType::UInt64),
            port("a.i", ValueType::Int8),
        ];
        let mut sink = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
        sink.check(&columns, 1).unwrap();
        sink.begin(&columns, 1).unwrap();
        sink.row(
            0.0,
            &[Value::Float32(0.5), Value::UInt64(7), Value::Int8(-3)],
        )
        .unwrap();
        let r = sink.into_recording(RunStatus::Completed, Vec::new());
        assert_eq!(r.values("a.f"), Some(&[0.5][..]));
        assert_eq!(r.values("a.u"), Some(&[7.0][..]));
        assert_eq!(r.values("a.i"), Some(&[-3.0][..]));
        // 64-bit integers are also kept exactly.
        let wide = [
            port("a.w", ValueType::UInt64),
            port("a.v", ValueType::Int64),
        ];
        let mut sink = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
        sink.begin(&wide, 1).unwrap();
        sink.row(0.0, &[Value::UInt64(u64::MAX), Value::Int64(i64::MIN + 1)])
            .unwrap();
        let r = sink.into_recording(RunStatus::Completed, Vec::new());
        assert!(
            matches!(&r.columns[0].data, ColumnData::UInt64 { exact, .. } if exact == &[u64::MAX])
        );
        assert!(
            matches!(&r.columns[1].data, ColumnData::Int64 { exact, .. } if exact == &[i64::MIN + 1])
        );
        assert_eq!(MemorySink::estimate(&wide, 1), 5 * MEMORY_BYTES_PER_VALUE);
    }

    #[test]
    fn an_array_is_recorded_as_a_column_per_element_named_row_major() {
        let mut v = port("a.y", ValueType::Int8);
        v.dimensions = vec![3];
        let mut m = port("a.A", ValueType::Float32);
        m.dimensions = vec![2, 2];
        let columns = [port("a.x", ValueType::Float64), v, m];
        assert_eq!(
            columns[2].column_names(),
            ["a.A[1,1]", "a.A[1,2]", "a.A[2,1]", "a.A[2,2]"]
        );
        let row = [
            Value::Float64(0.5),
            Value::Array(Array::Int8(vec![-1, 0, 127])),
            Value::Array(Array::Float32(vec![0.1, 2.0, -3.5, 1e-3])),
        ];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.csv");
        let mut sink = CsvSink::new(&path, u64::MAX);
        sink.check(&columns, 1).unwrap();
        sink.begin(&columns, 1).unwrap();
        sink.row(1.0, &row).unwrap();
        sink.finish().unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "\"time\",\"a.x\",\"a.y[1]\",\"a.y[2]\",\"a.y[3]\",\"a.A[1,1]\",\"a.A[1,2]\",\
             \"a.A[2,1]\",\"a.A[2,2]\"\n1.0,0.5,-1,0,127,0.1,2.0,-3.5,0.001\n"
        );
        assert!(std::fs::metadata(&path).unwrap().len() <= sink.estimate(&columns, 1));
        let mut memory = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
        memory.check(&columns, 1).unwrap();
        memory.begin(&columns, 1).unwrap();
        memory.row(1.0, &row).unwrap();
        // A row of the wrong shape is refused, not spread over the columns.
        assert!(memory.row(2.0, &row[..2]).is_err());
        let r = memory.into_recording(RunStatus::Completed, Vec::new());
        assert_eq!(r.columns.len(), 8);
        assert_eq!(r.values("a.y[3]"), Some(&[127.0][..]));
        assert_eq!(r.values("a.A[2,1]"), Some(&[-3.5][..]));
        assert_eq!(r.columns[5].ty, ValueType::Float32);
    }
}
