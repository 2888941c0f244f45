//! `load`, `System` and `Result`: runs of a system through the harness's in-memory run API.
//!
//! A run resolves the system file with the run's options (the same path as `harness run`
//! with `--set`, `--stop`, `--step`, `--algorithm`), instantiates its FMUs (loaded once per
//! process, [`crate::bundle`]) and records into memory. It runs on a thread of its own while
//! the calling thread, without the GIL, wakes every 10 ms to take the GIL and call
//! `PyErr_CheckSignals`: Ctrl-C sets the run's cancel flag, the run stops between two steps,
//! and `KeyboardInterrupt` is raised.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use cosim::master::MasterError;
use cosim::runtime::{resolve_scenario, RunError, RunOptions, Simulation};
use cosim::scenario::{Scenario, SystemFile};
use cosim::sink::{ColumnData, Recording, RunStatus, SinkError};
use cosim::system::Algorithm;
use cosim::system::ValueType;
use measure::{Recorded, RunEnd};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyImportError, PyKeyError, PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};

use crate::bundle::{hex, materialize, Bundle};
use crate::logs::LogBuffer;
use crate::metrics::MetricSpec;
use crate::run_args::{RecordEvery, RecordList, RunArgs};
use crate::{CosimWarning, EarlyEndWarning, FmuFailure, FmuLoadError, OutputError, UsageError};

/// Runs made in this process (a sweep's test watches it to kill a busy worker).
static RUNS: AtomicUsize = AtomicUsize::new(0);

/// How often a run gives Python's signal handlers a chance.
const SIGNAL_PERIOD: Duration = Duration::from_millis(10);

/// The harness's error as the exception of its class.
pub fn run_error(e: RunError) -> PyErr {
    let message = e.to_string();
    match e {
        RunError::Scenario(_) | RunError::System(_) => UsageError::new_err(message),
        RunError::Load(_) | RunError::LoadOf { .. } | RunError::Instantiate(_) => {
            FmuLoadError::new_err(message)
        }
        RunError::Master(MasterError::Slave(_)) => FmuFailure::new_err(message),
        RunError::Master(MasterError::Sink { .. }) => OutputError::new_err(message),
        RunError::Master(_) => UsageError::new_err(message),
        RunError::Sink(SinkError::Limit(_)) => UsageError::new_err(message),
        RunError::Sink(_) => OutputError::new_err(message),
    }
}

pub(crate) fn usage(message: impl Into<String>) -> PyErr {
    UsageError::new_err(message.into())
}

/// What a run gives back: the recording and the warnings of resolution.
struct Ran {
    recording: Recording,
    warnings: Vec<String>,
}

/// Resolves and runs once, on the calling thread (no GIL needed).
fn run_once(
    bundle: &Bundle,
    content: &SystemFile,
    args: &RunArgs,
    cancel: Arc<AtomicBool>,
    logs: &LogBuffer,
) -> Result<Ran, PyErr> {
    let (content, cache) = materialize(bundle, content)?;
    let content = args.apply(&content);
    let scenario = Scenario::new(content, &bundle.name, &PathBuf::from("."))
        .map_err(|e| usage(e.to_string()))?;
    let (system, warnings) =
        resolve_scenario(&scenario, &args.overrides(), &cache).map_err(run_error)?;
    let simulation = Simulation::new(system, &cache).map_err(run_error)?;
    let options = RunOptions {
        record_every: args.record_every,
        cancel: Some(cancel),
        on_log: Some(logs.handler()),
        ..RunOptions::default()
    };
    RUNS.fetch_add(1, Ordering::SeqCst);
    let recording = simulation.run_in_memory(&options).map_err(run_error)?;
    Ok(Ran {
        recording,
        warnings,
    })
}

/// Runs `f` on a thread of its own with the GIL released; meanwhile, every 10 ms, the GIL is
/// taken to run Python's signal handlers. An exception from them (`KeyboardInterrupt`) sets
/// `cancel`, and is raised once the run has stopped.
pub fn run_interruptible<T: Send>(
    py: Python<'_>,
    cancel: Arc<AtomicBool>,
    f: impl FnOnce() -> PyResult<T> + Send,
) -> PyResult<T> {
    py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel();
            let worker = scope.spawn(move || {
                let _ = tx.send(());
                f()
            });
            // The first message says that the thread started; the channel closes when it ends.
            let _ = rx.recv();
            let mut interrupt: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(SIGNAL_PERIOD) {
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    Ok(()) => {}
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if interrupt.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                cancel.store(true, Ordering::SeqCst);
                                interrupt = Some(e);
                            }
                        }
                    }
                }
            }
            let result = worker
                .join()
                .unwrap_or_else(|_| Err(PyRuntimeError::new_err("the run panicked")));
            match interrupt {
                Some(e) => Err(e),
                None => result,
            }
        })
    })
}

/// How a run ended, in words, for `Result.status` and the metrics.
fn status_parts(status: &RunStatus) -> (&'static str, Option<f64>) {
    match status {
        RunStatus::Completed => ("completed", None),
        RunStatus::Discarded(e) => ("discarded", Some(e.time)),
        RunStatus::Cancelled { time } => ("cancelled", Some(*time)),
        RunStatus::Failed(r) => ("failed", Some(r.time)),
    }
}

fn end_text(recording: &Recording) -> String {
    match recording.end() {
        RunEnd::Completed => String::new(),
        RunEnd::Early { reason } => reason.to_string(),
        RunEnd::Failed { message } => message.to_string(),
    }
}

/// A recorded column as the NumPy array of its type's dtype: float64 for Real and Float64,
/// float32, the integer of its width (int8 ... uint32; FMI 2.0's Integer is int32), bool,
/// from the f64 the memory sink keeps, which holds every value of these types exactly (the
/// 64-bit integers come exactly from columns of their own).
fn typed_array(py: Python<'_>, ty: ValueType, v: Vec<f64>) -> Py<PyAny> {
    macro_rules! cast {
        ($t:ty) => {
            PyArray1::from_vec(py, v.into_iter().map(|x| x as $t).collect::<Vec<$t>>())
                .into_any()
                .unbind()
        };
    }
    match ty {
        ValueType::Float32 => cast!(f32),
        ValueType::Int8 => cast!(i8),
        ValueType::UInt8 => cast!(u8),
        ValueType::Int16 => cast!(i16),
        ValueType::UInt16 => cast!(u16),
        ValueType::Int32 => cast!(i32),
        ValueType::UInt32 => cast!(u32),
        ValueType::Boolean => PyArray1::from_vec(py, v.into_iter().map(|x| x != 0.0).collect())
            .into_any()
            .unbind(),
        _ => PyArray1::from_vec(py, v).into_any().unbind(),
    }
}

/// A system file and its files, loaded: run it with [`System::run`].
#[pyclass(frozen, module = "fsic_cosim._native")]
pub struct System {
    bundle: Arc<Bundle>,
    content: SystemFile,
}

impl System {
    fn from_bundle(bundle: Bundle) -> PyResult<System> {
        let content = bundle.parse()?;
        let system = System {
            bundle: Arc::new(bundle),
            content,
        };
        // Load the FMUs now, so that a broken file fails here rather than at the first run.
        materialize(&system.bundle, &system.content)?;
        Ok(system)
    }

    /// Runs once with the GIL released; the FMUs' log lines go to `logging` when the run is
    /// over, whatever its outcome.
    fn run_recording(&self, py: Python<'_>, args: &RunArgs) -> PyResult<Ran> {
        let cancel = Arc::new(AtomicBool::new(false));
        let bundle = self.bundle.clone();
        let content = &self.content;
        let flag = cancel.clone();
        let logs = LogBuffer::default();
        let kept = logs.clone();
        let ran = run_interruptible(py, cancel, move || {
            run_once(&bundle, content, args, flag, &kept)
        });
        let emitted = logs.emit(py);
        let ran = ran?;
        emitted?;
        Ok(ran)
    }
}

fn warn(py: Python<'_>, category: &Bound<'_, PyAny>, message: &str) -> PyResult<()> {
    let text = std::ffi::CString::new(message.replace('\0', " ")).expect("no NUL");
    PyErr::warn(py, category, &text, 2)
}

#[pymethods]
impl System {
    /// A system from the bytes of `to_bytes()` (as pickling does).
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<System> {
        System::from_bundle(Bundle::decode(data)?)
    }

    /// The system file and every file it names, as bytes.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.bundle.encoded)
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let ctor = py.get_type::<System>().getattr("from_bytes")?;
        PyTuple::new(
            py,
            [ctor, PyTuple::new(py, [self.to_bytes(py)])?.into_any()],
        )
    }

    /// The system file's name, as it was loaded.
    #[getter]
    fn name(&self) -> &str {
        &self.bundle.name
    }

    /// SHA-256 (hex) of `to_bytes()`.
    #[getter]
    fn sha256(&self) -> String {
        hex(&self.bundle.sha)
    }

    /// The SSP parameter set (None for a TOML file).
    #[getter]
    fn parameter_set(&self) -> Option<String> {
        self.bundle.parameter_set.clone()
    }

    /// The files the system file names: `(path as written, role, SHA-256, size)`.
    #[getter]
    fn files(&self) -> Vec<(String, String, String, usize)> {
        self.bundle
            .files
            .iter()
            .map(|f| {
                (
                    f.key.clone(),
                    match f.role {
                        crate::bundle::Role::Fmu => "fmu".to_string(),
                        crate::bundle::Role::Table => "table".to_string(),
                    },
                    hex(&f.sha),
                    f.data.len(),
                )
            })
            .collect()
    }

    /// The instance names, in the order of the file.
    #[getter]
    fn instances(&self) -> Vec<String> {
        self.content.fmu.iter().map(|f| f.name.clone()).collect()
    }

    /// The file's experiment: start, stop, step and algorithm.
    #[getter]
    fn experiment<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.content.experiment;
        let d = PyDict::new(py);
        d.set_item("start", e.start)?;
        d.set_item("stop", e.stop)?;
        d.set_item("step", e.step)?;
        d.set_item(
            "algorithm",
            match e.algorithm.unwrap_or(Algorithm::GaussSeidel) {
                Algorithm::GaussSeidel => "gauss-seidel",
                Algorithm::Jacobi => "jacobi",
            },
        )?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "System({:?}, instances={:?}, sha256={})",
            self.bundle.name,
            self.instances(),
            &self.sha256()[..12]
        )
    }

    /// Runs once and returns the recorded columns as NumPy arrays.
    ///
    /// `set` maps `instance.variable` to a value (as `harness run --set`); `stimuli` maps an
    /// input to a stimulus dict (`{"kind": "sine", "amplitude": 0.5, "frequency": 0.4}`;
    /// None removes the file's stimulus of that input); `start`, `stop`, `step` and
    /// `algorithm` (`"gauss-seidel"` or `"jacobi"`) replace the file's; `record` lists the
    /// recorded variables; a row is kept every `record_every` steps.
    ///
    /// An FMU failure raises `FmuFailure` (its `result` holds the rows before it); a run an
    /// FMU ended early with fmi2Discard and fmi2Terminated returns its rows and warns
    /// (`EarlyEndWarning`). Ctrl-C stops the run and raises `KeyboardInterrupt`.
    #[pyo3(
        signature = (*, set=None, stimuli=None, start=None, stop=None, step=None, algorithm=None, record=None, record_every=RecordEvery(1)),
        text_signature = "($self, *, set=None, stimuli=None, start=None, stop=None, step=None, algorithm=None, record=None, record_every=1)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        py: Python<'_>,
        set: Option<&Bound<'_, PyDict>>,
        stimuli: Option<&Bound<'_, PyDict>>,
        start: Option<f64>,
        stop: Option<f64>,
        step: Option<f64>,
        algorithm: Option<&str>,
        record: Option<RecordList>,
        record_every: RecordEvery,
    ) -> PyResult<Py<RunResult>> {
        let args = RunArgs::extract(
            set,
            stimuli,
            start,
            stop,
            step,
            algorithm,
            record,
            record_every,
        )?;
        let ran = self.run_recording(py, &args)?;
        for w in &ran.warnings {
            warn(py, &py.get_type::<CosimWarning>(), w)?;
        }
        let status = ran.recording.status.clone();
        let mut run_warnings = ran.warnings.clone();
        run_warnings.extend(ran.recording.warnings.iter().cloned());
        let result = Py::new(
            py,
            RunResult::from_recording(py, ran.recording, run_warnings)?,
        )?;
        match &status {
            RunStatus::Completed | RunStatus::Cancelled { .. } => Ok(result),
            RunStatus::Discarded(early) => {
                warn(
                    py,
                    &py.get_type::<EarlyEndWarning>(),
                    &cosim::runtime::early_end_warning(early),
                )?;
                Ok(result)
            }
            RunStatus::Failed(report) => {
                let err = FmuFailure::new_err(report.to_string());
                err.value(py).setattr("result", result)?;
                err.value(py).setattr("log", report.log.clone())?;
                Err(err)
            }
        }
    }

    /// Runs once (the options of `run`) and evaluates `metrics` on the recording, without
    /// handing the columns to Python: a dict of every metric's values under
    /// `"<name>.<field>"`, and `"error"`, empty when the run and every metric succeeded.
    /// A run that cannot be made, or fails, or a metric that cannot be computed, is reported
    /// in `"error"` rather than raised (the values it could not give are NaN).
    #[pyo3(
        signature = (metrics, *, set=None, stimuli=None, start=None, stop=None, step=None, algorithm=None, record_every=RecordEvery(1)),
        text_signature = "($self, metrics, *, set=None, stimuli=None, start=None, stop=None, step=None, algorithm=None, record_every=1)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn measure<'py>(
        &self,
        py: Python<'py>,
        metrics: Vec<Bound<'py, PyAny>>,
        set: Option<&Bound<'py, PyDict>>,
        stimuli: Option<&Bound<'py, PyDict>>,
        start: Option<f64>,
        stop: Option<f64>,
        step: Option<f64>,
        algorithm: Option<&str>,
        record_every: RecordEvery,
    ) -> PyResult<Bound<'py, PyDict>> {
        let specs = metrics
            .iter()
            .map(MetricSpec::extract_from)
            .collect::<PyResult<Vec<_>>>()?;
        crate::metrics::check_names(&specs)?;
        let out = PyDict::new(py);
        let mut errors: Vec<String> = Vec::new();
        let ran = RunArgs::extract(
            set,
            stimuli,
            start,
            stop,
            step,
            algorithm,
            None,
            record_every,
        )
        .and_then(|args| self.run_recording(py, &args));
        let ran = match ran {
            Ok(r) => Some(r),
            Err(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => return Err(e),
            Err(e) => {
                errors.push(format!("{}: {}", e.get_type(py).name()?, e.value(py)));
                None
            }
        };
        if let Some(ran) = &ran {
            if let RunStatus::Failed(report) = &ran.recording.status {
                errors.push(format!("FmuFailure: {report}"));
            }
        }
        for spec in &specs {
            let values = match &ran {
                Some(r) => spec.evaluate(&r.recording),
                None => Err(String::new()),
            };
            match values {
                Ok(values) => {
                    for (field, v) in values {
                        out.set_item(format!("{}.{field}", spec.name), v.into_py(py)?)?;
                    }
                }
                Err(message) => {
                    if !message.is_empty() && errors.is_empty() {
                        errors.push(message);
                    }
                    for (field, v) in spec.missing() {
                        out.set_item(format!("{}.{field}", spec.name), v.into_py(py)?)?;
                    }
                }
            }
        }
        out.set_item("error", errors.join("; "))?;
        Ok(out)
    }
}

/// Reads a system file (TOML) and every file it names, and loads its FMUs. An SSP (``.ssp``,
/// ``.ssd`` or its directory) is resolved with ``parameter_set`` applied.
///
/// `parameter_set` selects the parameter sets of that name of an SSP; on a TOML file it is a
/// `UsageError`.
#[pyfunction]
#[pyo3(signature = (path, parameter_set=None))]
fn load(path: PathBuf, parameter_set: Option<String>) -> PyResult<System> {
    System::from_bundle(Bundle::read(&path, parameter_set)?)
}

/// How many runs this process has made.
#[pyfunction]
fn run_count() -> usize {
    RUNS.load(Ordering::SeqCst)
}

/// The columns of one run: `result["plant.theta"]`, `result.time`, `result.to_pandas()`.
#[pyclass(frozen, name = "Result", module = "fsic_cosim._native")]
pub struct RunResult {
    time: Py<PyArray1<f64>>,
    names: Vec<String>,
    /// One per name: a float64 array, or a list of str for a String variable.
    columns: Vec<Py<PyAny>>,
    status: String,
    end_time: Option<f64>,
    message: String,
    warnings: Vec<String>,
}

impl RunResult {
    fn from_recording(
        py: Python<'_>,
        recording: Recording,
        warnings: Vec<String>,
    ) -> PyResult<RunResult> {
        let message = end_text(&recording);
        let (status, end_time) = status_parts(&recording.status);
        let mut names = Vec::with_capacity(recording.columns.len());
        let mut columns = Vec::with_capacity(recording.columns.len());
        for c in recording.columns {
            names.push(c.name);
            columns.push(match c.data {
                ColumnData::Numbers(v) => typed_array(py, c.ty, v),
                ColumnData::Int64 { exact, .. } => {
                    PyArray1::from_vec(py, exact).into_any().unbind()
                }
                ColumnData::UInt64 { exact, .. } => {
                    PyArray1::from_vec(py, exact).into_any().unbind()
                }
                ColumnData::Text(v) => PyList::new(py, v)?.into_any().unbind(),
            });
        }
        Ok(RunResult {
            time: PyArray1::from_vec(py, recording.time).unbind(),
            names,
            columns,
            status: status.to_string(),
            end_time,
            message,
            warnings,
        })
    }

    /// The numeric columns as the metrics read them: float64 arrays borrowed, those of
    /// other dtypes (float32, integers, bool) as float64 copies.
    pub fn with_recorded<R>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&dyn Recorded) -> R,
    ) -> PyResult<R> {
        let time = self.time.bind(py).readonly();
        let mut wide: Vec<(&str, Bound<'_, PyArray1<f64>>)> = Vec::new();
        for (name, col) in self.names.iter().zip(&self.columns) {
            let col = col.bind(py);
            if let Ok(a) = col.cast::<PyArray1<f64>>() {
                wide.push((name.as_str(), a.clone()));
            } else if col.cast::<PyUntypedArray>().is_ok() {
                let a = col.call_method1("astype", ("float64",))?;
                wide.push((name.as_str(), a.cast_into::<PyArray1<f64>>()?));
            }
        }
        let arrays: Vec<(&str, PyReadonlyArray1<'_, f64>)> =
            wide.iter().map(|(n, a)| (*n, a.readonly())).collect();
        let view = View {
            time: time.as_slice()?,
            columns: arrays
                .iter()
                .map(|(n, a)| Ok((*n, a.as_slice()?)))
                .collect::<PyResult<Vec<_>>>()?,
            status: &self.status,
            message: &self.message,
        };
        Ok(f(&view))
    }
}

/// A [`Recorded`] over borrowed NumPy arrays.
struct View<'a> {
    time: &'a [f64],
    columns: Vec<(&'a str, &'a [f64])>,
    status: &'a str,
    message: &'a str,
}

impl Recorded for View<'_> {
    fn time(&self) -> &[f64] {
        self.time
    }
    fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| *v)
    }
    fn end(&self) -> RunEnd<'_> {
        match self.status {
            "completed" => RunEnd::Completed,
            "failed" => RunEnd::Failed {
                message: self.message,
            },
            _ => RunEnd::Early {
                reason: self.message,
            },
        }
    }
}

#[pymethods]
impl RunResult {
    /// A result from its parts (as unpickling does).
    #[staticmethod]
    #[pyo3(signature = (time, columns, status, end_time, message, warnings))]
    fn _from_parts(
        py: Python<'_>,
        time: Bound<'_, PyAny>,
        columns: Vec<(String, Bound<'_, PyAny>)>,
        status: String,
        end_time: Option<f64>,
        message: String,
        warnings: Vec<String>,
    ) -> PyResult<RunResult> {
        let time: Vec<f64> = time.extract::<PyReadonlyArray1<'_, f64>>()?.to_vec()?;
        let mut names = Vec::new();
        let mut cols = Vec::new();
        for (name, col) in columns {
            names.push(name);
            if let Ok(a) = col.extract::<PyReadonlyArray1<'_, f64>>() {
                cols.push(PyArray1::from_vec(py, a.to_vec()?).into_any().unbind());
            } else if col.cast::<PyUntypedArray>().is_ok() {
                // A column of another dtype, copied with its dtype.
                cols.push(col.call_method0("copy")?.unbind());
            } else {
                let v: Vec<String> = col.extract()?;
                cols.push(PyList::new(py, v)?.into_any().unbind());
            }
        }
        Ok(RunResult {
            time: PyArray1::from_vec(py, time).unbind(),
            names,
            columns: cols,
            status,
            end_time,
            message,
            warnings,
        })
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let ctor = py.get_type::<RunResult>().getattr("_from_parts")?;
        let columns: Vec<(String, Py<PyAny>)> = self
            .names
            .iter()
            .cloned()
            .zip(self.columns.iter().map(|c| c.clone_ref(py)))
            .collect();
        let args = (
            self.time.clone_ref(py),
            columns,
            self.status.clone(),
            self.end_time,
            self.message.clone(),
            self.warnings.clone(),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [ctor, args.into_any()])
    }

    /// Row times, s.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.time.bind(py).clone()
    }

    /// The recorded variables, in order (without `time`).
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.names.clone()
    }

    /// `"completed"`, `"discarded"` (ended early by an FMU), `"cancelled"` or `"failed"`.
    #[getter]
    fn status(&self) -> &str {
        &self.status
    }

    /// Why the run ended early or failed (empty when it completed).
    #[getter]
    fn message(&self) -> &str {
        &self.message
    }

    /// Where it ended early or failed, s (None when it completed).
    #[getter]
    fn end_time(&self) -> Option<f64> {
        self.end_time
    }

    /// The warnings of resolution and of the run.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// `"time"` and the recorded variables.
    fn keys(&self) -> Vec<String> {
        let mut k = vec!["time".to_string()];
        k.extend(self.names.iter().cloned());
        k
    }

    fn __len__(&self) -> usize {
        self.names.len() + 1
    }

    fn __contains__(&self, name: &str) -> bool {
        name == "time" || self.names.iter().any(|n| n == name)
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        PyList::new(py, self.keys())?
            .try_iter()
            .map(|i| i.into_any())
    }

    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        if name == "time" {
            return Ok(self.time.bind(py).clone().into_any());
        }
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].bind(py).clone())
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "{name} was not recorded (recorded: {})",
                    self.names.join(", ")
                ))
            })
    }

    /// `{"time": array, "plant.theta": array, ...}`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("time", self.time.bind(py))?;
        for (n, c) in self.names.iter().zip(&self.columns) {
            d.set_item(n, c.bind(py))?;
        }
        Ok(d)
    }

    /// A pandas DataFrame with a `time` column and one per variable (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "Result.to_pandas() needs pandas, which cannot be imported ({}); install it \
                 (pip install pandas) or use Result.to_dict()",
                e.value(py)
            ))
        })?;
        pandas.getattr("DataFrame")?.call1((self.to_dict(py)?,))
    }

    /// The recorded columns against time with matplotlib (`fsic_cosim.figures.plot_result`,
    /// the `plot` extra): one panel per column, or per name of `columns`; written as PNG and
    /// SVG when `path` (a file name without suffix) is given. Returns the figure.
    #[pyo3(signature = (columns=None, path=None))]
    fn plot<'py>(
        slf: &Bound<'py, Self>,
        columns: Option<Vec<String>>,
        path: Option<std::path::PathBuf>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        if let Some(names) = &columns {
            let known = &slf.get().names;
            if let Some(bad) = names.iter().find(|n| !known.contains(n)) {
                return Err(crate::UsageError::new_err(format!(
                    "Result.plot: {bad:?} was not recorded (recorded: {})",
                    known.join(", ")
                )));
            }
        }
        py.import("fsic_cosim.figures")?
            .getattr("plot_result")?
            .call1((slf, columns, path))
    }

    fn __repr__(&self) -> String {
        format!(
            "Result({} rows, columns={:?}, status={:?})",
            Python::attach(|py| PyUntypedArrayMethods::len(self.time.bind(py))),
            self.names,
            self.status
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<System>()?;
    m.add_class::<RunResult>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(run_count, m)?)?;
    Ok(())
}
