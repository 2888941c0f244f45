//! `_describe(path)`: an FMU's model description as Python values, read by the importer's own
//! reader (`fmi_import::Fmu::describe`: the archive unpacked under its limits, the XML read and
//! checked), so that Python code asks the package for start values, ranges and units instead
//! of parsing the XML a second way. Nothing is loaded: no binary is opened.
//!
//! The result is plain data (a dict of the description's attributes, with `variables` a list
//! of dicts in the description's order); `fsic_cosim.describe` wraps it in typed classes.

use std::path::PathBuf;

use model_description::fmi3::read::{
    effective_initial, Description, Values, Variable as Variable3,
};
use model_description::{ScalarVariable, VariableType};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
use pyo3::IntoPyObjectExt;

use crate::FmuLoadError;

/// One variable as a dict: name, value reference, type, causality, variability, initial,
/// description, declared type, and the type's start, min, max, nominal and unit where it has
/// them (None where the description leaves them out).
fn variable<'py>(py: Python<'py>, v: &ScalarVariable) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &v.name)?;
    d.set_item("value_reference", v.value_reference)?;
    d.set_item("causality", v.causality.name())?;
    d.set_item("variability", v.variability.name())?;
    d.set_item("initial", v.effective_initial().map(|i| i.name()))?;
    d.set_item("description", v.description.as_deref())?;
    d.set_item("declared_type", v.ty.declared_type())?;
    let none = || py.None();
    let any = |x: Option<f64>| x.into_py_any(py);
    let int = |x: Option<i32>| x.into_py_any(py);
    let (kind, start, min, max, nominal, unit) = match &v.ty {
        VariableType::Real {
            unit,
            min,
            max,
            nominal,
            start,
            ..
        } => (
            "Real",
            any(*start)?,
            any(*min)?,
            any(*max)?,
            any(*nominal)?,
            unit.as_deref().into_py_any(py)?,
        ),
        VariableType::Integer {
            min, max, start, ..
        } => (
            "Integer",
            int(*start)?,
            int(*min)?,
            int(*max)?,
            none(),
            none(),
        ),
        VariableType::Enumeration {
            min, max, start, ..
        } => (
            "Enumeration",
            int(*start)?,
            int(*min)?,
            int(*max)?,
            none(),
            none(),
        ),
        VariableType::Boolean { start, .. } => (
            "Boolean",
            start.into_py_any(py)?,
            none(),
            none(),
            none(),
            none(),
        ),
        VariableType::String { start, .. } => (
            "String",
            start.as_deref().into_py_any(py)?,
            none(),
            none(),
            none(),
            none(),
        ),
    };
    d.set_item("type", kind)?;
    d.set_item("start", start)?;
    d.set_item("min", min)?;
    d.set_item("max", max)?;
    d.set_item("nominal", nominal)?;
    d.set_item("unit", unit)?;
    Ok(d)
}

/// An FMI 3.0 variable (or one of its aliases, `name`) as a dict of the keys of [`variable`]:
/// `type` is its element's name (`Float32` ... `UInt64`, `Enumeration`), `start` a scalar, or
/// for an array a list of its values row-major, `dimensions` the array's sizes (structural
/// parameters at their start values; empty for a scalar); `min`, `max` and `nominal` are None
/// (the importer's FMI 3.0 reader keeps none of them).
fn variable3<'py>(
    py: Python<'py>,
    d: &Description,
    v: &Variable3,
    name: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("name", name)?;
    out.set_item("value_reference", v.value_reference)?;
    out.set_item("causality", v.causality.name())?;
    out.set_item("variability", v.variability.name())?;
    out.set_item("initial", effective_initial(v).map(|i| i.name()))?;
    out.set_item("description", v.description.as_deref())?;
    out.set_item("declared_type", v.declared_type.as_deref())?;
    out.set_item("type", v.ty.name())?;
    macro_rules! start {
        ($($variant:ident),*) => {
            match &v.start {
                None => py.None(),
                $(Some(Values::$variant(x)) if !v.is_array() && x.len() == 1 => {
                    x[0].clone().into_py_any(py)?
                })*
                $(Some(Values::$variant(x)) => x.clone().into_py_any(py)?,)*
                Some(Values::Binary(x)) if !v.is_array() && x.len() == 1 => {
                    PyBytes::new(py, &x[0]).into_any().unbind()
                }
                Some(Values::Binary(x)) => PyList::new(py, x.iter().map(|b| PyBytes::new(py, b)))?
                    .into_any()
                    .unbind(),
            }
        };
    }
    let start = start!(
        Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Boolean, String
    );
    out.set_item("start", start)?;
    out.set_item("min", py.None())?;
    out.set_item("max", py.None())?;
    out.set_item("nominal", py.None())?;
    out.set_item("unit", v.unit.as_deref())?;
    out.set_item(
        "dimensions",
        PyTuple::new(py, d.shape(v).unwrap_or_default())?,
    )?;
    Ok(out)
}

/// The model description of the FMU at `path`, with the reader's warnings.
#[pyfunction]
fn _describe(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyDict>> {
    let (md, warnings) = py
        .detach(|| fmi_import::Fmu::describe(&path))
        .map_err(|e| FmuLoadError::new_err(format!("{}: {e}", path.display())))?;
    let d = PyDict::new(py);
    d.set_item("path", path.display().to_string())?;
    d.set_item("fmi_version", &md.fmi_version)?;
    d.set_item("model_name", &md.model_name)?;
    d.set_item("guid", &md.guid)?;
    d.set_item("description", md.description.as_deref())?;
    d.set_item("generation_tool", md.generation_tool.as_deref())?;
    // The maths build of one of our FMUs (None for another exporter's).
    let build = md
        .generation_tool
        .as_deref()
        .and_then(build_id::generation_tool::build_id_of);
    d.set_item("build_id", build)?;
    let variables = PyList::empty(py);
    if md.fmi_version.trim() == "3.0" {
        // The FMU's own FMI 3.0 description: every type, arrays, structural parameters.
        let (d, _) = py
            .detach(|| fmi_import::Fmu3::describe(&path))
            .map_err(|e| FmuLoadError::new_err(format!("{}: {e}", path.display())))?;
        for v in &d.model_variables {
            for name in std::iter::once(&v.name).chain(&v.aliases) {
                variables.append(variable3(py, &d, v, name)?)?;
            }
        }
    } else {
        for v in &md.model_variables {
            variables.append(variable(py, v)?)?;
        }
    }
    d.set_item("variables", variables)?;
    d.set_item("warnings", warnings)?;
    Ok(d.unbind())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_describe, m)?)
}
