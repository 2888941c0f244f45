//! The controller modes and plant models by name, as the maths crates spell them
//! ([`fsic::QMode`], [`joint::PlantModel`]): each name with the integer of the FMU's parameter
//! (`q_mode`, `model`) and the label of the report, so that Python code sets `controller.q_mode`
//! and `plant.model` by name and never writes the integers or the names again.

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `{name: code}` and `{name: label}` of `items`, in code order.
fn dicts<'py, T: Copy>(
    py: Python<'py>,
    items: &[T],
    name: fn(T) -> &'static str,
    code: fn(T) -> i32,
    label: fn(T) -> &'static str,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let codes = PyDict::new(py);
    let labels = PyDict::new(py);
    for &item in items {
        codes.set_item(name(item), code(item))?;
        labels.set_item(name(item), label(item))?;
    }
    Ok((codes, labels))
}

/// `Q_MODES`, `Q_MODE_LABELS`, `PLANT_MODELS` and `PLANT_MODEL_LABELS`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    use fsic::QMode;
    use joint::PlantModel;
    let py = m.py();
    let (codes, labels) = dicts(py, &QMode::ALL, QMode::name, QMode::code, QMode::label)?;
    m.add("Q_MODES", codes)?;
    m.add("Q_MODE_LABELS", labels)?;
    let (codes, labels) = dicts(
        py,
        &PlantModel::ALL,
        PlantModel::name,
        PlantModel::code,
        PlantModel::label,
    )?;
    m.add("PLANT_MODELS", codes)?;
    m.add("PLANT_MODEL_LABELS", labels)?;
    Ok(())
}
