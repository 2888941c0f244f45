//! fsic's analysis for given controller parameters: closed-loop frequency responses
//! (compliance, sensitivities, tracking), H-infinity norms and the robust-stability
//! boundaries in `J/J_n`, continuous or for the sampled loop as the FMUs run it. The values
//! are fsic's own, computed by the same functions the paper's report uses.

use fsic::analysis::{
    self, AnalysisError, ContinuousLoop, Criterion, DiscreteLoop, LoopDelay, Plant, Response,
};
use fsic::{ControllerParams, ParamSet};
use nalgebra::Complex;
use numpy::PyArray1;
use param_table::{Field, Value};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt};

use crate::UsageError;

fn err(e: AnalysisError) -> PyErr {
    UsageError::new_err(e.to_string())
}

/// The controller parameters: the defaults (the paper's values) with `params` (FMI names,
/// e.g. `{"q_mode": 1, "Kp": 3.0}`) applied and checked.
fn controller(params: Option<&Bound<'_, PyDict>>) -> PyResult<ControllerParams> {
    let mut p = ControllerParams::DEFAULT;
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let name: String = k.extract()?;
            let entry = ControllerParams::param(&name).ok_or_else(|| {
                let names: Vec<&str> = ControllerParams::TABLE.iter().map(|p| p.name).collect();
                UsageError::new_err(format!(
                    "no controller parameter \"{name}\" (parameters: {})",
                    names.join(", ")
                ))
            })?;
            let bad = |what: &str| {
                UsageError::new_err(format!(
                    "{name}: expected {what}, got {}",
                    v.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            };
            let value = match entry.field {
                Field::Real { .. } => {
                    if v.is_instance_of::<PyBool>() {
                        return Err(bad("a number"));
                    }
                    Value::Real(v.extract::<f64>().map_err(|_| bad("a number"))?)
                }
                Field::Integer { .. } => {
                    if v.is_instance_of::<PyBool>() || v.is_instance_of::<PyFloat>() {
                        return Err(bad("an integer"));
                    }
                    Value::Integer(v.extract::<i32>().map_err(|_| bad("an integer"))?)
                }
                Field::Boolean { .. } => {
                    if !v.is_instance_of::<PyBool>() && v.is_instance_of::<PyInt>() {
                        return Err(bad("a bool"));
                    }
                    Value::Boolean(v.extract::<bool>().map_err(|_| bad("a bool"))?)
                }
            };
            entry
                .set(&mut p, value)
                .map_err(|e| UsageError::new_err(e.to_string()))?;
        }
    }
    p.validate()
        .map_err(|e| UsageError::new_err(e.to_string()))?;
    Ok(p)
}

fn response_kind(kind: &str) -> PyResult<Response> {
    Ok(match kind {
        "q" => Response::Q,
        "sensitivity" => Response::SensitivityTdof,
        "sensitivity_fb" => Response::SensitivityFb,
        "complementary" => Response::ComplementaryTdof,
        "complementary_fb" => Response::ComplementaryFb,
        "compliance" => Response::Compliance,
        "tracking" => Response::Tracking,
        "tracking_error" => Response::TrackingError,
        other => {
            return Err(UsageError::new_err(format!(
                "unknown response \"{other}\" (one of q, sensitivity, sensitivity_fb, \
                 complementary, complementary_fb, compliance, tracking, tracking_error)"
            )))
        }
    })
}

/// How the loop is closed: `continuous`, or the sampled loop under `gauss-seidel` or
/// `jacobi`.
enum Model {
    Continuous(Box<ContinuousLoop>),
    Discrete(Box<DiscreteLoop>),
}

fn delay(name: &str) -> PyResult<Option<LoopDelay>> {
    Ok(match name {
        "continuous" => None,
        "gauss-seidel" => Some(LoopDelay::GaussSeidel),
        "jacobi" => Some(LoopDelay::Jacobi),
        other => {
            return Err(UsageError::new_err(format!(
                "unknown loop \"{other}\" (continuous, gauss-seidel or jacobi)"
            )))
        }
    })
}

fn model(p: &ControllerParams, lp: &str, j_ratio: f64, b: Option<f64>) -> PyResult<Model> {
    let plant = Plant::new(j_ratio * p.jn, b.unwrap_or(p.bn)).map_err(err)?;
    Ok(match delay(lp)? {
        None => Model::Continuous(Box::new(ContinuousLoop::new(p, plant).map_err(err)?)),
        Some(d) => Model::Discrete(Box::new(DiscreteLoop::new(p, plant, d).map_err(err)?)),
    })
}

impl Model {
    fn at(&self, r: Response, f: f64) -> Result<Complex<f64>, AnalysisError> {
        match self {
            Model::Continuous(m) => m.response(r, f),
            Model::Discrete(m) => m.response(r, f),
        }
    }
}

/// The response `kind` at each frequency of `f` (Hz), complex.
#[pyfunction]
#[pyo3(signature = (kind, f, params=None, *, r#loop="continuous", j_ratio=1.0, b=None))]
fn _response<'py>(
    py: Python<'py>,
    kind: &str,
    f: Vec<f64>,
    params: Option<&Bound<'py, PyDict>>,
    r#loop: &str,
    j_ratio: f64,
    b: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<Complex<f64>>>> {
    let r = response_kind(kind)?;
    let p = controller(params)?;
    let m = model(&p, r#loop, j_ratio, b)?;
    let values = py.detach(|| f.iter().map(|&f| m.at(r, f)).collect::<Result<Vec<_>, _>>());
    Ok(PyArray1::from_vec(py, values.map_err(err)?))
}

/// The peak of `|kind|` between `f_min` and `f_max` Hz: `(value, frequency)`.
#[pyfunction]
#[pyo3(signature = (kind, f_min, f_max, params=None, *, r#loop="continuous", j_ratio=1.0, b=None))]
#[allow(clippy::too_many_arguments)]
fn _hinf_norm(
    py: Python<'_>,
    kind: &str,
    f_min: f64,
    f_max: f64,
    params: Option<&Bound<'_, PyDict>>,
    r#loop: &str,
    j_ratio: f64,
    b: Option<f64>,
) -> PyResult<(f64, f64)> {
    let r = response_kind(kind)?;
    let p = controller(params)?;
    let m = model(&p, r#loop, j_ratio, b)?;
    let peak = py
        .detach(|| analysis::hinf_norm(|f| m.at(r, f).map_or(f64::NAN, |c| c.norm()), f_min, f_max))
        .map_err(err)?;
    Ok((peak.value, peak.freq_hz))
}

/// The range of `J/J_n` around 1 in which `criterion` holds (`continuous`, `gauss-seidel`,
/// `jacobi` or `small-gain`), plant friction `b` (default `B_n`): `(lower, upper)`, a bound
/// None when none was found in [1e-4, 1e4].
#[pyfunction]
#[pyo3(signature = (params=None, *, criterion="continuous", b=None))]
fn _stability_range(
    py: Python<'_>,
    params: Option<&Bound<'_, PyDict>>,
    criterion: &str,
    b: Option<f64>,
) -> PyResult<(Option<f64>, Option<f64>)> {
    let p = controller(params)?;
    let c = match criterion {
        "small-gain" => Criterion::SmallGain,
        other => match delay(other)? {
            None => Criterion::Continuous,
            Some(d) => Criterion::Discrete(d),
        },
    };
    let b = b.unwrap_or(p.bn);
    let range = py
        .detach(|| analysis::inertia_stability_range(&p, b, c))
        .map_err(err)?;
    Ok((range.lower, range.upper))
}

/// The controller's parameters by FMI name: the defaults with `params` applied.
#[pyfunction]
#[pyo3(signature = (params=None))]
fn controller_params<'py>(
    py: Python<'py>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = controller(params)?;
    let d = PyDict::new(py);
    for entry in ControllerParams::TABLE {
        match entry.get(&p) {
            Value::Real(v) => d.set_item(entry.name, v)?,
            Value::Integer(v) => d.set_item(entry.name, v)?,
            Value::Boolean(v) => d.set_item(entry.name, v)?,
        }
    }
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_response, m)?)?;
    m.add_function(wrap_pyfunction!(_hinf_norm, m)?)?;
    m.add_function(wrap_pyfunction!(_stability_range, m)?)?;
    m.add_function(wrap_pyfunction!(controller_params, m)?)?;
    Ok(())
}
