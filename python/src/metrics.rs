//! The harness's metrics as typed Python specs: `Compliance`, `MaxAbs`, `Stability`,
//! `RmsError`. Each evaluates on a `Result` (`spec.evaluate(result)`) or, inside
//! `System.measure` and sweeps, on the recording before it reaches Python; both read the same
//! values, so they give the same numbers bit for bit.
//!
//! A spec has a `name` (its type's by default: `compliance`, `max_abs`, `stability`,
//! `rms_error`) under which its values are reported: `compliance.amplitude`,
//! `compliance.phase` (rad), `compliance.phase_deg`; `max_abs.value`; `rms_error.value`;
//! `stability.verdict` (`stable`, `unstable`, `undecided`), `stability.envelope`,
//! `stability.max_abs`, `stability.saturated_at` (NaN when never), `stability.end_time`,
//! `stability.reason`.

use measure::{self as metrics, Recorded, Thresholds, Window};
use pyo3::create_exception;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::system::RunResult;
use crate::{CosimError, UsageError};

create_exception!(
    _native,
    MetricError,
    CosimError,
    "A metric that cannot be computed from a run (a column not recorded, a run too short)."
);

/// One value of a metric.
#[derive(Debug, Clone, PartialEq)]
pub enum Val {
    F(f64),
    S(String),
}

impl Val {
    pub fn into_py(self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(match self {
            Val::F(v) => v.into_pyobject(py)?.into_any().unbind(),
            Val::S(s) => s.into_pyobject(py)?.into_any().unbind(),
        })
    }
}

/// The spec of a metric, whatever its type.
#[derive(Debug, Clone)]
pub enum Kind {
    Compliance(metrics::Compliance),
    MaxAbs(metrics::MaxAbs),
    Stability(metrics::Stability),
    RmsError(metrics::RmsError),
}

/// A metric and the name its values are reported under.
#[derive(Debug, Clone)]
pub struct MetricSpec {
    pub name: String,
    pub kind: Kind,
}

const COMPLIANCE_FIELDS: [&str; 3] = ["amplitude", "phase", "phase_deg"];
const STABILITY_FIELDS: [&str; 6] = [
    "verdict",
    "envelope",
    "max_abs",
    "saturated_at",
    "end_time",
    "reason",
];

impl MetricSpec {
    /// The spec of a `Compliance`, `MaxAbs`, `Stability` or `RmsError` object.
    pub fn extract_from(obj: &Bound<'_, PyAny>) -> PyResult<MetricSpec> {
        if let Ok(c) = obj.cast::<Compliance>() {
            let c = c.get();
            return Ok(MetricSpec {
                name: c.name.clone(),
                kind: Kind::Compliance(c.spec.clone()),
            });
        }
        if let Ok(c) = obj.cast::<MaxAbs>() {
            let c = c.get();
            return Ok(MetricSpec {
                name: c.name.clone(),
                kind: Kind::MaxAbs(c.spec.clone()),
            });
        }
        if let Ok(c) = obj.cast::<Stability>() {
            let c = c.get();
            return Ok(MetricSpec {
                name: c.name.clone(),
                kind: Kind::Stability(c.spec.clone()),
            });
        }
        if let Ok(c) = obj.cast::<RmsError>() {
            let c = c.get();
            return Ok(MetricSpec {
                name: c.name.clone(),
                kind: Kind::RmsError(c.spec.clone()),
            });
        }
        Err(UsageError::new_err(format!(
            "a metric must be a Compliance, MaxAbs, Stability or RmsError, not {}",
            obj.get_type().name()?
        )))
    }

    /// The reported fields, in order.
    pub fn fields(&self) -> Vec<&'static str> {
        match self.kind {
            Kind::Compliance(_) => COMPLIANCE_FIELDS.to_vec(),
            Kind::MaxAbs(_) | Kind::RmsError(_) => vec!["value"],
            Kind::Stability(_) => STABILITY_FIELDS.to_vec(),
        }
    }

    /// The values, or the harness's message.
    pub fn evaluate(&self, run: &dyn Recorded) -> Result<Vec<(&'static str, Val)>, String> {
        let m = |e: metrics::MetricError| e.to_string();
        Ok(match &self.kind {
            Kind::Compliance(c) => {
                let v = c.evaluate(run).map_err(m)?;
                vec![
                    ("amplitude", Val::F(v.amplitude)),
                    ("phase", Val::F(v.phase)),
                    ("phase_deg", Val::F(v.phase_deg)),
                ]
            }
            Kind::MaxAbs(c) => vec![("value", Val::F(c.evaluate(run).map_err(m)?))],
            Kind::RmsError(c) => vec![("value", Val::F(c.evaluate(run).map_err(m)?))],
            Kind::Stability(c) => {
                let v = c.evaluate(run).map_err(m)?;
                vec![
                    ("verdict", Val::S(v.verdict.word().to_string())),
                    ("envelope", Val::F(v.envelope)),
                    ("max_abs", Val::F(v.max_abs)),
                    ("saturated_at", Val::F(v.saturated_at.unwrap_or(f64::NAN))),
                    ("end_time", Val::F(v.end_time)),
                    ("reason", Val::S(v.reason)),
                ]
            }
        })
    }

    /// The values of a metric that could not be computed: NaN, and "" for text.
    pub fn missing(&self) -> Vec<(&'static str, Val)> {
        self.fields()
            .into_iter()
            .map(|f| {
                let text =
                    matches!(self.kind, Kind::Stability(_)) && (f == "verdict" || f == "reason");
                (
                    f,
                    if text {
                        Val::S(String::new())
                    } else {
                        Val::F(f64::NAN)
                    },
                )
            })
            .collect()
    }
}

/// Two specs reported under one name would overwrite each other.
pub fn check_names(specs: &[MetricSpec]) -> PyResult<()> {
    for (i, s) in specs.iter().enumerate() {
        if specs[..i].iter().any(|o| o.name == s.name) {
            return Err(UsageError::new_err(format!(
                "two metrics are named \"{}\": give one a name= of its own",
                s.name
            )));
        }
    }
    Ok(())
}

fn evaluate_on<'py>(
    py: Python<'py>,
    spec: MetricSpec,
    result: &Bound<'py, RunResult>,
) -> PyResult<Bound<'py, PyDict>> {
    let values = result
        .get()
        .with_recorded(py, |run| spec.evaluate(run))?
        .map_err(MetricError::new_err)?;
    let d = PyDict::new(py);
    for (field, v) in values {
        d.set_item(field, v.into_py(py)?)?;
    }
    Ok(d)
}

fn window(start: Option<f64>, end: Option<f64>) -> Window {
    Window {
        start: start.unwrap_or(f64::NEG_INFINITY),
        end,
    }
}

fn opt_start(w: &Window) -> Option<f64> {
    if w.start == f64::NEG_INFINITY {
        None
    } else {
        Some(w.start)
    }
}

/// The compliance `output/input` at `f` Hz: both columns fitted with a sine over the whole
/// periods from `settle` s to the end of a completed run (the input column read one row
/// earlier, as a recorded input holds the value set at the previous row). Values:
/// `amplitude`, `phase` (rad, in (-pi, pi]), `phase_deg`.
#[pyclass(frozen, module = "fsic_cosim._native")]
pub struct Compliance {
    spec: metrics::Compliance,
    name: String,
}

#[pymethods]
impl Compliance {
    #[new]
    #[pyo3(signature = (output, input, f, settle, *, name=None))]
    fn new(
        output: String,
        input: String,
        f: f64,
        settle: f64,
        name: Option<String>,
    ) -> PyResult<Compliance> {
        let name = name.unwrap_or_else(|| "compliance".into());
        let spec = metrics::Compliance {
            output,
            input,
            f,
            settle,
        };
        // A spec out of its domain is refused where it is written, not at its first run.
        spec.check()
            .map_err(|e| UsageError::new_err(e.to_string()))?;
        Ok(Compliance { spec, name })
    }
    #[getter]
    fn output(&self) -> &str {
        &self.spec.output
    }
    #[getter]
    fn input(&self) -> &str {
        &self.spec.input
    }
    #[getter]
    fn f(&self) -> f64 {
        self.spec.f
    }
    #[getter]
    fn settle(&self) -> f64 {
        self.spec.settle
    }
    /// The prefix of its values in a sweep's columns.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// The reported fields: `amplitude`, `phase`, `phase_deg`.
    #[getter]
    fn fields(&self) -> Vec<&'static str> {
        COMPLIANCE_FIELDS.to_vec()
    }
    /// The values on a run's result; `MetricError` when they cannot be computed.
    fn evaluate<'py>(
        slf: &Bound<'py, Self>,
        result: &Bound<'py, RunResult>,
    ) -> PyResult<Bound<'py, PyDict>> {
        evaluate_on(slf.py(), MetricSpec::extract_from(slf.as_any())?, result)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let s = slf.get();
        let helper = slf.py().import("fsic_cosim._native")?.getattr("_metric")?;
        let kwargs = PyDict::new(slf.py());
        kwargs.set_item("output", &s.spec.output)?;
        kwargs.set_item("input", &s.spec.input)?;
        kwargs.set_item("f", s.spec.f)?;
        kwargs.set_item("settle", s.spec.settle)?;
        kwargs.set_item("name", &s.name)?;
        PyTuple::new(
            slf.py(),
            [
                helper,
                ("Compliance", kwargs).into_pyobject(slf.py())?.into_any(),
            ],
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "Compliance(output={:?}, input={:?}, f={:?}, settle={:?}, name={:?})",
            self.spec.output, self.spec.input, self.spec.f, self.spec.settle, self.name
        )
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Compliance>()
            .is_ok_and(|o| o.get().spec == self.spec && o.get().name == self.name)
    }
}

/// A metric of one variable over a window `[start, end)` with the single value `value`
/// (`MaxAbs`, `RmsError`): each wraps the harness spec of its own name, and the two differ in
/// nothing else, so one definition makes both.
macro_rules! window_metric {
    ($(#[$doc:meta])* $class:ident, $default_name:literal) => {
        $(#[$doc])*
        #[pyclass(frozen, module = "fsic_cosim._native")]
        pub struct $class {
            spec: metrics::$class,
            name: String,
        }

        #[pymethods]
        impl $class {
            #[new]
            #[pyo3(signature = (variable, start=None, end=None, *, name=None))]
            fn new(
                variable: String,
                start: Option<f64>,
                end: Option<f64>,
                name: Option<String>,
            ) -> $class {
                let name = name.unwrap_or_else(|| $default_name.into());
                $class {
                    spec: metrics::$class {
                        variable,
                        window: window(start, end),
                    },
                    name,
                }
            }
            #[getter]
            fn variable(&self) -> &str {
                &self.spec.variable
            }
            #[getter]
            fn start(&self) -> Option<f64> {
                opt_start(&self.spec.window)
            }
            #[getter]
            fn end(&self) -> Option<f64> {
                self.spec.window.end
            }
            #[getter]
            fn name(&self) -> &str {
                &self.name
            }
            #[getter]
            fn fields(&self) -> Vec<&'static str> {
                vec!["value"]
            }
            fn evaluate<'py>(
                slf: &Bound<'py, Self>,
                result: &Bound<'py, RunResult>,
            ) -> PyResult<Bound<'py, PyDict>> {
                evaluate_on(slf.py(), MetricSpec::extract_from(slf.as_any())?, result)
            }
            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
                let s = slf.get();
                let args = (
                    s.spec.variable.clone(),
                    opt_start(&s.spec.window),
                    s.spec.window.end,
                )
                    .into_pyobject(slf.py())?;
                reduce_named(slf.as_any(), stringify!($class), args, &s.name)
            }
            fn __repr__(&self) -> String {
                format!(
                    "{}(variable={:?}, start={:?}, end={:?}, name={:?})",
                    stringify!($class),
                    self.spec.variable,
                    opt_start(&self.spec.window),
                    self.spec.window.end,
                    self.name
                )
            }
            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                other
                    .cast::<$class>()
                    .is_ok_and(|o| o.get().spec == self.spec && o.get().name == self.name)
            }
        }
    };
}

window_metric!(
    /// `max |variable|` over the window `[start, end)` (default the whole run; NaN or infinity
    /// counts as infinite). Value: `value`.
    MaxAbs,
    "max_abs"
);

window_metric!(
    /// RMS of `variable` (an error signal) over `[start, end)` of a completed run. Value:
    /// `value`.
    RmsError,
    "rms_error"
);

/// The stability criterion of a run started `offset` away from rest (FSIC-MATH section 6):
/// unstable when `|variable|` exceeds `unstable * offset`, when the `saturation` flag turns
/// true, or when the run ended early or failed; stable when `max |variable|` over the last
/// `window` s is below `stable * offset`; undecided otherwise. Values: `verdict`,
/// `envelope`, `max_abs`, `saturated_at`, `end_time`, `reason`.
#[pyclass(frozen, module = "fsic_cosim._native")]
pub struct Stability {
    spec: metrics::Stability,
    name: String,
}

#[pymethods]
impl Stability {
    #[new]
    #[pyo3(signature = (variable, offset, window, *, stable=0.1, unstable=10.0, saturation=None, name=None))]
    fn new(
        variable: String,
        offset: f64,
        window: f64,
        stable: f64,
        unstable: f64,
        saturation: Option<String>,
        name: Option<String>,
    ) -> PyResult<Stability> {
        let name = name.unwrap_or_else(|| "stability".into());
        let spec = metrics::Stability {
            variable,
            offset,
            window,
            thresholds: Thresholds { stable, unstable },
            saturation,
        };
        spec.check()
            .map_err(|e| UsageError::new_err(e.to_string()))?;
        Ok(Stability { spec, name })
    }
    #[getter]
    fn variable(&self) -> &str {
        &self.spec.variable
    }
    #[getter]
    fn offset(&self) -> f64 {
        self.spec.offset
    }
    #[getter]
    fn window(&self) -> f64 {
        self.spec.window
    }
    #[getter]
    fn stable(&self) -> f64 {
        self.spec.thresholds.stable
    }
    #[getter]
    fn unstable(&self) -> f64 {
        self.spec.thresholds.unstable
    }
    #[getter]
    fn saturation(&self) -> Option<&str> {
        self.spec.saturation.as_deref()
    }
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    #[getter]
    fn fields(&self) -> Vec<&'static str> {
        STABILITY_FIELDS.to_vec()
    }
    fn evaluate<'py>(
        slf: &Bound<'py, Self>,
        result: &Bound<'py, RunResult>,
    ) -> PyResult<Bound<'py, PyDict>> {
        evaluate_on(slf.py(), MetricSpec::extract_from(slf.as_any())?, result)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let s = slf.get();
        let kwargs = PyDict::new(slf.py());
        kwargs.set_item("variable", &s.spec.variable)?;
        kwargs.set_item("offset", s.spec.offset)?;
        kwargs.set_item("window", s.spec.window)?;
        kwargs.set_item("stable", s.spec.thresholds.stable)?;
        kwargs.set_item("unstable", s.spec.thresholds.unstable)?;
        kwargs.set_item("saturation", s.spec.saturation.clone())?;
        kwargs.set_item("name", &s.name)?;
        let helper = slf.py().import("fsic_cosim._native")?.getattr("_metric")?;
        PyTuple::new(
            slf.py(),
            [
                helper,
                ("Stability", kwargs).into_pyobject(slf.py())?.into_any(),
            ],
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "Stability(variable={:?}, offset={:?}, window={:?}, stable={:?}, unstable={:?}, saturation={:?}, name={:?})",
            self.spec.variable,
            self.spec.offset,
            self.spec.window,
            self.spec.thresholds.stable,
            self.spec.thresholds.unstable,
            self.spec.saturation,
            self.name
        )
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Stability>()
            .is_ok_and(|o| o.get().spec == self.spec && o.get().name == self.name)
    }
}

/// Pickling of a spec with positional `args` and the keyword-only `name`.
fn reduce_named<'py>(
    obj: &Bound<'py, PyAny>,
    class: &str,
    args: Bound<'py, PyTuple>,
    name: &str,
) -> PyResult<Bound<'py, PyTuple>> {
    let py = obj.py();
    let kwargs = PyDict::new(py);
    let params = ["variable", "start", "end"];
    for (k, v) in params.iter().zip(args.iter()) {
        kwargs.set_item(k, v)?;
    }
    kwargs.set_item("name", name)?;
    let helper = py.import("fsic_cosim._native")?.getattr("_metric")?;
    PyTuple::new(py, [helper, (class, kwargs).into_pyobject(py)?.into_any()])
}

/// Rebuilds a metric spec from its class name and keyword arguments (for pickling).
#[pyfunction]
fn _metric<'py>(
    py: Python<'py>,
    class_name: &str,
    kwargs: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let m = py.import("fsic_cosim._native")?;
    let class = class_name;
    match class {
        "Compliance" | "MaxAbs" | "RmsError" | "Stability" => {
            m.getattr(class)?.call((), Some(kwargs))
        }
        other => Err(UsageError::new_err(format!("no metric class {other}"))),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MetricError", m.py().get_type::<MetricError>())?;
    m.add_class::<Compliance>()?;
    m.add_class::<MaxAbs>()?;
    m.add_class::<RmsError>()?;
    m.add_class::<Stability>()?;
    m.add_function(wrap_pyfunction!(_metric, m)?)?;
    Ok(())
}
